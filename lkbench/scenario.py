"""Scenario files: XML -> validated, frozen :class:`Scenario`.

A scenario file is parsed defensively (no DTD, no entities, no network, bounded size)
and validated against ``scenarios/schema/scenario.xsd``; then semantic checks run.
Every problem becomes one line ``FILE:LINE: message``; all problems of a file are
reported together in one :class:`ScenarioError`.

Defaults live in one place, the XSD: validation fills in absent attributes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path

from lxml import etree

from lkbench.dynamics import VehicleParams

#: Largest scenario file accepted (bytes). Real scenarios are a few kB.
MAX_FILE_BYTES = 1 << 20


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a scenario file, located by line (0 when unknown)."""

    file: str
    line: int
    message: str

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.message}"


class ScenarioError(ValueError):
    """A scenario file (or name) that cannot be used; ``str()`` is one line a problem."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("\n".join(str(p) for p in problems))


@dataclass(frozen=True)
class HighwayRoadTrack:
    """A road shipped with highway-env (or built by lkbench from its lane classes)."""

    road: str
    """Name in :data:`lkbench.roads.HIGHWAY_ROADS`."""
    lanes: int | None
    """Lane count for roads that take one; None for the road's own."""


@dataclass(frozen=True)
class OpponentSpec:
    """IDM opponents that lap the track."""

    count: int
    min_speed: float
    """Lowest initial and target speed (m/s), drawn uniformly per opponent."""
    max_speed: float


@dataclass(frozen=True)
class EgoStart:
    """Where and how the ego starts every episode."""

    start: float
    """Distance from the start line along the track axis (m)."""
    lane: int
    """Lane index, 0 the rightmost."""
    speed: float
    """Initial speed (m/s)."""


@dataclass(frozen=True)
class EpisodeSpec:
    """Episode length and clock."""

    max_steps: int
    """Policy steps before truncation (cause ``time-limit``)."""
    simulation_frequency: int
    """Physics steps per simulated second (Hz)."""
    policy_frequency: int
    """Agent decisions per simulated second (Hz); divides simulation_frequency."""
    learned_laps: int
    """Laps completed in one episode that count as "learned" (the paper's 10)."""

    @property
    def policy_dt(self) -> float:
        return 1.0 / self.policy_frequency


@dataclass(frozen=True)
class Scenario:
    """Everything needed to build an env, validated once."""

    name: str
    backend: str
    track: HighwayRoadTrack
    opponents: OpponentSpec
    ego: EgoStart
    episode: EpisodeSpec
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    description: str = ""
    source: str = ""
    """The file it was read from, for messages."""


def bundled_dir() -> Path:
    """Directory of the scenarios shipped with lkbench."""
    return Path(str(resources.files("lkbench.scenarios")))


def bundled_names() -> list[str]:
    return sorted(p.name.removesuffix(".xml") for p in bundled_dir().glob("*.xml"))


def resolve(name_or_path: str | Path) -> Path:
    """A bundled scenario's name, or the path of a scenario file, -> its path."""
    path = Path(name_or_path)
    if path.suffix == ".xml" or path.exists():
        if not path.is_file():
            raise ScenarioError([Problem(str(path), 0, "no such scenario file")])
        return path
    candidate = bundled_dir() / f"{name_or_path}.xml"
    if candidate.is_file():
        return candidate
    raise ScenarioError(
        [
            Problem(
                str(name_or_path),
                0,
                f"not a scenario file nor a bundled scenario ({', '.join(bundled_names())})",
            )
        ]
    )


def load(name_or_path: str | Path) -> Scenario:
    """Read, validate and check a scenario; raise ScenarioError listing every problem."""
    path = resolve(name_or_path)
    root = _parse_and_validate(path)
    problems: list[Problem] = []
    scenario = _build(root, str(path), problems)
    if problems:
        raise ScenarioError(problems)
    return scenario


@cache
def _schema() -> etree.XMLSchema:
    xsd = etree.parse(str(bundled_dir() / "schema" / "scenario.xsd"), _safe_parser())
    return etree.XMLSchema(xsd, attribute_defaults=True)


def _safe_parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_pis=True,
    )


