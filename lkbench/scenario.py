"""Scenario files: XML <-> validated, frozen :class:`Scenario`.

A scenario file is parsed defensively (no DTD, no entities, no network, bounded size),
validated against ``scenarios/schema/scenario.xsd``, then checked for meaning (the
track closes, curves are wide enough for the road, the step limit allows the learned
laps...). Every problem becomes one line ``FILE:LINE: message``; all the problems of
a file are reported together in one :class:`ScenarioError`.

The dataclasses are also the Python API: build a Scenario in code and ``save`` it;
``parse(to_xml(s)) == s``. Their defaults equal the XSD's (a test checks it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path

from lxml import etree

from lkbench.dynamics import VehicleModel, VehicleParams
from lkbench.errors import InputError
from lkbench.scr import DEFAULT_BEAMS_DEG
from lkbench.segments import Arc, Clothoid, Segment, Straight, closing_gap, smallest_radius

#: Largest scenario file accepted (bytes). Real scenarios are a few kB.
MAX_FILE_BYTES = 1 << 20
#: A segment track closes when its end is this close to its start (m, degrees).
CLOSING_TOLERANCE_M = 0.5
CLOSING_TOLERANCE_DEG = 1.0


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a scenario file, located by line (0 when unknown)."""

    file: str
    line: int
    message: str

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.message}"


class ProblemsError(InputError):
    """An input file that cannot be used; ``problems`` are its FILE:LINE lines and
    ``str()`` is one line a problem (the CLI prints them and exits 2)."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("\n".join(str(p) for p in problems))


class ScenarioError(ProblemsError):
    """A scenario file (or name) that cannot be used."""


# --- the scenario model --------------------------------------------------------------


@dataclass(frozen=True)
class HighwayRoadTrack:
    """A road shipped with highway-env (or built by lkbench from its lane classes)."""

    road: str
    """Name in :data:`lkbench.backends.highway_roads.HIGHWAY_ROADS`."""
    lanes: int | None = None
    """Lane count for roads that take one; None for the road's own."""


@dataclass(frozen=True)
class SegmentTrack:
    """A loop of segments from the origin heading +x, lanes laid around the axis."""

    segments: tuple[Segment, ...]
    lanes: int = 2
    lane_width: float = 4.0

    @property
    def width(self) -> float:
        return self.lanes * self.lane_width


@dataclass(frozen=True)
class SumoTrack:
    """SUMO plain XML files beside the scenario file, and the loop of edges to drive."""

    nodes: str
    edges: str
    loop: tuple[str, ...]
    connections: str | None = None


TrackSpec = HighwayRoadTrack | SegmentTrack | SumoTrack


@dataclass(frozen=True)
class OpponentSpec:
    """Opponents that lap the track."""

    count: int = 0
    min_speed: float = 6.0
    """Lowest initial and target speed (m/s), drawn uniformly per opponent."""
    max_speed: float = 9.0
    behaviour: str = "idm"
    """Car following: ``idm`` (highway-env's IDM with MOBIL lane changes)."""
    placement: str = "random"
    """``random`` (anywhere 15 m or more from the ego) or ``even`` (spread ahead)."""

    def __post_init__(self) -> None:  # what the XSD checks in a file
        if self.behaviour != "idm":
            raise InputError(f"opponents behaviour must be 'idm', got {self.behaviour!r}")
        if self.placement not in ("random", "even"):
            raise InputError(
                f"opponents placement must be 'random' or 'even', got {self.placement!r}"
            )


@dataclass(frozen=True)
class EgoStart:
    """Where and how the ego starts every episode."""

    start: float = 0.0
    """Distance from the start line along the track axis (m)."""
    lane: int = 0
    """Lane index, 0 the rightmost."""
    speed: float = 0.0
    """Initial speed (m/s)."""


@dataclass(frozen=True)
class EpisodeSpec:
    """Episode length and clock."""

    max_steps: int = 3000
    """Policy steps before truncation (cause ``time-limit``)."""
    simulation_frequency: int = 15
    """Physics steps per simulated second (Hz)."""
    policy_frequency: int = 5
    """Agent decisions per simulated second (Hz); divides simulation_frequency."""
    learned_laps: int = 10
    """Laps completed in one episode that count as "learned" (the paper's 10)."""

    @property
    def policy_dt(self) -> float:
        return 1.0 / self.policy_frequency


@dataclass(frozen=True)
class SensorSpec:
    """Defaults of the env's observation; gymnasium.make keywords override them."""

    noisy: bool = False
    features: str = "lane"
    beams_deg: tuple[float, ...] = DEFAULT_BEAMS_DEG
    """The 19 rangefinder angles (degrees, SCR's clockwise convention: negative = left)."""


