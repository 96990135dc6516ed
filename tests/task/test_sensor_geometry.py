"""The SCR adapter's signs and units on hand-made geometry (a stadium, a circle)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lkbench.backends.base import EgoReading
from lkbench.task.sensors import KMH, SCRAdapter
from lkbench.testing import circle_track, stadium_track, sumo_stadium_track
from lkbench.world.track import EDGE_TOLERANCE

WIDTH = 10.0


@pytest.fixture(scope="module", params=["points", "sumo"])
def stadium(request):
    """The same stadium from a hand-made polyline and as a SUMO network."""
    build = stadium_track if request.param == "points" else sumo_stadium_track
    return build(straight=500.0, radius=60.0, width=WIDTH)


def read(track, x, y, yaw=0.0, speed=10.0, opponents=()):
    adapter = SCRAdapter(track)
    ego = EgoReading(x, y, yaw, speed * math.cos(yaw), speed * math.sin(yaw))
    return adapter.reset(ego, list(opponents))


def test_left_of_axis_is_positive_track_pos(stadium):
    assert read(stadium, 100.0, 2.5).trackPos == pytest.approx(0.5)
    assert read(stadium, 100.0, -2.5).trackPos == pytest.approx(-0.5)
    assert read(stadium, 100.0, 5.0).trackPos == pytest.approx(1.0)


def test_yawed_right_of_track_is_positive_angle(stadium):
    assert read(stadium, 100.0, 0.0, yaw=-0.2).angle == pytest.approx(0.2)
    assert read(stadium, 100.0, 0.0, yaw=0.3).angle == pytest.approx(-0.3)


def test_speed_in_kmh_along_car_axis(stadium):
    st = read(stadium, 100.0, 0.0, yaw=0.1, speed=10.0)
    assert st.speedX == pytest.approx(10.0 * KMH)
    assert st.speedY == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("offset", [0.0, 1.5, -3.0])
def test_rangefinders_on_a_straight(stadium, offset):
    st = read(stadium, 100.0, offset)
    beams = dict(zip(range(-90, 91, 10), st.track, strict=True))
    tol = EDGE_TOLERANCE  # edges are simplified polylines, accurate to this
    left, right = WIDTH / 2 - offset, WIDTH / 2 + offset
    # SCR's clockwise beams: negative angles look left.
    assert beams[-90] == pytest.approx(left, abs=tol)
    assert beams[90] == pytest.approx(right, abs=tol)
    assert beams[-30] == pytest.approx(left / math.sin(math.radians(30)), abs=2 * tol)
    assert beams[60] == pytest.approx(right / math.sin(math.radians(60)), abs=2 * tol)
    assert beams[0] == pytest.approx(200.0)  # 400 m of straight ahead: capped


def test_rangefinders_read_minus_one_off_track(stadium):
    st = read(stadium, 100.0, 5.5)
    assert st.trackPos > 1.0
    assert np.all(st.track == -1.0)


def test_opponent_straight_ahead_is_in_the_front_sector(stadium):
    st = read(stadium, 100.0, 0.0, opponents=[(120.0, 0.5)])
    assert int(np.argmin(st.opponents)) == 17  # 0.5 m left: clockwise bearings [-10, 0)
    assert st.opponents[17] == pytest.approx(math.hypot(20.0, 0.5))
    assert np.all(np.delete(st.opponents, 17) == 200.0)


def test_opponent_behind_and_right(stadium):
    st = read(stadium, 100.0, 0.0, opponents=[(80.0, -0.5), (100.0, -30.0)])
    # Behind, 0.5 m right: clockwise bearing just below 180, sector 35 ([170, 180)).
    assert st.opponents[35] == pytest.approx(math.hypot(20.0, 0.5))
    assert st.opponents[27] == pytest.approx(30.0)  # straight right: [90, 100)


def test_opponent_beyond_range_is_not_seen(stadium):
    st = read(stadium, 100.0, 0.0, opponents=[(350.0, 0.0)])
    assert np.all(st.opponents == 200.0)


def _drive_around(track, adapter, s_values):
    state = None
    for s in s_values:
        x, y, psi = track.pose_at(s % track.length)
        state = adapter.read(
            EgoReading(x, y, psi, 10 * math.cos(psi), 10 * math.sin(psi)), [], 0.2, 0.0
        )
    return state


def test_laps_count_across_the_start_line():
    track = circle_track(radius=50.0, width=WIDTH)
    adapter = SCRAdapter(track)
    x, y, psi = track.pose_at(track.length - 20.0)
    adapter.reset(EgoReading(x, y, psi, 0.0, 0.0), [])
    s_path = np.arange(track.length - 20.0, track.length * 4.0 - 10.0, 2.0)  # 3 laps + 10 m
    st = _drive_around(track, adapter, s_path)
    assert st.laps == 3
    assert st.distRaced == pytest.approx(s_path[-1] - s_path[0], abs=1e-6)
    assert 0.0 <= st.distFromStart < track.length
    assert st.lastLapTime == pytest.approx(track.length / 2.0 * 0.2, rel=0.02)


def test_driving_backwards_over_the_start_line_does_not_count():
    track = circle_track(radius=50.0, width=WIDTH)
    adapter = SCRAdapter(track)
    x, y, psi = track.pose_at(20.0)
    adapter.reset(EgoReading(x, y, psi, 0.0, 0.0), [])
    backwards = np.arange(20.0, -track.length - 40.0, -2.0)
    st = _drive_around(track, adapter, backwards)
    assert st.laps == 0
    assert st.distRaced < -track.length
    forwards_again = np.arange(backwards[-1], 60.0, 2.0)
    st = _drive_around(track, adapter, forwards_again)
    assert st.laps == 0  # back where it started plus 40 m: no lap


def test_circle_curvature_and_labels():
    track = circle_track(radius=50.0, width=WIDTH)
    assert np.allclose(track.curvature, 1 / 50.0, rtol=1e-3)
    assert track.is_curve.all()
    assert track.length == pytest.approx(2 * math.pi * 50.0, rel=1e-3)


def test_stadium_labels_straights_and_curves(stadium):
    assert not stadium.is_curve[stadium.index_at(250.0)]
    assert stadium.is_curve[stadium.index_at(500.0 + 0.5 * math.pi * 60.0)]


def test_projection_hint_walks_and_recovers(stadium):
    p = stadium.project(100.0, 1.0)
    far = stadium.project(400.0, 119.0, p.index)  # far from the hint: global fallback
    assert far.s == pytest.approx(500 + math.pi * 60 + 100.0, abs=0.5)
    assert far.r == pytest.approx(1.0, abs=1e-6)


def test_scr_state_deep_copies_are_equal_and_independent(stadium):
    import copy

    st = read(stadium, 100.0, 1.0, opponents=[(120.0, 0.5)])
    clone = copy.deepcopy(st)
    assert clone == st and clone is not st
    clone.track[0] = -5.0
    assert st.track[0] != -5.0
