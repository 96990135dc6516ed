"""highway-env's opponents on the fast path: its IDM vehicles, in the Track's frame.

On a highway-env road every opponent is an ``IDMVehicle``: a kinematic bicycle that
``ControlledVehicle``'s lateral controller steers along its target lane (cutting curves
by a few decimetres), that the IDM drives behind the car ahead on its lane of the road
edge it is on (``Road.neighbour_vehicles``: cars on other edges are not seen), that
MOBIL moves to a side lane once a second when that lane lets it accelerate at least
0.2 m/s^2 more without making the car behind it there brake harder than 2 m/s^2
(politeness 0), and that a contact pushes (:mod:`lkbench.fast.collisions`). This module
is that vehicle, function for function: it moves in the world as highway-env's does,
and where highway-env measures it on its lane (the lane's own coordinates) it is
measured on the Track's offset lines (arc length ``s`` and offset ``r`` from the axis,
by the Track's projection). Without the lanes' exact arcs the two paths' opponents
drift apart by about 0.1 m a lap on racetrack (tests/fast/test_equivalence.py).

Cars are numbered as in ``opp``: opponents 0..k-1, then the ego (k). highway-env
measures a car on a lane by the lane's own coordinates, so an opponent sees the ego
where the ego projects onto the opponent's stretch of the Track (a local walk from
the opponent's place, :func:`ego_as_seen`), once a policy step, not where the ego's
own SCR projection puts it (which, for a car off the road, may be another stretch of
the Track). The ego is no ``ControlledVehicle``: it has no target speed, so highway-
env's IDM, asked how the ego would brake behind an opponent changing into its lane,
answers with a brake far beyond MOBIL's limit (its target speed is 0), and an
opponent never changes lane in front of a moving ego.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lkbench.fast.collisions import (
    CAR_LENGTH,
    TAU_PURSUIT,
    heading_reference,
    not_zero,
    push_of,
    steering_of,
)
from lkbench.fast.geometry import index_at, lane_offset, pose_at, project, wrap_angle

#: An opponent's row of ``opp``: arc length, lane (the one it is on), speed; then,
#: on highway-env's roads, its offset from the axis (m, left), its world pose (x, y,
#: heading), the push it gets at its next step (world x, y; 0 0: none), the lane it
#: steers to and MOBIL's timer (s). SUMO's lane followers use the first three.
OPP_S, OPP_LANE, OPP_V, OPP_R, OPP_X, OPP_Y, OPP_HEADING = range(7)
OPP_PUSH_X, OPP_PUSH_Y, OPP_TARGET, OPP_TIMER = range(7, 11)
OPP_SIZE = 11

#: highway-env's IDMVehicle: accelerations (m/s^2), jam distance (m, 5 m plus a car
#: length), time headway (s), exponent; MOBIL's gain and imposed-braking thresholds
#: (m/s^2) and its decision period (s); Vehicle's speed limits and AbstractLane's
#: default speed limit (m/s).
ACC_MAX, COMFORT_ACC, COMFORT_DEC = 6.0, 3.0, 5.0
DISTANCE_WANTED, TIME_WANTED, DELTA = 10.0, 1.5, 4.0
MIN_ACC_GAIN, MAX_BRAKING_IMPOSED, LANE_CHANGE_DELAY = 0.2, 2.0, 1.0
MAX_SPEED, MIN_SPEED, LANE_SPEED_LIMIT = 40.0, -40.0, 20.0
NO_CAR = -1


@njit(cache=True, nogil=True)
def start(e, opp, opp_xy, tr, widths, length, lanes):
    """Env e's opponents as highway-env makes them (``make_on_lane``): at their place on
    their lane's centre (``opp_xy``), along its heading, steering to that lane, with
    ``IDMVehicle``'s first MOBIL timer of that position."""
    for j in range(opp.shape[1]):
        row = opp[e, j]
        x, y, heading = opp_xy[e, j, 0], opp_xy[e, j, 1], opp_xy[e, j, 2]
        row[OPP_X], row[OPP_Y], row[OPP_HEADING] = x, y, heading
        row[OPP_R] = lane_offset(tr[5], widths, length, lanes, row[OPP_S], row[OPP_LANE])
        row[OPP_PUSH_X], row[OPP_PUSH_Y] = 0.0, 0.0
        row[OPP_TARGET] = row[OPP_LANE]
        row[OPP_TIMER] = ((x + y) * math.pi) % LANE_CHANGE_DELAY


