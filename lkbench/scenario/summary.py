"""What ``lkbench scenario show``, ``lkbench scenarios`` and ``lkbench scenario
validate`` report: a scenario's facts as rows, each built from the scenario's compiled
Track (its backend builds it; no episode runs)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from lkbench.core.errors import Problem, ScenarioError
from lkbench.scenario import bundled_names, load
from lkbench.scenario.tracks import compiled_track
from lkbench.world.spec import Scenario


def describe(scenario: Scenario) -> list[tuple[str, str]]:
    """``scenario show``'s rows: (what, value)."""
    track, lanes = compiled_track(scenario)
    summary = track.summary()
    curvature = track.curvature
    ep, opp, ego = scenario.episode, scenario.opponents, scenario.ego
    return [
        ("description", scenario.description or "-"),
        ("backend", scenario.backend),
        ("lap length", f"{summary['length_m']:.1f} m"),
        ("road width", f"{summary['width_m']:.1f} m, {lanes} lanes"),
        ("curves", f"{summary['curve_share']:.0%} of the lap"),
        ("tightest radius", f"{summary['min_radius_m']:.1f} m"),
        ("curvature range", f"{curvature.min():+.4f} .. {curvature.max():+.4f} 1/m (+ left)"),
        (
            "opponents",
            f"{opp.count} ({opp.behaviour}, {opp.min_speed:g}-{opp.max_speed:g} m/s, "
            f"{opp.placement})",
        ),
        ("ego start", f"{ego.start:g} m, lane {ego.lane}, {ego.speed:g} m/s"),
        (
            "episode",
            f"{ep.max_steps} steps at {ep.policy_frequency} Hz "
            f"(physics {ep.simulation_frequency} Hz), learned = {ep.learned_laps} laps",
        ),
        ("vehicle", f"{scenario.vehicle.model} model, grip mu = {scenario.vehicle.grip:g}"),
        ("sensors", f"features {scenario.sensors.features}, noisy {scenario.sensors.noisy}"),
    ]


#: Columns of :func:`bundled_rows`.
BUNDLED_COLUMNS = ("name", "backend", "lap m", "lanes", "opponents", "curves", "min R m")


def bundled_rows() -> list[tuple[str, ...]]:
    """``lkbench scenarios``' rows, one per bundled scenario."""
    rows: list[tuple[str, ...]] = []
    for name in bundled_names():
        scenario = load(name)
        track, lanes = compiled_track(scenario)
        summary = track.summary()
        rows.append(
            (
                scenario.name,
                scenario.backend,
                f"{summary['length_m']:.0f}",
                str(lanes),
                str(scenario.opponents.count),
                f"{summary['curve_share']:.0%}",
                f"{summary['min_radius_m']:.0f}",
            )
        )
    return rows


@dataclass(frozen=True)
class Validation:
    """One file's verdict: its scenario when valid, else its problems."""

    file: str
    scenario: Scenario | None
    problems: tuple[Problem, ...] = ()


def validate_files(files: Iterable[str]) -> list[Validation]:
    """Load each file (or bundled name) and keep every problem, file by file."""
    results = []
    for file in files:
        try:
            results.append(Validation(file, load(file)))
        except ScenarioError as err:
            results.append(Validation(file, None, tuple(err.problems)))
    return results
