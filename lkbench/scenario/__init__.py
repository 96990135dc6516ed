"""Scenario files: XML <-> validated, frozen :class:`Scenario`.

A scenario file is parsed defensively (no DTD, no entities, no network, bounded size),
validated against ``scenarios/schema/scenario.xsd`` (:mod:`.xml`), then checked for
meaning (:mod:`.checks`: the track closes, curves are wide enough for the road, the
step limit allows the learned laps...). Every problem becomes one line
``FILE:LINE: message``; all the problems of a file are reported together in one
:class:`ScenarioError`.

The dataclasses (:mod:`lkbench.world.spec`, re-exported here) are also the Python
API: build a Scenario in code and ``save`` it; ``parse(to_xml(s)) == s``.
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path

from lkbench.core.errors import Problem, ProblemsError, ScenarioError
from lkbench.core.paths import bundled_names as _names_in
from lkbench.core.paths import resolve_input
from lkbench.scenario.checks import check_meaning
from lkbench.scenario.xml import MAX_FILE_BYTES, InvalidScenario, read_document, save, to_xml
from lkbench.world.spec import (
    DEFAULT_BEAMS_DEG,
    EgoStart,
    EpisodeSpec,
    HighwayRoadTrack,
    OpponentSpec,
    Scenario,
    SegmentTrack,
    SensorSpec,
    SumoTrack,
    TrackSpec,
)

__all__ = [
    "DEFAULT_BEAMS_DEG",
    "EgoStart",
    "EpisodeSpec",
    "HighwayRoadTrack",
    "OpponentSpec",
    "Problem",
    "ProblemsError",
    "Scenario",
    "ScenarioError",
    "SegmentTrack",
    "SensorSpec",
    "SumoTrack",
    "TrackSpec",
    "bundled_dir",
    "bundled_names",
    "check_meaning",
    "load",
    "parse",
    "resolve",
    "save",
    "to_xml",
    "with_learned_laps",
]


def bundled_dir() -> Path:
    """Directory of the scenarios shipped with lkbench."""
    return Path(str(resources.files("lkbench.scenarios")))


def bundled_names() -> list[str]:
    return _names_in([bundled_dir()], ".xml")


def resolve(name_or_path: str | Path) -> Path:
    """A bundled scenario's name, a generated track's (``gen-medium-1234``:
    :mod:`lkbench.scenario.tracksets`), or the path of a scenario file, -> its path."""
    from lkbench.scenario.tracksets import generated_file, is_generated

    if is_generated(name_or_path) and not Path(name_or_path).exists():
        return generated_file(str(name_or_path))
    return resolve_input(name_or_path, [bundled_dir()], (".xml",), "scenario", ScenarioError)


def load(name_or_path: str | Path) -> Scenario:
    """Read, validate and check a scenario; raise ScenarioError listing every problem."""
    path = resolve(name_or_path)
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ScenarioError(
            [Problem(str(path), 0, f"file is {size} bytes; the limit is {MAX_FILE_BYTES}")]
        )
    return parse(path.read_bytes(), str(path))


def with_learned_laps(scenario: Scenario, laps: int | None) -> Scenario:
    """The scenario with another number of laps that count as learned (None or 0: its
    own), as a run's ``--learned-laps`` asks."""
    if not laps:
        return scenario
    episode = dataclasses.replace(scenario.episode, learned_laps=laps)
    return dataclasses.replace(scenario, episode=episode)


def _meaning_of_invalid(scenario: Scenario, lines: dict[str, int]) -> list[Problem]:
    """The checks of meaning of a Scenario built from an invalid file, or none where
    the invalid values stop them (an unknown road has no lanes to count)."""
    try:
        return check_meaning(scenario, lines)
    except (KeyError, ValueError, TypeError, AttributeError, IndexError):
        return []


def parse(data: bytes, file: str = "<string>", check: bool = True) -> Scenario:
    """A Scenario from the bytes of a scenario file named ``file`` (for messages).

    ``check=False`` skips the checks of meaning (closing, radii, step limit...), for
    tools that handle work-in-progress tracks; XSD validation always runs.
    """
    try:
        scenario, lines = read_document(data, file)
    except InvalidScenario as err:  # the meaning's problems too, where they can be told
        if check and err.partial is not None:
            raise ScenarioError(err.problems + _meaning_of_invalid(*err.partial)) from None
        raise
    if check:
        problems = check_meaning(scenario, lines)
        if problems:
            raise ScenarioError(problems)
    return scenario
