"""SCR conformance: each rule of the SCR sensor model, stated once with its source,
checked on every bundled scenario of both backends with the real simulators.

Sources: the SCR championship manual (Loiacono, Cardamone, Lanzi, arXiv:1304.1672,
tables 1-3) and the championship server's sensor code (``scr_server`` of TORCS 1.3.x),
as summarised in ``shared/SCR.md``. The tracks here are the ones the real simulators
build (highway-env's lanes, SUMO's lane shapes); the ego is placed on them through
the SCR adapter, or driven by the env where a rule is about motion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lkbench.agents.scripted import SIMPLE_DRIVER_BEAMS_DEG, CenterlineDriver
from lkbench.backends.base import EgoReading
from lkbench.scenario import bundled_names
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.sensors import KMH, SCRAdapter
from lkbench.world.spec import DEFAULT_BEAMS_DEG
from lkbench.world.track import EDGE_TOLERANCE, Track

#: A beam crossing a curved road meets edges that are polylines through the lanes'
#: shapes: a few centimetres of geometry, not a sign error, separate them.
CURVE_TOLERANCE = 0.15
#: Distance (m) of placed opponents from the ego.
OPPONENT_DISTANCE = 15.0


@pytest.fixture(scope="module", params=bundled_names())
def env(request):
    """The real env of one bundled scenario (one SUMO simulation at a time)."""
    built = LaneKeepingEnv(request.param)
    built.reset(seed=0)
    yield built
    built.close()


def _ego_at(track: Track, s: float, track_pos: float, speed: float = 0.0) -> EgoReading:
    """An ego on the track axis's normal at arc length s, pointing along the tangent."""
    half = track.widths[track.index_at(s)] / 2.0
    x, y, psi = track.pose_at(s, track_pos * half)
    return EgoReading(x, y, psi, speed * math.cos(psi), speed * math.sin(psi))


def _read(track: Track, ego: EgoReading, opponents=(), beams=DEFAULT_BEAMS_DEG, **kw):
    return SCRAdapter(track, beams, **kw).reset(ego, list(opponents))


def _window_extreme(track: Track, values: np.ndarray, metres: float, reduce) -> np.ndarray:
    """``reduce`` (np.max, np.min) of ``values`` over the ``metres`` ahead of each point."""
    n = max(1, int(metres / (track.length / len(track))))
    windows = np.lib.stride_tricks.sliding_window_view(np.concatenate((values, values)), n)
    return reduce(windows[: len(track)], axis=1)


def _flattest_s(track: Track) -> float:
    """Arc length where the next 20 m bend least (a straight where there is one)."""
    return float(
        track.s[int(np.argmin(_window_extreme(track, np.abs(track.curvature), 20, np.max)))]
    )


def _straight_s(track: Track) -> float:
    """Arc length at the start of a 20 m straight (|curvature| < 1e-3 1/m)."""
    s = _flattest_s(track)
    if abs(_window_extreme(track, np.abs(track.curvature), 20, np.max)[track.index_at(s)]) > 1e-3:
        pytest.skip("no straight of 20 m on this track (lane-keeping's lanes are sines)")
    return s


def _curve_s(track: Track, turn: str) -> float:
    """Arc length in the most sustained of the track's left or right curves: the point
    whose curvature, over the 15 m ahead, stays tightest (so the beams see the curve,
    not the next one of an S-bend)."""
    kappa = track.curvature if turn == "left" else -track.curvature
    sustained = _window_extreme(track, kappa, 15.0, np.min)
    i = int(np.argmax(sustained))
    if sustained[i] < 0.005:
        pytest.skip(f"no {turn} curve (radius under 200 m) on this track")
    return float(track.s[i])


# --- rangefinders (manual table 1: "track", 19 beams spanning clockwise from -90 to
# +90 degrees; server: the beam at -90 degrees meets the LEFT border) ----------------


def _assert_left_right(state, track: Track, s: float, tol: float) -> None:
    """track[0] (-90 degrees) reads the distance to the left edge, track[18] the right."""
    half = track.widths[track.index_at(s)] / 2.0
    assert state.track[0] == pytest.approx((1.0 - state.trackPos) * half, abs=tol)
    assert state.track[18] == pytest.approx((1.0 + state.trackPos) * half, abs=tol)


def test_rangefinders_at_the_real_start_read_left_first(env):
    """As the simulator placed the car (in its start lane, along the lane)."""
    st = env.state
    assert abs(st.angle) < 0.05
    _assert_left_right(st, env.track, st.distFromStart, CURVE_TOLERANCE)


