"""``lkbench scenario close``: the one segment that closes a nearly closed track.

A segment track closes when its last segment ends where the first began, heading the
same way. Authoring one by hand, the last length or angle is rarely exact. From the
end pose (x, y, heading h, the start at the origin heading +x) one segment closes the
track when:

- h is about 0 and the start lies straight ahead: a straight of the distance;
- otherwise an arc turning by -h whose chord points at the start: an arc of constant
  curvature turning by t moves along its chord, in the direction h + t/2, by
  2 R sin(|t| / 2), so the start must lie in that direction, and R follows from the
  distance.

Anything else (the start beside the end's line, the chord pointing elsewhere) takes
more than one segment: that is said, with by how much it misses. The closed file is
then checked as every scenario is (a closing arc too tight for the road is refused).
"""

from __future__ import annotations

import math
from pathlib import Path

from lxml import etree

from lkbench.core.errors import InputError, ScenarioError
from lkbench.core.jsonio import write_atomic
from lkbench.core.safexml import safe_parser
from lkbench.scenario.checks import CLOSING_TOLERANCE_DEG, CLOSING_TOLERANCE_M, check_meaning
from lkbench.scenario.xml import read_document
from lkbench.world.segments import Arc, Segment, Straight, closing_gap, trace
from lkbench.world.spec import SegmentTrack


def closing_segment(segments: tuple[Segment, ...]) -> Straight | Arc:
    """The straight or arc that closes ``segments``; InputError saying why none does."""
    gap_m, gap_deg = closing_gap(segments)
    if gap_m <= CLOSING_TOLERANCE_M and gap_deg <= CLOSING_TOLERANCE_DEG:
        raise InputError("the track closes already: nothing to append")
    end = trace(segments)[-1]
    heading = (end.heading + math.pi) % (2 * math.pi) - math.pi
    dx, dy = -end.x, -end.y  # from the end to the start
    distance = math.hypot(dx, dy)
    turn = -heading
    if abs(math.degrees(turn)) <= CLOSING_TOLERANCE_DEG:
        along = dx * math.cos(heading) + dy * math.sin(heading)
        beside = abs(dy * math.cos(heading) - dx * math.sin(heading))
        if along > 0 and beside <= CLOSING_TOLERANCE_M:
            return Straight(round(along, 3))
        raise InputError(
            f"the end heads the start's way but lies {beside:.2f} m beside its line "
            f"({along:+.2f} m along it): one straight cannot close it; change a segment"
        )
    chord = heading + turn / 2.0
    along = dx * math.cos(chord) + dy * math.sin(chord)
    beside = abs(dy * math.cos(chord) - dx * math.sin(chord))
    if along <= 0 or beside > CLOSING_TOLERANCE_M:
        raise InputError(
            f"an arc turning {math.degrees(turn):+.2f} degrees (what the heading needs) "
            f"would miss the start by {beside:.2f} m: one segment cannot close it "
            f"(the end is {distance:.2f} m from the start); change a segment"
        )
    radius = distance / (2.0 * math.sin(abs(turn) / 2.0))
    return Arc(round(radius, 4), round(abs(math.degrees(turn)), 5), "left" if turn > 0 else "right")


def close_file(path: Path, out: Path | None = None) -> tuple[Path, Straight | Arc]:
    """Append the closing segment to the scenario file ``path`` (or write the closed
    scenario to ``out``); the file written and the segment. InputError (or
    ScenarioError, naming the file's lines) when no segment closes it or the closed
    scenario has problems."""
    data = path.read_bytes()
    scenario, _lines = read_document(data, str(path))
    if not isinstance(scenario.track, SegmentTrack):
        raise InputError(f"{path}: only a <segments> track can be closed by a segment")
    try:
        segment = closing_segment(scenario.track.segments)
    except InputError as err:
        raise InputError(f"{path}: {err}") from None
    root = etree.fromstring(data, safe_parser())
    container = root.find("track/segments")
    assert container is not None  # a SegmentTrack comes from <segments>
    last = container[-1]
    element = etree.Element(_tag(segment), _attributes(segment))
    element.tail, last.tail = last.tail, container.text  # the children's indentation
    container.append(element)
    closed = etree.tostring(root.getroottree(), xml_declaration=True, encoding="UTF-8") + b"\n"
    target = out or path
    result, lines = read_document(closed, str(target))
    problems = check_meaning(result, lines)
    if problems:
        raise ScenarioError(problems)
    write_atomic(target, closed)
    return target, segment


def _tag(segment: Straight | Arc) -> str:
    return "straight" if isinstance(segment, Straight) else "arc"


def _attributes(segment: Straight | Arc) -> dict[str, str]:
    if isinstance(segment, Straight):
        return {"length": f"{segment.length:g}"}
    return {"radius": f"{segment.radius:g}", "angle": f"{segment.angle:g}", "turn": segment.turn}