@dataclass(frozen=True)
class Scenario:
    """Everything needed to build an env, validated once."""

    name: str
    backend: str
    track: TrackSpec
    opponents: OpponentSpec = field(default_factory=OpponentSpec)
    ego: EgoStart = field(default_factory=EgoStart)
    episode: EpisodeSpec = field(default_factory=EpisodeSpec)
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    sensors: SensorSpec = field(default_factory=SensorSpec)
    description: str = ""
    source: str = field(default="", compare=False)
    """The file it was read from: for messages, and to find files beside it."""

    @property
    def directory(self) -> Path:
        return Path(self.source).parent if self.source else Path.cwd()


# --- finding and loading ------------------------------------------------------------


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
    names = ", ".join(bundled_names())
    raise ScenarioError(
        [Problem(str(name_or_path), 0, f"not a scenario file nor a bundled scenario ({names})")]
    )


def load(name_or_path: str | Path) -> Scenario:
    """Read, validate and check a scenario; raise ScenarioError listing every problem."""
    path = resolve(name_or_path)
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ScenarioError(
            [Problem(str(path), 0, f"file is {size} bytes; the limit is {MAX_FILE_BYTES}")]
        )
    return parse(path.read_bytes(), str(path))


def parse(data: bytes, file: str = "<string>", check: bool = True) -> Scenario:
    """A Scenario from the bytes of a scenario file named ``file`` (for messages).

    ``check=False`` skips the checks of meaning (closing, radii, step limit...), for
    tools that handle work-in-progress tracks; XSD validation always runs.
    """
    root = _parse_and_validate(data, file)
    lines: dict[str, int] = {}
    scenario = _build(root, file, lines)
    if check:
        problems = check_scenario(scenario, lines)
        if problems:
            raise ScenarioError(problems)
    return scenario


@cache
def _schema() -> etree.XMLSchema:
    xsd = etree.parse(str(bundled_dir() / "schema" / "scenario.xsd"), safe_parser())
    return etree.XMLSchema(xsd, attribute_defaults=True)


def safe_parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_pis=True,
    )


def _parse_and_validate(data: bytes, file: str) -> etree._Element:
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError([Problem(file, 0, f"more than {MAX_FILE_BYTES} bytes")])
    for marker in (b"<!DOCTYPE", b"<!ENTITY"):
        at = data.find(marker)
        if at >= 0:
            line = data.count(b"\n", 0, at) + 1
            raise ScenarioError(
                [Problem(file, line, "DOCTYPE and ENTITY declarations are not allowed")]
            )
    try:
        doc = etree.fromstring(data, safe_parser()).getroottree()
    except etree.XMLSyntaxError as err:
        raise ScenarioError(
            [Problem(file, err.lineno or 0, f"not well-formed XML: {err.msg}")]
        ) from None
    schema = _schema()
    if not schema.validate(doc):
        raise ScenarioError([Problem(file, e.line, e.message) for e in schema.error_log])
    return doc.getroot()


# --- XML -> Scenario (after validation: every attribute is there and well typed) -----


def _build(root: etree._Element, file: str, lines: dict[str, int]) -> Scenario:
    """The Scenario of a validated document; ``lines`` gets each element's line."""
    track_el = root.find("track")[0]
    lines["track"] = track_el.sourceline

    def attrs(tag: str) -> dict[str, str]:
        el = root.find(tag)
        lines[tag] = el.sourceline if el is not None else root.sourceline
        return dict(el.attrib) if el is not None else _default_attributes(tag)

    opp, ego, ep, veh, sen = (
        attrs(t) for t in ("opponents", "ego", "episode", "vehicle", "sensors")
    )
    return Scenario(
        name=root.get("name"),
        backend=root.get("backend"),
        track=_build_track(track_el, lines),
        opponents=OpponentSpec(
            int(opp["count"]),
            float(opp["minSpeed"]),
            float(opp["maxSpeed"]),
            opp["behaviour"],
            opp["placement"],
        ),
        ego=EgoStart(float(ego["start"]), int(ego["lane"]), float(ego["speed"])),
        episode=EpisodeSpec(
            int(ep["maxSteps"]),
            int(ep["simulationFrequency"]),
            int(ep["policyFrequency"]),
            int(ep["learnedLaps"]),
        ),
        vehicle=VehicleParams(grip=float(veh["grip"])),
        sensors=SensorSpec(
            sen["noisy"] in ("true", "1"),
            sen["features"],
            tuple(float(a) for a in sen["beams"].split()),
        ),
        description=" ".join((root.findtext("description") or "").split()),
        source=file,
    )


