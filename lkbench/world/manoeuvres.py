"""Vehicle-dynamics test manoeuvres, run on the ego's model as vehicle engineers run
them on a car: a steady-state skidpad, a step steer compared with the linear
single-track model, a brake-in-turn at the limit, straight-line acceleration and
braking. ``tests/world/test_single_track.py`` checks their numbers and
``benchmarks/vehicle_validation.py`` prints them for the docs.

Each manoeuvre drives a :class:`~lkbench.world.dynamics.VehicleModel` alone (no track,
no simulator) at a 10 ms control step, with closed-loop steering and speed control as
a test driver would.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lkbench.world.dynamics import G, VehicleModel, VehicleParams, VehicleState

#: The manoeuvres' control step (s): a test driver's, faster than the env's 0.2 s.
CONTROL_DT = 0.01


def _circle_steer(model: VehicleModel, s: VehicleState, radius: float) -> float:
    """Steer (SCR units) of a pure pursuit onto the left-hand circle of ``radius``
    centred at (0, radius), looking 1 s ahead."""
    p = model.params
    cx, cy = 0.0, radius
    phase = math.atan2(s.y - cy, s.x - cx)
    ahead = max(5.0, abs(s.speed)) / radius  # 1 s of arc
    tx, ty = cx + radius * math.cos(phase + ahead), cy + radius * math.sin(phase + ahead)
    dx, dy = tx - s.x, ty - s.y
    c, si = math.cos(s.yaw), math.sin(s.yaw)
    forward, left = dx * c + dy * si, -dx * si + dy * c
    distance = max(1.0, math.hypot(forward, left))
    curvature = 2.0 * math.sin(math.atan2(left, forward)) / distance
    return max(-1.0, min(1.0, math.atan(p.wheelbase * curvature) / p.max_steer))


def _speed_control(s: VehicleState, target: float) -> tuple[float, float]:
    """Throttle and brake of a proportional speed controller."""
    error = target - s.speed
    return max(0.0, min(1.0, 0.8 * error)), max(0.0, min(1.0, -0.3 * error))


@dataclass(frozen=True)
class Skidpad:
    """A constant-radius skidpad at slowly rising speed."""

    radius: float
    max_lateral_accel: float
    """The largest lateral acceleration (m/s^2) held on the circle (1 s mean, radius
    within HOLD_M)."""
    speed_at_max: float


#: The skidpad's circle is held while the car is within this distance of it (m) ...
HOLD_M = 1.5
#: ... and lost beyond this one; a body slip beyond HOLD_SLIP_DEG is a car turning
#: across its path, not a steady state.
LOST_M = 2.5
HOLD_SLIP_DEG = 8.0


def skidpad(params: VehicleParams, radius: float = 50.0, ramp: float = 0.05) -> Skidpad:
    """Drive the circle, raising the target speed by ``ramp`` m/s per second from
    5 m/s (quasi-steady), until the car can no longer hold the radius."""
    model = VehicleModel(params)
    s = VehicleState(0.0, 0.0, 0.0, 5.0)
    window = int(1.0 / CONTROL_DT)
    lateral: list[float] = []
    held: list[bool] = []
    speeds: list[float] = []
    target, t = 5.0, 0.0
    while t < 600.0:
        steer = _circle_steer(model, s, radius)
        accel, brake = _speed_control(s, target)
        model.step(s, steer, accel, brake, CONTROL_DT)
        t += CONTROL_DT
        target += ramp * CONTROL_DT
        error = abs(math.hypot(s.x, s.y - radius) - radius)
        if t > 10.0 and error > LOST_M:
            break
        # The path's centripetal acceleration v^2 / r about the circle's centre (the
        # yaw rate also holds the transient rotation of a car starting to spin).
        lateral.append((s.speed**2 + s.lateral_speed**2) / math.hypot(s.x, s.y - radius))
        slip = abs(math.degrees(math.atan2(s.lateral_speed, max(s.speed, 0.1))))
        held.append(error < HOLD_M and slip < HOLD_SLIP_DEG and t > 5.0)
        speeds.append(s.speed)
    means = np.convolve(lateral, np.ones(window) / window, mode="valid")
    ok = np.array([all(held[k : k + window]) for k in range(len(means))])
    best = int(np.argmax(np.where(ok, means, -np.inf)))
    return Skidpad(radius, float(means[best]), float(speeds[best + window - 1]))


@dataclass(frozen=True)
class StepResponse:
    """A yaw-rate step response: steady state, overshoot and settling."""

    steady: float
    """Steady-state yaw rate (rad/s)."""
    overshoot: float
    """Peak over steady state, as a share of the steady state."""
    settling_s: float
    """Time after the step until the yaw rate stays within 5% of its steady state."""


def _response(t: np.ndarray, r: np.ndarray) -> StepResponse:
    steady = float(np.mean(r[t > t[-1] - 1.0]))
    overshoot = float(max(0.0, (np.max(r) - steady) / steady))
    outside = np.nonzero(np.abs(r - steady) > 0.05 * abs(steady))[0]
    settling = float(t[outside[-1]]) if len(outside) else 0.0
    return StepResponse(steady, overshoot, settling)


def step_steer(params: VehicleParams, speed: float = 20.0, steer: float = 0.02) -> StepResponse:
    """The yaw rate after a step of ``steer`` (SCR units) at ``speed``, held by the
    throttle (ISO 7401's step steer, in the linear range of the tyres)."""
    model = VehicleModel(params)
    s = VehicleState(0.0, 0.0, 0.0, speed)
    t_end = 4.0
    times, rates = [], []
    t = 0.0
    while t < t_end:
        accel, brake = _speed_control(s, speed)
        model.step(s, steer, accel, brake, CONTROL_DT)
        t += CONTROL_DT
        times.append(t)
        rates.append(s.yaw_rate)
    return _response(np.array(times), np.array(rates))


def linear_step_steer(
    params: VehicleParams, speed: float = 20.0, steer: float = 0.02
) -> StepResponse:
    """What the linear single-track model of the same parameters predicts: cornering
    stiffness mu x Fz x tyre_stiffness per axle, static loads, constant speed."""
    m, iz = params.mass, params.yaw_inertia
    lf, lr = params.cg_to_front, params.cg_to_rear
    wheelbase = params.wheelbase
    cf = params.grip * params.tyre_stiffness * m * G * lr / wheelbase
    cr = params.grip * params.tyre_stiffness * m * G * lf / wheelbase
    delta = steer * params.max_steer
    v = speed
    a = np.array(
        [
            [-(cf + cr) / (m * v), -v - (lf * cf - lr * cr) / (m * v)],
            [-(lf * cf - lr * cr) / (iz * v), -(lf * lf * cf + lr * lr * cr) / (iz * v)],
        ]
    )
    b = np.array([cf / m, lf * cf / iz]) * delta
    h = 1e-4
    x = np.zeros(2)
    times, rates = [], []
    step = round(CONTROL_DT / h)
    for k in range(1, int(4.0 / h) + 1):
        x = x + h * (a @ x + b)
        if k % step == 0:
            times.append(k * h)
            rates.append(x[1])
    return _response(np.array(times), np.array(rates))


@dataclass(frozen=True)
class BrakeInTurn:
    """What a brake applied in a steady curve does to the car."""

    brake: float
    max_body_slip_deg: float
    """The largest angle between the car's heading and its velocity after the brake."""
    yaw_gain: float
    """Peak yaw rate over the path's (speed / radius) in the 1.5 s after the brake:
    above 1 the car rotates into the curve (oversteer)."""
    spun: bool
    """The body slip passed 90 degrees: the car turned across its own path."""


def brake_in_turn(
    params: VehicleParams, brake: float, radius: float = 50.0, lateral_g: float = 0.8
) -> BrakeInTurn:
    """Circle at ``lateral_g`` of mu g, then brake with the steering held where it was
    (the driver does not correct), for 3 s."""
    model = VehicleModel(params)
    speed = math.sqrt(lateral_g * params.grip * G * radius)
    s = VehicleState(0.0, 0.0, 0.0, speed)
    steer = 0.0
    t = 0.0
    while t < 20.0:  # settle on the circle
        steer = _circle_steer(model, s, radius)
        accel, brake_cmd = _speed_control(s, speed)
        model.step(s, steer, accel, brake_cmd, CONTROL_DT)
        t += CONTROL_DT
    slips, gains = [], []
    t = 0.0
    while t < 3.0:
        model.step(s, steer, 0.0, brake, CONTROL_DT)
        t += CONTROL_DT
        slips.append(abs(math.degrees(math.atan2(s.lateral_speed, s.speed))))
        if t < 1.5 and s.speed > 1.0:
            gains.append(s.yaw_rate / (math.hypot(s.speed, s.lateral_speed) / radius))
    worst = max(slips)
    return BrakeInTurn(brake, worst, max(gains), worst > 90.0)


@dataclass(frozen=True)
class StraightLine:
    """Acceleration from standstill and braking to standstill, on a straight."""

    zero_to_100_s: float
    braking_100_to_0_m: float


def straight_line(params: VehicleParams) -> StraightLine:
    """Full throttle from 0 to 100 km/h; then full brake from 100 km/h to a stop."""
    model = VehicleModel(params)
    s = VehicleState(0.0, 0.0, 0.0, 0.0)
    t = 0.0
    while s.speed < 100.0 / 3.6 and t < 60.0:
        model.step(s, 0.0, 1.0, 0.0, CONTROL_DT)
        t += CONTROL_DT
    s = VehicleState(0.0, 0.0, 0.0, 100.0 / 3.6)
    model.step(s, 0.0, 0.0, 0.0, CONTROL_DT)
    start = s.x
    while s.speed > 0.05:
        model.step(s, 0.0, 0.0, 1.0, CONTROL_DT)
    return StraightLine(t, s.x - start)
