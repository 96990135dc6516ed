"""``lkbench scenario close``: the one straight or arc that closes a nearly closed
segment track, or why none does."""

from __future__ import annotations

from pathlib import Path

import pytest

from lkbench.scenario import load
from lkbench.scenario.closing import closing_segment
from lkbench.testing import invoke
from lkbench.world.segments import Arc, Straight, closing_gap

HEADER = """<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="loop" backend="highway">
  <track>
    <segments lanes="2" laneWidth="4">
{segments}
    </segments>
  </track>
  <opponents count="0"/>
  <ego start="5" lane="0" speed="0"/>
</scenario>
"""


def _file(tmp_path: Path, *segments: str) -> Path:
    path = tmp_path / "loop.xml"
    path.write_text(HEADER.format(segments="\n".join(f"      {s}" for s in segments)))
    return path


STADIUM = ('<straight length="100"/>', '<arc radius="50" angle="180" turn="left"/>',
           '<straight length="100"/>')  # fmt: skip


def test_a_missing_straight_is_found():
    segments = (Straight(90), Arc(50, 180, "left"), Straight(100), Arc(50, 180, "left"))
    assert closing_segment(segments) == Straight(10.0)


@pytest.mark.parametrize("turn", ["left", "right"])
def test_a_short_last_arc_is_completed(turn):
    segments = (Straight(100), Arc(50, 180, turn), Straight(100), Arc(50, 177.5, turn))
    closing = closing_segment(segments)
    assert isinstance(closing, Arc) and closing.turn == turn
    assert closing.angle == pytest.approx(2.5) and closing.radius == pytest.approx(50, rel=1e-3)
    gap_m, gap_deg = closing_gap((*segments, closing))
    assert gap_m < 0.01 and gap_deg < 0.01


def test_the_file_is_closed_validated_and_keeps_its_comments(tmp_path):
    path = _file(tmp_path, "<!-- the back straight -->", *STADIUM,
                 '<arc radius="50" angle="178" turn="left"/>')  # fmt: skip
    out = tmp_path / "closed.xml"
    done = invoke("scenario", "close", str(path), "-o", str(out))
    assert done.returncode == 0, done.stderr
    assert "closed by Arc(radius=50" in done.stdout
    text = out.read_text()
    assert "<!-- the back straight -->" in text
    assert '      <arc radius="50" angle="2" turn="left"/>\n    </segments>' in text
    load(out)  # valid: it closes
    assert 'angle="2"' not in path.read_text()  # the original is untouched with -o
    assert invoke("scenario", "close", str(path)).returncode == 0  # in place
    load(path)


def test_what_one_segment_cannot_close_is_one_line_and_exit_2(tmp_path):
    path = _file(tmp_path, *STADIUM, '<arc radius="40" angle="180" turn="left"/>')
    before = path.read_text()
    refused = invoke("scenario", "close", str(path))
    assert refused.returncode == 2
    assert "lies 20.00 m beside its line (+0.00 m along it): one straight cannot" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1 and path.read_text() == before


def test_a_closed_track_and_a_road_of_highway_env_are_refused(tmp_path):
    closed = _file(tmp_path, *STADIUM, '<arc radius="50" angle="180" turn="left"/>')
    assert "closes already" in invoke("scenario", "close", str(closed)).stderr
    road = Path(__file__).resolve().parents[2] / "scenarios" / "racetrack.xml"
    refused = invoke("scenario", "close", str(road), "-o", str(tmp_path / "x.xml"))
    assert refused.returncode == 2 and "only a <segments> track" in refused.stderr


def test_an_arc_that_would_miss_says_by_how_much():
    segments = (Straight(100), Arc(50, 180, "left"), Straight(60), Arc(50, 90, "left"))
    with pytest.raises(ValueError, match=r"an arc turning \+90.00 degrees .* would miss the start"):
        closing_segment(segments)