@njit(cache=True, nogil=True)
def place_all(e, opp, opp_xy):
    """The opponents' world poses (``opp_xy``: centre, heading)."""
    for j in range(opp.shape[1]):
        opp_xy[e, j, 0], opp_xy[e, j, 1] = opp[e, j, OPP_X], opp[e, j, OPP_Y]
        opp_xy[e, j, 2] = opp[e, j, OPP_HEADING]


@njit(cache=True, nogil=True)
def ego_as_seen(e, car, opp, opp_xy, tr, widths, length, seen):
    """Where each opponent sees the ego (``seen``: a row per opponent, arc length and
    offset from the axis): its projection by a walk from the opponent's place; nan
    when the ego is farther from the opponent than the opponent's road edge is long
    (it cannot be on that edge)."""
    for j in range(opp.shape[1]):
        i = index_at(tr[5], length, opp[e, j, OPP_S])
        dx, dy = car[e, 0] - opp_xy[e, j, 0], car[e, 1] - opp_xy[e, j, 1]
        if math.hypot(dx, dy) > tr[11][i] + widths[i] + 2 * CAR_LENGTH:
            seen[j, 0], seen[j, 1] = math.nan, math.nan
            continue
        s, r, _, _, _ = project(tr[0], tr[1], tr[2], tr[3], tr[4], tr[5], tr[6], tr[7], length,
                                car[e, 0], car[e, 1], i)  # fmt: skip
        seen[j, 0], seen[j, 1] = s, r


@njit(cache=True, nogil=True)
def place(e, q, j, opp, ego):
    """Car q's (arc length, offset from the axis, speed, heading) as opponent j sees
    it; ``ego``: the rows of :func:`ego_as_seen`, then the ego's speed and heading."""
    if q == opp.shape[1]:
        seen, v, heading = ego
        return seen[j, 0], seen[j, 1], v, heading
    return opp[e, q, OPP_S], opp[e, q, OPP_R], opp[e, q, OPP_V], opp[e, q, OPP_HEADING]


@njit(cache=True, nogil=True)
def neighbours(e, j, lane, opp, ego, tr, widths, length, lanes):
    """``Road.neighbour_vehicles`` of opponent j on lane ``lane`` of its road edge:
    (the car ahead, the car behind), each NO_CAR when none. A car is on the lane when
    it is within half the lane's width plus 1 m of its centre and from a car length
    before the edge's start to a car length past its end (``on_lane``, margin 1)."""
    s = opp[e, j, OPP_S]
    i = index_at(tr[5], length, s)
    start, edge_length = tr[10][i], tr[11][i]
    centre = lane_offset(tr[5], widths, length, lanes, s, lane)
    reach = widths[i] / lanes / 2.0 + 1.0
    here = along_edge(s, start, length)
    front, rear = NO_CAR, NO_CAR
    s_front, s_rear = math.inf, -math.inf
    for q in range(opp.shape[1] + 1):
        if q == j:
            continue
        qs, qr, _, _ = place(e, q, j, opp, ego)
        along = along_edge(qs, start, length)
        if abs(qr - centre) > reach or not (-CAR_LENGTH <= along < edge_length + CAR_LENGTH):
            continue
        if here <= along and along <= s_front:
            s_front, front = along, q
        if along < here and along > s_rear:
            s_rear, rear = along, q
    return front, rear


@njit(cache=True, nogil=True)
def along_edge(s: float, start: float, length: float) -> float:
    """Arc length from an edge's start, -CAR_LENGTH .. length - CAR_LENGTH."""
    return (s - start + CAR_LENGTH) % length - CAR_LENGTH


@njit(cache=True, nogil=True)
def ahead(s_from: float, s_to: float, length: float) -> float:
    """Arc length from s_from forward to s_to, -length/2 .. length/2 (a lap wrapped)."""
    return (s_to - s_from + length / 2) % length - length / 2


@njit(cache=True, nogil=True)
def desired_gap(v: float, heading: float, front_v: float, front_heading: float) -> float:
    """``IDMVehicle.desired_gap`` of a car behind another (the speed difference is the
    two velocities projected on the follower's heading)."""
    dv = v - front_v * math.cos(front_heading - heading)
    return DISTANCE_WANTED + v * TIME_WANTED + v * dv / (2 * math.sqrt(COMFORT_ACC * COMFORT_DEC))


