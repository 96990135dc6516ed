"""Scenario files as XML: parse and validate against the bundled XSD, build the
:class:`~lkbench.world.spec.Scenario`, and write one back (every attribute explicit).

After validation every attribute is present and well typed (the XSD fills in its
defaults), so building reads them without further checks; the element lines are kept
for the checks of meaning to report ``FILE:LINE``.
"""

from __future__ import annotations

import math
from functools import cache
from importlib import resources
from pathlib import Path

from lxml import etree

from lkbench.core.errors import Problem, ScenarioError
from lkbench.core.safexml import safe_parser
from lkbench.world.dynamics import VehicleParams
from lkbench.world.segments import Arc, Clothoid, Segment, Straight
from lkbench.world.spec import (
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

#: Largest scenario file accepted (bytes). Real scenarios are a few kB.
MAX_FILE_BYTES = 1 << 20


class InvalidScenario(ScenarioError):
    """A well-formed file the XSD refuses; ``partial`` is the Scenario (and element
    lines) that its valid parts still make, when they make one, so that the checks of
    meaning can report their problems too: all the problems of a file at once."""

    def __init__(
        self, problems: list[Problem], partial: tuple[Scenario, dict[str, int]] | None
    ) -> None:
        super().__init__(problems)
        self.partial = partial


def read_document(data: bytes, file: str) -> tuple[Scenario, dict[str, int]]:
    """The Scenario of a file's bytes and the line of each element (for messages);
    ScenarioError on a file that is not well-formed, InvalidScenario on one that is not
    valid against the XSD."""
    root, invalid = _parse_and_validate(data, file)
    if invalid:
        raise InvalidScenario(invalid, _lenient_build(root, file))
    lines: dict[str, int] = {}
    return _build(root, file, lines), lines


def _lenient_build(root: etree._Element, file: str) -> tuple[Scenario, dict[str, int]] | None:
    """The Scenario of an invalid document when what it needs is there and well typed
    (an unknown element, say, is only ignored); None when it is not."""
    lines: dict[str, int] = {}
    try:
        return _build(root, file, lines), lines
    except (KeyError, ValueError, TypeError, AttributeError, IndexError):
        return None


def _schema_path() -> Path:
    return Path(str(resources.files("lkbench.scenarios"))) / "schema" / "scenario.xsd"


@cache
def _schema() -> etree.XMLSchema:
    xsd = etree.parse(str(_schema_path()), safe_parser())
    return etree.XMLSchema(xsd, attribute_defaults=True)


def _parse_and_validate(data: bytes, file: str) -> tuple[etree._Element, list[Problem]]:
    """The document's root and what the XSD says is wrong with it (nothing: valid);
    ScenarioError when it is not well-formed XML at all."""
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
        return doc.getroot(), [Problem(file, e.line, e.message) for e in schema.error_log]
    return doc.getroot(), []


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
        vehicle=VehicleParams(grip=float(veh["grip"]), model=veh["model"]),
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
    etree.SubElement(
        root, "vehicle", grip=_num(scenario.vehicle.grip), model=scenario.vehicle.model
    )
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