def _build_track(el: etree._Element, lines: dict[str, int]) -> TrackSpec:
    if el.tag == "highwayRoad":
        lanes = el.get("lanes")
        return HighwayRoadTrack(el.get("name"), int(lanes) if lanes else None)
    if el.tag == "sumo":
        return SumoTrack(
            el.get("nodes"), el.get("edges"), tuple(el.get("loop").split()), el.get("connections")
        )
    segments: list[Segment] = []
    for child in el:
        if not isinstance(child.tag, str):
            continue  # a comment
        lines[f"segment{len(segments)}"] = child.sourceline
        a = child.attrib
        if child.tag == "straight":
            segments.append(Straight(float(a["length"])))
        elif child.tag == "arc":
            segments.append(Arc(float(a["radius"]), float(a["angle"]), a["turn"]))
        else:
            segments.append(
                Clothoid(
                    float(a["length"]), float(a["startRadius"]), float(a["endRadius"]), a["turn"]
                )
            )
    return SegmentTrack(tuple(segments), int(el.get("lanes")), float(el.get("laneWidth")))


@cache
def _default_attributes(tag: str) -> dict[str, str]:
    """The XSD's defaults of an optional element that a file leaves out."""
    doc = etree.fromstring(
        f'<scenario version="1" name="x" backend="highway"><track>'
        f'<highwayRoad name="racetrack"/></track><{tag}/></scenario>'
    ).getroottree()
    _schema().validate(doc)
    return dict(doc.getroot().find(tag).attrib)


# --- checks of meaning ----------------------------------------------------------------


def lanes_and_lap(scenario: Scenario) -> tuple[int | None, float | None]:
    """Lane count and lap length (m) of the track axis, each None while unknown before
    a simulation: a segment track says both itself; any other track is asked of its
    backend (:func:`lkbench.backends.track_facts`), the one place that knows it."""
    from lkbench.segments import axis_length

    track = scenario.track
    if isinstance(track, SegmentTrack):
        return track.lanes, axis_length(track.segments)
    from lkbench.backends import track_facts

    return track_facts(scenario)


def check_scenario(scenario: Scenario, lines: dict[str, int] | None = None) -> list[Problem]:
    """Everything wrong with a scenario's meaning, one Problem each."""
    from lkbench.scr import FEATURE_SETS, beams_problem

    lines = lines or {}
    file = scenario.source or "<scenario>"
    problems: list[Problem] = []

    def report(where: str, message: str) -> None:
        problems.append(Problem(file, lines.get(where, 0), message))

    track = scenario.track
    if isinstance(track, SumoTrack) and scenario.backend != "sumo":
        report("track", 'a <sumo> track needs backend="sumo"')
    if isinstance(track, HighwayRoadTrack) and scenario.backend != "highway":
        report("track", 'a <highwayRoad> track needs backend="highway"')
    if isinstance(track, SumoTrack):
        for role, name in (
            ("nodes", track.nodes),
            ("edges", track.edges),
            ("connections", track.connections),
        ):
            if name and not (scenario.directory / name).is_file():
                report("track", f"{role} file {name!r} not found beside the scenario file")
    if isinstance(track, SegmentTrack):
        problems.extend(_check_segments(track, file, lines))

    lanes, length = None, None
    try:
        lanes, length = lanes_and_lap(scenario)
    except ValueError as err:  # a highway-env road that does not take that many lanes
        report("track", str(err))

    opp = scenario.opponents
    if opp.min_speed > opp.max_speed:
        report("opponents", f"opponents minSpeed {opp.min_speed} is above maxSpeed {opp.max_speed}")
    if lanes is not None and scenario.ego.lane >= lanes:
        report(
            "ego", f"ego lane {scenario.ego.lane} does not exist: the road has lanes 0..{lanes - 1}"
        )
    if length is not None and scenario.ego.start >= length:
        report("ego", f"ego start {scenario.ego.start} m is beyond the lap of {length:.1f} m")

    ep = scenario.episode
    if ep.simulation_frequency % ep.policy_frequency:
        report(
            "episode",
            f"policyFrequency {ep.policy_frequency} must divide "
            f"simulationFrequency {ep.simulation_frequency}",
        )
    elif length is not None:
        seconds = ep.max_steps / ep.policy_frequency
        needed = ep.learned_laps * length / seconds
        top = VehicleModel(scenario.vehicle).top_speed()
        if needed > top:
            report(
                "episode",
                f"maxSteps {ep.max_steps} ({seconds:.0f} s at "
                f"{ep.policy_frequency} Hz) cannot allow learnedLaps {ep.learned_laps} of "
                f"{length:.0f} m: that needs {needed:.1f} m/s on average, above the car's "
                f"top speed of {top:.1f} m/s",
            )
    if scenario.sensors.features not in FEATURE_SETS:
        report(
            "sensors",
            f"unknown feature set {scenario.sensors.features!r}; choose one of "
            f"{', '.join(FEATURE_SETS)}",
        )
    beams = beams_problem(scenario.sensors.beams_deg)
    if beams:
        report("sensors", f"sensors beams: {beams}")
    return problems