@njit(cache=True, nogil=True)
def acceleration(e, j, x, front, opp, target, ego, length):
    """``IDMVehicle.acceleration`` of car x behind car ``front`` (NO_CAR: none) as
    opponent j sees them, not clipped: 0 for no car; the ego's target speed is 0 (it
    has none)."""
    k = opp.shape[1]
    if x == NO_CAR:
        return 0.0
    xs, _, v, heading = place(e, x, j, opp, ego)
    wanted = min(max(target[e, x], 0.0), LANE_SPEED_LIMIT) if x < k else 0.0
    a = COMFORT_ACC * (1.0 - (max(v, 0.0) / abs(not_zero(wanted))) ** DELTA)
    if front != NO_CAR:
        fs, _, fv, f_heading = place(e, front, j, opp, ego)
        gap = ahead(xs, fs, length)
        a -= COMFORT_ACC * (desired_gap(v, heading, fv, f_heading) / not_zero(gap)) ** 2
    return a


@njit(cache=True, nogil=True)
def mobil(e, j, lane, opp, target, ego, tr, widths, length, lanes):
    """``IDMVehicle.mobil``: whether opponent j should change to ``lane``."""
    new_front, new_rear = neighbours(e, j, lane, opp, ego, tr, widths, length, lanes)
    args = (opp, target, ego, length)
    if acceleration(e, j, new_rear, j, *args) < -MAX_BRAKING_IMPOSED:
        return False
    old_front, _ = neighbours(e, j, int(opp[e, j, OPP_LANE]), opp, ego, tr, widths, length, lanes)
    gain = acceleration(e, j, j, new_front, *args) - acceleration(e, j, j, old_front, *args)
    return gain >= MIN_ACC_GAIN  # politeness 0: the followers' terms vanish


@njit(cache=True, nogil=True)
def change_lane_policy(e, j, opp, target, ego, tr, widths, length, lanes):
    """``IDMVehicle.change_lane_policy``: during a change, give it up when another
    opponent changing into the same lane is within its wanted gap ahead; else, once a
    LANE_CHANGE_DELAY, the side lane MOBIL recommends (the last of the two)."""
    lane, goal = int(opp[e, j, OPP_LANE]), int(opp[e, j, OPP_TARGET])
    s = opp[e, j, OPP_S]
    if lane != goal:
        edge = tr[10][index_at(tr[5], length, s)]
        xs, _, v, heading = place(e, j, j, opp, ego)
        for q in range(opp.shape[1]):
            same_edge = tr[10][index_at(tr[5], length, opp[e, q, OPP_S])] == edge
            if q == j or not same_edge or opp[e, q, OPP_TARGET] != goal:
                continue
            if opp[e, q, OPP_LANE] == goal:
                continue
            qs, _, qv, q_heading = place(e, q, j, opp, ego)
            d = ahead(xs, qs, length)
            if 0 < d < desired_gap(v, heading, qv, q_heading):
                opp[e, j, OPP_TARGET] = lane
                break
        return
    if not opp[e, j, OPP_TIMER] > LANE_CHANGE_DELAY:
        return
    opp[e, j, OPP_TIMER] = 0.0
    for side in (lane - 1, lane + 1):
        if side < 0 or side >= lanes or abs(opp[e, j, OPP_V]) < 1.0:
            continue
        if mobil(e, j, side, opp, target, ego, tr, widths, length, lanes):
            opp[e, j, OPP_TARGET] = side


@njit(cache=True, nogil=True)
def act(e, j, opp, target, ego, tr, widths, length, lanes):
    """``IDMVehicle.act`` of opponent j: (steering angle, acceleration)."""
    change_lane_policy(e, j, opp, target, ego, tr, widths, length, lanes)
    lane, goal = int(opp[e, j, OPP_LANE]), int(opp[e, j, OPP_TARGET])
    s, r, v, heading = place(e, j, j, opp, ego)
    d_goal = r - lane_offset(tr[5], widths, length, lanes, s, goal)
    later = pose_at(tr[0], tr[1], tr[2], tr[3], tr[4], tr[5], tr[6], length,
                    s + v * TAU_PURSUIT, r)[2]  # fmt: skip
    steer = steering_of(wrap_angle(heading_reference(d_goal, v, later) - heading), v)
    args = (opp, target, ego, length)
    front, _ = neighbours(e, j, lane, opp, ego, tr, widths, length, lanes)
    a = acceleration(e, j, j, front, *args)
    if lane != goal:
        front, _ = neighbours(e, j, goal, opp, ego, tr, widths, length, lanes)
        a = min(a, acceleration(e, j, j, front, *args))
    return steer, min(ACC_MAX, max(-ACC_MAX, a))