def _parse_and_validate(path: Path) -> etree._Element:
    file = str(path)
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ScenarioError(
            [
                Problem(
                    file,
                    0,
                    f"file is {size} bytes; scenario files are limited to {MAX_FILE_BYTES} bytes",
                )
            ]
        )
    data = path.read_bytes()
    for marker in (b"<!DOCTYPE", b"<!ENTITY"):
        at = data.find(marker)
        if at >= 0:
            line = data.count(b"\n", 0, at) + 1
            raise ScenarioError(
                [Problem(file, line, "DOCTYPE and ENTITY declarations are not allowed")]
            )
    try:
        doc = etree.fromstring(data, _safe_parser(), base_url=file).getroottree()
    except etree.XMLSyntaxError as err:
        line = err.lineno or 0
        raise ScenarioError([Problem(file, line, f"not well-formed XML: {err.msg}")]) from None
    schema = _schema()
    if not schema.validate(doc):
        raise ScenarioError([Problem(file, e.line, _tidy(e.message)) for e in schema.error_log])
    return doc.getroot()


def _tidy(message: str) -> str:
    """lxml's schema messages name elements as "Element 'x'"; keep them short."""
    return message.replace("{http://www.w3.org/2001/XMLSchema}", "xs:")


def _build(root: etree._Element, file: str, problems: list[Problem]) -> Scenario:
    from lkbench.roads import HIGHWAY_ROADS

    track_el = root.find("track")[0]
    road = track_el.get("name")
    lanes = int(track_el.get("lanes")) if track_el.get("lanes") else None
    lane_count = lanes
    try:
        lane_count = HIGHWAY_ROADS[road](lanes).lane_count
    except ValueError as err:
        problems.append(Problem(file, track_el.sourceline, str(err)))

    opp = _element(root, "opponents")
    opponents = OpponentSpec(
        int(opp.get("count")), float(opp.get("minSpeed")), float(opp.get("maxSpeed"))
    )
    if opponents.min_speed > opponents.max_speed:
        problems.append(Problem(file, opp.line, "opponents minSpeed is above maxSpeed"))

    ego_el = _element(root, "ego")
    ego = EgoStart(float(ego_el.get("start")), int(ego_el.get("lane")), float(ego_el.get("speed")))
    if lane_count is not None and ego.lane >= lane_count:
        problems.append(
            Problem(
                file,
                ego_el.line,
                f"ego lane {ego.lane} does not exist: the road has lanes 0..{lane_count - 1}",
            )
        )

    ep = _element(root, "episode")
    episode = EpisodeSpec(
        int(ep.get("maxSteps")),
        int(ep.get("simulationFrequency")),
        int(ep.get("policyFrequency")),
        int(ep.get("learnedLaps")),
    )
    if episode.simulation_frequency % episode.policy_frequency:
        problems.append(
            Problem(
                file,
                ep.line,
                f"policyFrequency {episode.policy_frequency} "
                f"must divide simulationFrequency {episode.simulation_frequency}",
            )
        )
    vehicle = VehicleParams(grip=float(_element(root, "vehicle").get("grip")))
    description = " ".join((root.findtext("description") or "").split())
    return Scenario(
        name=root.get("name"),
        backend=root.get("backend"),
        track=HighwayRoadTrack(road, lanes),
        opponents=opponents,
        ego=ego,
        episode=episode,
        vehicle=vehicle,
        description=description,
        source=file,
    )


class _Attrs(dict[str, str]):
    """An element's attributes (defaults filled in) and its line."""

    line: int = 0


def _element(root: etree._Element, tag: str) -> _Attrs:
    """Attributes of an optional element; the XSD's defaults when it is absent."""
    found = root.find(tag)
    attrs = _Attrs(found.attrib if found is not None else _default_attributes(tag))
    attrs.line = found.sourceline if found is not None else root.sourceline
    return attrs


@cache
def _default_attributes(tag: str) -> dict[str, str]:
    doc = etree.fromstring(
        f'<scenario version="1" name="x" backend="highway"><track>'
        f'<highwayRoad name="racetrack"/></track><{tag}/></scenario>'
    ).getroottree()
    _schema().validate(doc)
    return dict(doc.getroot().find(tag).attrib)