@pytest.mark.parametrize("track_pos", [0.4, -0.6])
def test_rangefinder_order_on_a_straight(env, track_pos):
    s = _straight_s(env.track)
    st = _read(env.track, _ego_at(env.track, s, track_pos))
    assert st.trackPos == pytest.approx(track_pos, abs=1e-6)
    _assert_left_right(st, env.track, s, 2 * EDGE_TOLERANCE)
    half = env.track.widths[env.track.index_at(s)] / 2.0
    left, right = (1.0 - track_pos) * half, (1.0 + track_pos) * half
    assert st.track[6] == pytest.approx(left / math.sin(math.radians(30)), abs=0.1)  # -30
    assert st.track[12] == pytest.approx(right / math.sin(math.radians(30)), abs=0.1)  # +30


@pytest.mark.parametrize("turn", ["left", "right"])
def test_rangefinder_order_inside_a_curve(env, turn):
    s = _curve_s(env.track, turn)
    st = _read(env.track, _ego_at(env.track, s, 0.3))
    _assert_left_right(st, env.track, s, CURVE_TOLERANCE)
    # Ahead, the road bends towards the turn: a beam turned that way reaches further
    # (SimpleDriver's "turn on the right" test: track[10] at +10 beats track[8] at -10).
    towards = st.track[8] if turn == "left" else st.track[10]
    away = st.track[10] if turn == "left" else st.track[8]
    assert towards > away


def test_custom_beam_angles_are_clockwise_in_the_clients_order(env):
    """A client chooses its 19 angles at start (manual, section 6), in any order."""
    s = _flattest_s(env.track)
    ego = _ego_at(env.track, s, 0.2)
    default = _read(env.track, ego)
    simple = _read(env.track, ego, beams=SIMPLE_DRIVER_BEAMS_DEG)
    for k, angle in enumerate(SIMPLE_DRIVER_BEAMS_DEG):
        if angle in DEFAULT_BEAMS_DEG:
            assert simple.track[k] == pytest.approx(default.track[DEFAULT_BEAMS_DEG.index(angle)])
    assert simple.track[8] < simple.track[10]  # -5 looks left, nearer the left edge (0.2)
    backwards = _read(env.track, ego, beams=tuple(reversed(DEFAULT_BEAMS_DEG)))
    np.testing.assert_allclose(backwards.track, default.track[::-1])


def test_rangefinders_read_minus_one_off_the_track(env):
    s = _flattest_s(env.track)
    for track_pos in (1.2, -1.05, 3.0):
        st = _read(env.track, _ego_at(env.track, s, track_pos))
        assert np.all(st.track == -1.0), track_pos
    assert np.all(_read(env.track, _ego_at(env.track, s, 0.95)).track > 0.0)


# --- opponents (manual table 1: 36 sectors spanning clockwise from -180 to +180;
# server: sector = ((yaw - bearing of the opponent) + 180) / 10) --------------------

#: Where an opponent stands (counter-clockwise angle from the car's axis, degrees)
#: -> the SCR sector it falls in.
PLACEMENTS = {
    "ahead-left": (25.0, 15),  # clockwise -25: [-30, -20)
    "ahead-right": (-25.0, 20),  # clockwise +25: [20, 30)
    "just-left-of-ahead": (3.0, 17),
    "just-right-of-ahead": (-3.0, 18),
    "left": (89.0, 9),  # clockwise -89: [-90, -80)
    "right": (-91.0, 27),  # clockwise +91: [90, 100)
    "behind-left": (175.0, 0),
    "behind-right": (-175.0, 35),
}


@pytest.mark.parametrize("where", sorted(PLACEMENTS))
def test_opponent_sectors_are_clockwise(env, where):
    ccw_deg, sector = PLACEMENTS[where]
    s = _flattest_s(env.track)
    ego = _ego_at(env.track, s, 0.0)
    a = ego.yaw + math.radians(ccw_deg)
    opponent = (ego.x + OPPONENT_DISTANCE * math.cos(a), ego.y + OPPONENT_DISTANCE * math.sin(a))
    st = _read(env.track, ego, [opponent])
    assert int(np.argmin(st.opponents)) == sector
    assert st.opponents[sector] == pytest.approx(OPPONENT_DISTANCE)
    assert np.all(np.delete(st.opponents, sector) == 200.0)


# --- motion: angle, trackPos, speeds (manual table 1) --------------------------------