@njit(cache=True, nogil=True)
def step(row, dt, steer, accel, tr, widths, length, lanes):
    """``IDMVehicle.step`` of an opponent (``row`` of ``opp``): MOBIL's timer; the
    kinematic bicycle (its velocity along its heading plus the slip angle); the pending
    push; the heading's turn; the speed (within Vehicle's limits); then its place on
    the Track and the lane it is on (``on_state_update``: the nearest centre)."""
    row[OPP_TIMER] += dt
    x, y, heading, v = row[OPP_X], row[OPP_Y], row[OPP_HEADING], row[OPP_V]
    beta = math.atan(0.5 * math.tan(steer))
    x += v * math.cos(heading + beta) * dt + row[OPP_PUSH_X]
    y += v * math.sin(heading + beta) * dt + row[OPP_PUSH_Y]
    row[OPP_PUSH_X], row[OPP_PUSH_Y] = 0.0, 0.0
    heading += v * math.sin(beta) / (CAR_LENGTH / 2) * dt
    if v > MAX_SPEED:
        accel = min(accel, MAX_SPEED - v)
    elif v < MIN_SPEED:
        accel = max(accel, MIN_SPEED - v)
    hint = index_at(tr[5], length, row[OPP_S])
    s, r, _, _, _ = project(tr[0], tr[1], tr[2], tr[3], tr[4], tr[5], tr[6], tr[7], length,
                            x, y, hint)  # fmt: skip
    row[OPP_X], row[OPP_Y], row[OPP_HEADING], row[OPP_V] = x, y, heading, v + accel * dt
    row[OPP_S], row[OPP_R], row[OPP_LANE] = s, r, nearest_lane(tr, widths, length, lanes, s, r)


@njit(cache=True, nogil=True)
def nearest_lane(tr, widths, length, lanes, s, r) -> int:
    """The lane whose centre is nearest to offset r at s (highway-env's lane index)."""
    hw = widths[index_at(tr[5], length, s)] / 2.0
    lane = int((r + hw) // (2.0 * hw / lanes))
    return min(max(lane, 0), lanes - 1)


@njit(cache=True, nogil=True)
def move(e, dt, opp, target, ego, tr, widths, length, lanes):
    """One simulation step of every opponent: all act from the same instant
    (``Road.act``), then all step (``Road.step``). ``ego``: where each opponent sees
    the ego (:func:`ego_as_seen`), its speed, its heading."""
    k = opp.shape[1]
    controls = np.empty((k, 2))
    for j in range(k):
        controls[j, 0], controls[j, 1] = act(e, j, opp, target, ego, tr, widths, length, lanes)
    for j in range(k):
        step(opp[e, j], dt, controls[j, 0], controls[j, 1], tr, widths, length, lanes)


@njit(cache=True, nogil=True)
def push_apart(e, car, opp, opp_xy, ego_push, dt):
    """``Road.step``'s collision pass, in its order (the ego first, then each pair of
    opponents): a pair that will overlap within ``dt`` gets the push that parts it,
    half each, at the cars' next step; a later pair's push replaces an earlier one
    (highway-env assigns, not adds, it)."""
    k = opp.shape[1]
    for j in range(k):
        will, px, py = push_of(car[e, 0], car[e, 1], car[e, 2], car[e, 3], opp_xy[e, j, 0],
                               opp_xy[e, j, 1], opp_xy[e, j, 2], opp[e, j, OPP_V], dt)  # fmt: skip
        if will:
            ego_push[e, 0], ego_push[e, 1] = px, py
            opp[e, j, OPP_PUSH_X], opp[e, j, OPP_PUSH_Y] = -px, -py
    for i in range(k):
        for j in range(i + 1, k):
            will, px, py = push_of(opp_xy[e, i, 0], opp_xy[e, i, 1], opp_xy[e, i, 2],
                                   opp[e, i, OPP_V], opp_xy[e, j, 0], opp_xy[e, j, 1],
                                   opp_xy[e, j, 2], opp[e, j, OPP_V], dt)  # fmt: skip
            if will:
                opp[e, i, OPP_PUSH_X], opp[e, i, OPP_PUSH_Y] = px, py
                opp[e, j, OPP_PUSH_X], opp[e, j, OPP_PUSH_Y] = -px, -py
