"""The fast path's compiled step: many independent envs advanced in one call (numba).

One call of :func:`step_envs` is one policy step of every env of a batch, each with its
own car, opponents, lap bookkeeping and episode counter, and no Python between them.
The arithmetic is the reference path's, operation for operation, so that a policy
drives the same trajectory on both (``docs/fast-path.md`` says where they differ):

- the car: :func:`lkbench.world.single_track.integrate` itself, once a simulation step
  (as the backends call ``VehicleModel.step``), then the automatic gearbox;
- the SCR sensors over the Track: its projection (the walk from the last index, the
  global search when the walk ends far from the road), laps by net progress,
  rangefinders by :func:`lkbench.world.rays.cast_rays`, opponent sectors;
- rewards and termination schemes, by number (:data:`REWARD_CODES`,
  :class:`lkbench.task.termination.Termination`'s fields);
- the opponents: on highway-env's roads its IDM vehicles (steered bicycles with MOBIL's
  lane changes, leaders on their road edge) and its collision response, which pushes
  both cars apart (:mod:`lkbench.fast.highway_traffic`); on SUMO's networks IDM
  followers on their lane's centre line (highway-env's IDM parameters for SUMO's
  Krauss), which keep their lane and move no car at a contact; contacts by oriented
  rectangles, counted when they begin.

Every array is a batch of N envs (first axis); ``car`` rows are the single-track
state ``[x, y, yaw, vx, vy, r, wf, wr, ax]``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from lkbench.fast import highway_traffic
from lkbench.fast.collisions import CAR_LENGTH, CAR_WIDTH
from lkbench.fast.geometry import index_at, lane_offset, pose_at, project, wrap_angle
from lkbench.fast.highway_traffic import (
    ACC_MAX,
    COMFORT_ACC,
    COMFORT_DEC,
    DELTA,
    DISTANCE_WANTED,
    OPP_LANE,
    OPP_S,
    OPP_V,
    TIME_WANTED,
)
from lkbench.world.rays import cast_rays
from lkbench.world.single_track import integrate

#: The SCR values of an env after a step (row of ``scr``), in this order.
SCR_FIELDS = (
    "angle", "trackPos", "speedX", "speedY", "distFromStart", "distRaced", "laps",
    "curLapTime", "lastLapTime", "damage", "gear", "rpm", "wheel0", "wheel1", "wheel2",
    "wheel3", "x", "y", "yaw", "curvature", "on_curve",
)  # fmt: skip
(ANGLE, TRACK_POS, SPEED_X, SPEED_Y, DIST_FROM_START, DIST_RACED, LAPS, CUR_LAP_TIME,
 LAST_LAP_TIME, DAMAGE, GEAR, RPM, WHEEL0) = range(13)  # fmt: skip
X, Y, YAW, CURVATURE, ON_CURVE = range(16, 21)
TRACK0 = len(SCR_FIELDS)  # 19 rangefinders, then 36 opponent sectors
OPPONENT0 = TRACK0 + 19
SCR_SIZE = OPPONENT0 + 36

#: Causes of an episode's end (``cause`` array); 0: the episode goes on.
GOES_ON, HORIZONTAL, OUT_OF_TRACK, STUCK, TIME_LIMIT, PARKED = range(6)
#: PARKED: an env slot not in use (a rotation's env driving another track), not stepped.
CAUSES = (None, "horizontal", "out-of-track", "stuck", "time-limit", "parked")
#: Rewards by number (lkbench.task.rewards).
REWARD_CODES = {"progress": 0, "forward": 1, "centering": 2, "penalised": 3, "penalised-end": 3}
#: Feature sets by number (lkbench.task.features).
FEATURE_CODES = {"paper": 0, "lane": 1, "scr29": 2, "scr65": 3}
FEATURE_SIZES = (2, 23, 29, 65)

SENSOR_RANGE = 200.0
KMH = 3.6
TRACK_POS_CLIP = 10.0


@njit(cache=True, nogil=True)
def shift(car, p_vehicle, upshift, ratios):
    """The automatic gearbox (``VehicleModel._shift``): (gear, rpm)."""
    idle, radius, final, drive_front = p_vehicle[0], p_vehicle[1], p_vehicle[2], p_vehicle[3]
    speed = car[3]
    if speed < 0.1:
        return 0, idle
    kmh = speed * 3.6
    gear = 1
    for threshold in upshift:
        if kmh > threshold:
            gear += 1
    rim = radius * (drive_front * car[6] + (1.0 - drive_front) * car[7])
    rpm_per_mps = 60.0 / (2.0 * math.pi * radius) * final
    return gear, max(idle, rim * rpm_per_mps * ratios[gear - 1])


@njit(cache=True, nogil=True)
def rectangles_overlap(ax, ay, ah, bx, by, bh):
    """Whether two car rectangles (CAR_LENGTH x CAR_WIDTH) overlap: separating axes."""
    dx, dy = bx - ax, by - ay
    ca, sa, cb, sb = math.cos(ah), math.sin(ah), math.cos(bh), math.sin(bh)
    axes = ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb))
    for ux, uy in axes:
        ra = 0.5 * CAR_LENGTH * abs(ux * ca + uy * sa) + 0.5 * CAR_WIDTH * abs(-ux * sa + uy * ca)
        rb = 0.5 * CAR_LENGTH * abs(ux * cb + uy * sb) + 0.5 * CAR_WIDTH * abs(-ux * sb + uy * cb)
        if abs(dx * ux + dy * uy) > ra + rb:
            return False
    return True


@njit(cache=True, nogil=True)
def idm_accel(v, target, gap, leader_v):
    """The lane followers' IDM acceleration behind a leader ``gap`` m ahead (inf: none):
    highway-env's parameters, clipped, with small floors for the target and the gap
    (``highway_traffic.acceleration`` is highway-env's own, for its roads; this one
    stands in for SUMO's Krauss and is kept as the committed SUMO records ran it)."""
    a = COMFORT_ACC * (1.0 - (max(v, 0.0) / max(target, 1e-3)) ** DELTA)
    if gap < math.inf:
        star = (
            DISTANCE_WANTED
            + v * TIME_WANTED
            + v * (v - leader_v) / (2.0 * math.sqrt(COMFORT_ACC * COMFORT_DEC))
        )
        a -= COMFORT_ACC * (max(star, 0.0) / max(gap, 1e-3)) ** 2
    return max(-ACC_MAX, min(ACC_MAX, a))


@njit(cache=True, nogil=True)
def sense(
    e,
    reset,
    dt,
    car,
    gear,
    rpm,
    lap,
    damage,
    opp_xy,
    tr,
    edges,
    first_l,
    first_r,
    n_left,
    length,
    beams,
    ux,
    uy,
    scr,
):
    """Env e's SCR state into ``scr[e]`` (the adapter's ``reset``/``read``)."""
    tx, ty, tdx, tdy, tlen, ts, psi, half = tr[0], tr[1], tr[2], tr[3], tr[4], tr[5], tr[6], tr[7]
    x, y, yaw = car[e, 0], car[e, 1], car[e, 2]
    s, r, k, heading, hw = project(
        tx, ty, tdx, tdy, tlen, ts, psi, half, length, x, y, -1 if reset else int(lap[e, 0])
    )
    if reset:
        lap[e, 0], lap[e, 1] = k, s
        for j in range(2, 7):
            lap[e, j] = 0.0
    else:
        d = s - lap[e, 1]
        if d > length / 2.0:
            d -= length
        elif d < -length / 2.0:
            d += length
        lap[e, 2] += d
        lap[e, 0], lap[e, 1] = k, s
        lap[e, 4] += dt
        laps = int(lap[e, 2] // length)
        if laps > lap[e, 3]:
            lap[e, 3] = laps
            lap[e, 6] = lap[e, 4] - lap[e, 5]
            lap[e, 5] = lap[e, 4]
    c, sn = math.cos(yaw), math.sin(yaw)
    speed, lateral = car[e, 3], car[e, 4]
    vxw = speed * c - lateral * sn
    vyw = speed * sn + lateral * c
    out = scr[e]
    track_pos = r / hw
    out[ANGLE] = wrap_angle(heading - yaw)
    out[TRACK_POS] = track_pos
    out[SPEED_X] = (vxw * c + vyw * sn) * KMH
    out[SPEED_Y] = (-vxw * sn + vyw * c) * KMH
    out[DIST_FROM_START] = s
    out[DIST_RACED] = lap[e, 2]
    out[LAPS] = lap[e, 3]
    out[CUR_LAP_TIME] = lap[e, 4] - lap[e, 5]
    out[LAST_LAP_TIME] = lap[e, 6]
    out[DAMAGE] = damage[e]
    out[GEAR] = gear[e]
    out[RPM] = rpm[e]
    out[WHEEL0], out[WHEEL0 + 1] = car[e, 6], car[e, 6]
    out[WHEEL0 + 2], out[WHEEL0 + 3] = car[e, 7], car[e, 7]
    out[X], out[Y], out[YAW] = x, y, yaw
    out[CURVATURE] = tr[8][k]
    out[ON_CURVE] = tr[9][k]
    rays = out[TRACK0:OPPONENT0]
    if abs(track_pos) > 1.0:
        rays[:] = -1.0
    else:
        for b in range(19):
            ux[e, b] = math.cos(beams[b] + yaw)
            uy[e, b] = math.sin(beams[b] + yaw)
        cast_rays(x, y, ux[e], uy[e], edges[0], edges[1], edges[2], edges[3], edges[4], n_left,
                  first_l[k], first_r[k], SENSOR_RANGE, rays)  # fmt: skip
    sectors = out[OPPONENT0:SCR_SIZE]
    sectors[:] = SENSOR_RANGE
    for j in range(opp_xy.shape[1]):
        dx, dy = opp_xy[e, j, 0] - x, opp_xy[e, j, 1] - y
        dist = math.hypot(dx, dy)
        if dist >= SENSOR_RANGE:
            continue
        bearing = wrap_angle(yaw - math.atan2(dy, dx))
        sector = int((math.degrees(bearing) + 180.0) // 10.0) % 36
        if dist < sectors[sector]:
            sectors[sector] = dist
    return hw


@njit(cache=True, nogil=True)
def place_opponents(e, opp, tr, widths, length, lanes, opp_xy):
    """Lane followers' world poses (centre, heading) from their arc length and lane."""
    for j in range(opp.shape[1]):
        s, lane = opp[e, j, OPP_S], opp[e, j, OPP_LANE]
        off = lane_offset(tr[5], widths, length, lanes, s, lane)
        x, y, h = pose_at(tr[0], tr[1], tr[2], tr[3], tr[4], tr[5], tr[6], length, s, off)
        opp_xy[e, j, 0], opp_xy[e, j, 1], opp_xy[e, j, 2] = x, y, h


@njit(cache=True, nogil=True)
def move_lane_followers(e, dt, opp, target, ego_s, ego_lane, ego_v, tr, widths, length, lanes):
    """One simulation step of IDM followers on their lane's centre line, each behind the
    nearest car ahead in its lane anywhere along the Track (SUMO's scenarios): every
    acceleration from the same instant (act, then step), positions with the old speed."""
    k = opp.shape[1]
    acc = np.empty(k)
    for j in range(k):
        s, lane, v = opp[e, j, OPP_S], opp[e, j, OPP_LANE], opp[e, j, OPP_V]
        gap, leader_v = math.inf, 0.0
        for q in range(k + 1):
            if q == j:
                continue
            if q < k:
                if opp[e, q, OPP_LANE] != lane:
                    continue
                qs, qv = opp[e, q, OPP_S], opp[e, q, OPP_V]
            else:
                if ego_lane != lane:
                    continue
                qs, qv = ego_s, ego_v
            ahead = (qs - s) % length
            if ahead < gap:
                gap, leader_v = ahead, qv
        acc[j] = idm_accel(v, target[e, j], gap, leader_v)
    for j in range(k):
        s, lane, v = opp[e, j, OPP_S], opp[e, j, OPP_LANE], opp[e, j, OPP_V]
        off = lane_offset(tr[5], widths, length, lanes, s, lane)
        stretch = 1.0 - tr[8][index_at(tr[5], length, s)] * off  # a lane's arc per axis arc
        opp[e, j, OPP_S] = (s + v * dt / max(stretch, 0.1)) % length
        opp[e, j, OPP_V] = max(0.0, v + acc[j] * dt)


@njit(cache=True, nogil=True)
def reward_of(code, out):
    """The reward formula (lkbench.task.rewards) of a state."""
    v, a, tp = out[SPEED_X], out[ANGLE], out[TRACK_POS]
    progress = (v * math.cos(a) - abs(v * math.sin(a)) - v * abs(tp)) / 100.0
    if code == 1:
        return v * math.cos(a) / 100.0
    if code == 2:
        return progress - 0.1 * tp * tp
    if code == 3:
        return progress - 1.0 * ((abs(tp) > 1.0) + (v < 5.0))
    return progress


@njit(cache=True, nogil=True)
def cause_of(out, step, out_of_track, stuck, grace, stuck_kmh):
    if out_of_track and abs(out[TRACK_POS]) > 1.0:
        return OUT_OF_TRACK
    if abs(out[ANGLE]) >= math.pi / 2 and abs(out[TRACK_POS]) <= 1.0:
        return HORIZONTAL
    if stuck and step >= grace and out[SPEED_X] < stuck_kmh:
        return STUCK
    return GOES_ON


@njit(cache=True, nogil=True)
def encode(code, out, obs):
    """The feature set's observation (lkbench.task.features), float32."""
    tp = max(-TRACK_POS_CLIP, min(TRACK_POS_CLIP, out[TRACK_POS]))
    if code == 0:
        obs[0], obs[1] = tp, out[SPEED_X] / 300.0
        return
    if code == 1:
        obs[0], obs[1] = out[ANGLE] / math.pi, tp
        obs[2], obs[3] = out[SPEED_X] / 300.0, out[SPEED_Y] / 300.0
        for b in range(19):
            obs[4 + b] = out[TRACK0 + b] / SENSOR_RANGE
        return
    obs[0] = out[ANGLE] / math.pi
    for b in range(19):
        obs[1 + b] = out[TRACK0 + b] / SENSOR_RANGE
    obs[20], obs[21], obs[22] = tp, out[SPEED_X] / 300.0, out[SPEED_Y] / 300.0
    obs[23] = 0.0
    for w in range(4):
        obs[24 + w] = out[WHEEL0 + w] / 100.0
    obs[28] = out[RPM] / 10000.0
    if code == 3:
        for q in range(36):
            obs[29 + q] = out[OPPONENT0 + q] / SENSOR_RANGE


@njit(cache=True, nogil=True, parallel=True)
def step_envs(actions, car, gear, rpm, lap, steps, damage, contact, opp, target, opp_xy,
              ego_push, ego_seen, tr, widths, edges, first_l, first_r, n_left, length, lanes, beams,
              ux, uy, vehicle, pv, grips, upshift, ratios, episode, task, scr, obs, reward,
              cause):  # fmt: skip
    """One policy step of every env: actions (N, 3) -> scr, obs, reward, cause.

    ``ego_push``: each ego's push at its next simulation step (x, y); ``ego_seen``:
    where each opponent sees its env's ego this policy step (highway_traffic's scratch);
    ``pv``: idle rpm, wheel radius, final drive, front drive share, off-road grip share;
    ``grips``: each env's tyre grip (mu; an episode's draw from a grip band);
    ``episode``: simulation dt, simulation steps per policy step, physics dt, policy
    dt, max steps, whether the traffic is highway-env's (1: its leaders and its
    collision response; 0: SUMO's, leaders along the Track, no response);
    ``task`` (a row per env): reward code, ending reward (nan: none), out-of-track
    end, stuck end, stuck grace steps, stuck km/h, out-of-track reward, feature code."""
    sim_dt, substeps, physics_dt, policy_dt, max_steps = (
        episode[0], int(episode[1]), episode[2], episode[3], int(episode[4])
    )  # fmt: skip
    highway = episode[5] > 0.0  # highway-env's traffic: its leaders, its collision response
    for e in prange(car.shape[0]):
        if cause[e] == PARKED:
            continue
        steer = min(max(actions[e, 0], -1.0), 1.0)
        accel = min(max(actions[e, 1], 0.0), 1.0)
        brake = min(max(actions[e, 2], 0.0), 1.0)
        off_road = abs(scr[e, TRACK_POS]) > 1.0
        grip = grips[e] * (pv[4] if off_road else 1.0)
        # the ego's place for the opponents' car following: the last state's
        ego_s = scr[e, DIST_FROM_START]
        half = tr[7][index_at(tr[5], length, ego_s)]
        ego_lane = int((scr[e, TRACK_POS] * half + half) // (2.0 * half / lanes))
        ego_lane = min(max(ego_lane, 0), lanes - 1)
        if highway:
            highway_traffic.ego_as_seen(e, car, opp, opp_xy, tr, widths, length, ego_seen[e])
        for _ in range(substeps):
            if highway:
                ego = (ego_seen[e], car[e, 3], car[e, 2])
                highway_traffic.move(e, sim_dt, opp, target, ego, tr, widths, length, lanes)
            else:
                move_lane_followers(e, sim_dt, opp, target, ego_s, ego_lane, car[e, 3], tr,
                                    widths, length, lanes)  # fmt: skip
            integrate(car[e], steer, accel, brake, sim_dt, physics_dt, grip, off_road, vehicle)
            car[e, 0] += ego_push[e, 0]  # EgoVehicle.step: the push after the model's step
            car[e, 1] += ego_push[e, 1]
            ego_push[e, 0], ego_push[e, 1] = 0.0, 0.0
            gear[e], rpm[e] = shift(car[e], pv, upshift, ratios)
            if highway:
                highway_traffic.place_all(e, opp, opp_xy)
                highway_traffic.push_apart(e, car, opp, opp_xy, ego_push, sim_dt)
            else:
                place_opponents(e, opp, tr, widths, length, lanes, opp_xy)
            touching = False
            for j in range(opp.shape[1]):
                near = (opp_xy[e, j, 0] - car[e, 0]) ** 2 + (opp_xy[e, j, 1] - car[e, 1]) ** 2
                touching = touching or (
                    near < (CAR_LENGTH + CAR_WIDTH) ** 2
                    and rectangles_overlap(car[e, 0], car[e, 1], car[e, 2], opp_xy[e, j, 0],
                                           opp_xy[e, j, 1], opp_xy[e, j, 2])
                )  # fmt: skip
            if touching and not contact[e]:
                damage[e] += 1.0
            contact[e] = touching
        steps[e] += 1
        sense(e, False, policy_dt, car, gear, rpm, lap, damage, opp_xy, tr, edges, first_l,
              first_r, n_left, length, beams, ux, uy, scr)  # fmt: skip
        tk = task[e]
        c = cause_of(scr[e], steps[e], tk[2] > 0, tk[3] > 0, tk[4], tk[5])
        r = reward_of(int(tk[0]), scr[e])
        if c != GOES_ON and not math.isnan(tk[1]):
            r = tk[1]  # the reward's own ending (penalised-end)
        elif c == OUT_OF_TRACK:
            r = tk[6]
        if c == GOES_ON and steps[e] >= max_steps:
            c = TIME_LIMIT
        reward[e] = r
        cause[e] = c
        encode(int(tk[7]), scr[e], obs[e])