def _drive(env: LaneKeepingEnv, steps: int, extra_steer: float = 0.0, extra_steps: int = 0):
    """The centerline driver for ``steps``, then its steering plus ``extra_steer``."""
    obs, info = env.reset(seed=0)
    pilot = CenterlineDriver(env.track, env.scenario.vehicle)
    states = [info["scr"]]
    for k in range(steps + extra_steps):
        action = pilot.act(obs, info["scr"])
        if k >= steps:
            action[0] = min(1.0, action[0] + extra_steer)
        obs, _, _, _, info = env.step(action)
        states.append(info["scr"])
    return states


def test_a_left_steer_makes_angle_negative_and_trackpos_grow(env):
    """angle: positive when the car points right of the axis; trackPos: +1 on the left."""
    base = _drive(env, 25, 0.0, 3)
    left = _drive(env, 25, 0.5, 3)
    assert left[25] == base[25]  # the same run up to the steer
    assert left[-1].angle < base[-1].angle - 0.02
    assert left[-1].trackPos > base[-1].trackPos + 0.02


def test_speeds_are_kmh_along_the_car(env):
    states = _drive(env, 40)
    dt = env.scenario.episode.policy_dt
    moving = states[20:]
    assert moving[-1].speedX > 20.0
    # distRaced grows by speedX / 3.6 per second (trapezoid of the readings).
    speeds = np.array([st.speedX for st in moving]) / KMH
    travelled = float(np.sum((speeds[1:] + speeds[:-1]) / 2.0) * dt)
    assert moving[-1].distRaced - moving[0].distRaced == pytest.approx(travelled, rel=0.05)
    assert all(abs(st.speedY) < 0.2 * st.speedX + 1.0 for st in moving)


# --- distances and laps (manual table 1: distFromStart, distRaced) ------------------


def _along(track: Track, adapter: SCRAdapter, s_values) -> list:
    out = []
    for s in s_values:
        ego = _ego_at(track, s % track.length, 0.0, speed=10.0)
        out.append(adapter.read(ego, [], 0.2, 0.0))
    return out


def test_distances_and_laps_across_the_start_line_and_backwards(env):
    track = env.track
    length = track.length
    adapter = SCRAdapter(track)
    adapter.reset(_ego_at(track, length - 20.0, 0.0), [])
    path = np.arange(length - 18.0, 2 * length + 30.0, 2.0)
    forwards = _along(track, adapter, path)
    crossing = next(k for k in range(1, len(forwards)) if forwards[k].distFromStart < 5.0)
    assert forwards[crossing - 1].distFromStart > length - 5.0  # wraps at the start line
    assert all(0.0 <= st.distFromStart < length for st in forwards)
    assert forwards[-1].laps == 1
    assert forwards[-1].distRaced == pytest.approx(path[-1] - (length - 20.0), abs=0.5)
    adapter.reset(_ego_at(track, 20.0, 0.0), [])
    backwards = _along(track, adapter, np.arange(18.0, -50.0, -2.0))
    assert backwards[-1].distFromStart == pytest.approx(length - 48.0, abs=1.0)
    assert backwards[-1].distRaced == pytest.approx(-68.0, abs=1.0)
    assert backwards[-1].laps == 0
    again = _along(track, adapter, np.arange(-48.0, 40.0, 2.0))
    assert again[-1].distRaced == pytest.approx(18.0, abs=1.0)
    assert again[-1].laps == 0  # crossing the line forwards after reversing over it


# --- noise (manual, section 7: -noisy multiplies each reading by a normal factor of
# mean 1 and standard deviation 0.1 for track, 0.02 for opponents) ------------------


def test_noise_is_multiplicative_with_scr_deviations(env):
    s = _flattest_s(env.track)
    ego = _ego_at(env.track, s, 0.3)
    ahead = (ego.x + 20.0 * math.cos(ego.yaw), ego.y + 20.0 * math.sin(ego.yaw))
    clean = _read(env.track, ego, [ahead])
    adapter = SCRAdapter(env.track, noisy=True, rng=np.random.default_rng(7))
    reads = [adapter.reset(ego, [ahead]) for _ in range(3000)]
    near = clean.track < 100.0  # far from the 200 m cap, which clips the noise
    track_factor = np.array([r.track[near] for r in reads]) / clean.track[near]
    assert track_factor.mean() == pytest.approx(1.0, abs=0.01)
    assert track_factor.std() == pytest.approx(0.10, abs=0.01)
    sector = int(np.argmin(clean.opponents))
    opp_factor = np.array([r.opponents[sector] for r in reads]) / clean.opponents[sector]
    assert opp_factor.mean() == pytest.approx(1.0, abs=0.003)
    assert opp_factor.std() == pytest.approx(0.02, abs=0.002)