def _check_segments(track: SegmentTrack, file: str, lines: dict[str, int]) -> list[Problem]:
    problems = []
    half = track.width / 2.0
    for i, seg in enumerate(track.segments):
        radius = smallest_radius(seg)
        inner = radius - half
        if inner < track.lane_width:
            problems.append(
                Problem(
                    file,
                    lines.get(f"segment{i}", 0),
                    f"radius {radius:g} m is too tight for a {track.width:g} m road: its "
                    f"inner edge (radius {inner:g} m) must keep at least a lane width "
                    f"({track.lane_width:g} m); use a radius of at least "
                    f"{half + track.lane_width:g} m",
                )
            )
    gap_m, gap_deg = closing_gap(track.segments)
    if gap_m > CLOSING_TOLERANCE_M or gap_deg > CLOSING_TOLERANCE_DEG:
        problems.append(
            Problem(
                file,
                lines.get("track", 0),
                f"the track does not close: the last segment ends {gap_m:.2f} m and "
                f"{gap_deg:.2f} degrees from the start (tolerance "
                f"{CLOSING_TOLERANCE_M} m, {CLOSING_TOLERANCE_DEG} degree)",
            )
        )
    return problems


# --- Scenario -> XML ----------------------------------------------------------------


def _num(value: float) -> str:
    """Shortest text that reads back as the same float; XSD spells infinity INF."""
    if math.isinf(value):
        return "INF"
    return repr(float(value))


def to_xml(scenario: Scenario) -> bytes:
    """The scenario file of a Scenario, every attribute written out."""
    root = etree.Element(
        "scenario",
        version="1",
        name=scenario.name,
        backend=scenario.backend,
        nsmap={"xsi": "http://www.w3.org/2001/XMLSchema-instance"},
    )
    root.set(
        "{http://www.w3.org/2001/XMLSchema-instance}noNamespaceSchemaLocation",
        "schema/scenario.xsd",
    )
    if scenario.description:
        etree.SubElement(root, "description").text = scenario.description
    track_el = etree.SubElement(root, "track")
    track = scenario.track
    if isinstance(track, HighwayRoadTrack):
        el = etree.SubElement(track_el, "highwayRoad", name=track.road)
        if track.lanes is not None:
            el.set("lanes", str(track.lanes))
    elif isinstance(track, SumoTrack):
        el = etree.SubElement(
            track_el, "sumo", nodes=track.nodes, edges=track.edges, loop=" ".join(track.loop)
        )
        if track.connections:
            el.set("connections", track.connections)
    else:
        el = etree.SubElement(
            track_el, "segments", lanes=str(track.lanes), laneWidth=_num(track.lane_width)
        )
        for seg in track.segments:
            if isinstance(seg, Straight):
                etree.SubElement(el, "straight", length=_num(seg.length))
            elif isinstance(seg, Arc):
                etree.SubElement(
                    el, "arc", radius=_num(seg.radius), angle=_num(seg.angle), turn=seg.turn
                )
            else:
                etree.SubElement(
                    el,
                    "clothoid",
                    length=_num(seg.length),
                    startRadius=_num(seg.start_radius),
                    endRadius=_num(seg.end_radius),
                    turn=seg.turn,
                )
    o = scenario.opponents
    etree.SubElement(
        root,
        "opponents",
        count=str(o.count),
        minSpeed=_num(o.min_speed),
        maxSpeed=_num(o.max_speed),
        behaviour=o.behaviour,
        placement=o.placement,
    )
    e = scenario.ego
    etree.SubElement(root, "ego", start=_num(e.start), lane=str(e.lane), speed=_num(e.speed))
    etree.SubElement(root, "vehicle", grip=_num(scenario.vehicle.grip))
    ep = scenario.episode
    etree.SubElement(
        root,
        "episode",
        maxSteps=str(ep.max_steps),
        simulationFrequency=str(ep.simulation_frequency),
        policyFrequency=str(ep.policy_frequency),
        learnedLaps=str(ep.learned_laps),
    )
    s = scenario.sensors
    etree.SubElement(
        root,
        "sensors",
        noisy="true" if s.noisy else "false",
        features=s.features,
        beams=" ".join(_num(a) for a in s.beams_deg),
    )
    etree.indent(root, space="  ")
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def save(scenario: Scenario, path: str | Path) -> Path:
    """Write a scenario file; return its path."""
    path = Path(path)
    path.write_bytes(to_xml(scenario))
    return path
