"""Scripted policies: the two reference drivers and simple baselines.

The centerline driver is the sanity check of the SCR adapter's signs (it steers from
SCR's angle and trackPos alone, plus the track's curvature ahead) and a reference row
of every leaderboard. Its speed plan respects the grip limit: the speed allowed by
each curve, braked for in advance.

The SCR championship's example client (``scr-simple``) reads SCR sensors only, with
its own 19 beam angles: the honest scripted baseline, and a check that lkbench's
sensors mean what they mean in TORCS.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from lkbench.core.lookup import lookup
from lkbench.task.sensors import KMH, SCRState
from lkbench.world.dynamics import G, VehicleModel, VehicleParams
from lkbench.world.track import Track

#: Share of the grip the speed plan uses in curves and when braking.
LATERAL_MARGIN = 0.65
BRAKING_MARGIN = 0.6
#: The pure pursuit's shortest look-ahead (m), for the dynamic model ...
LOOKAHEAD_MIN_M = 6.0
#: ... and the share of the grip its steering may ask for; its speed target is the
#: plan's this far ahead (s), so that it brakes before the plan's speed drops.
STEERING_MARGIN = 0.85
BRAKING_PREVIEW_S = 0.8
#: An opponent ahead closer than this (m) makes the driver move to a passing line.
PASSING_DISTANCE = 40.0
#: ... and, while still on its line closer than this, slow down behind it.
FOLLOW_DISTANCE = 25.0
#: Lateral distance (m) between car centres below which two cars share a line.
CAR_CLEARANCE = 2.5


class Policy(Protocol):
    """Anything that maps an SCR state (and the observation) to an action."""

    def act(self, observation: np.ndarray, state: SCRState) -> np.ndarray: ...


@dataclass
class CenterlineDriver:
    """Follows the track axis at the fastest speed the grip allows in each curve.

    ``full_throttle`` keeps the steering but holds the throttle at 1: on any track
    with real curves the car then slides off (the grip-limit demonstration).
    """

    track: Track
    params: VehicleParams
    full_throttle: bool = False
    heading_gain: float = 1.0
    """Wheel angle (rad) per radian of SCR angle."""
    offset_gain: float = 0.25
    """Wheel angle (rad) per unit of trackPos."""
    passing_offset: float = 0.5
    """trackPos of the passing line, beside an opponent ahead."""
    speed_factor: float = 1.0
    """The speed plan times this: 1.3 enters every curve 30% too fast (a test of what
    the car does beyond the grip)."""
    lookahead_s: float = 1.0
    """Dynamic model: pure pursuit's look-ahead time (s of driving, at least
    LOOKAHEAD_MIN_M)."""
    slip_gain: float = 0.5
    """Wheel angle (rad) per radian of body slip angle atan(speedY / speedX): counter-
    steering when the rear slides out (0 in the kinematic model, which has no slip)."""
    traction_slip: float = 0.04
    """Rear wheels faster than the front ones by this share: the throttle is cut (a
    traction control from wheelSpinVel, as snakeoil's)."""

    def __post_init__(self) -> None:
        self.speed_plan = self._plan_speeds()
        self._dynamic = self.params.model == "dynamic"
        # Brake no harder than the plan assumes: with LATERAL_MARGIN of the grip in
        # cornering, the pair stays inside the friction circle (0.65^2 + 0.6^2 < 1).
        self._max_brake = min(1.0, BRAKING_MARGIN * self.params.grip * G / self.params.max_brake)

    def _plan_speeds(self) -> np.ndarray:
        mu_g = self.params.grip * G
        top = 0.95 * VehicleModel(self.params).top_speed()
        kappa = np.maximum(np.abs(self.track.curvature), 1e-6)
        v = np.minimum(np.sqrt(LATERAL_MARGIN * mu_g / kappa) * self.speed_factor, top)
        ds = self.track.segment_lengths
        brake = BRAKING_MARGIN * mu_g * self.speed_factor**2
        n = len(v)
        for _ in range(2):  # twice round: braking zones may wrap over the start line
            for i in range(n - 1, -1, -1):
                j = (i + 1) % n
                v[i] = min(v[i], math.sqrt(v[j] * v[j] + 2.0 * brake * ds[i]))
        return v

    def act(self, observation: np.ndarray, state: SCRState) -> np.ndarray:
        p = self.params
        speed = state.speedX / KMH
        preview = state.distFromStart + 0.3 * speed
        lane_target, gap = _passing_line(state, self.passing_offset)
        if self._dynamic:
            delta = self._pursuit(state, speed, lane_target)
        else:
            feedforward = math.atan(p.wheelbase * self.track.curvature_at(preview))
            delta = (
                feedforward
                + self.heading_gain * state.angle
                - self.offset_gain * (state.trackPos - lane_target)
            )
        steer = max(-1.0, min(1.0, delta / p.max_steer))
        if self.full_throttle:
            return np.array([steer, 1.0, 0.0], dtype=np.float32)
        target = self.speed_plan[self.track.index_at(state.distFromStart)]
        if self._dynamic:  # the plan of the next BRAKING_PREVIEW_S: braking takes time
            ahead = self.track.index_at(state.distFromStart + BRAKING_PREVIEW_S * speed)
            target = min(target, self.speed_plan[ahead])
        if gap < FOLLOW_DISTANCE:  # a car ahead on our line: keep a time gap
            target = min(target, max(0.0, (gap - 6.0) / 1.5))
        error = target - speed
        accel = max(0.0, min(1.0, 0.5 * error))
        brake = max(0.0, min(self._max_brake, -0.3 * error))
        if self._dynamic:
            # Throttle and brake within what the curve leaves of the grip: braking moves
            # load off the rear axle, and a rear that runs out of grip spins the car.
            spare = self._spare_grip(state, speed)
            accel = min(accel, self._traction(state, speed, spare))
            brake = min(brake, min(self._max_brake, spare / p.max_brake))
        return np.array([steer, accel, brake], dtype=np.float32)

    def _spare_grip(self, state: SCRState, speed: float) -> float:
        """What the friction circle (LATERAL_MARGIN of it) leaves beside this curve's
        cornering force (m/s^2)."""
        mu_g = self.params.grip * G
        lateral = speed * speed * abs(state.curvature)
        return math.sqrt(max(0.0, (LATERAL_MARGIN * mu_g) ** 2 - lateral * lateral))

    def _pursuit(self, state: SCRState, speed: float, lane_target: float) -> float:
        """Pure pursuit (the dynamic model): the wheel angle of the circle through a
        point of the driving line ``lookahead`` seconds ahead, which damps the car's
        yaw where feedback on angle and trackPos alone would make it weave; plus
        counter-steer against the body slip."""
        p = self.params
        ahead = max(LOOKAHEAD_MIN_M, self.lookahead_s * speed)
        s = state.distFromStart + ahead
        half = 0.5 * self.track.widths[self.track.index_at(s)]
        tx, ty, _ = self.track.pose_at(s, lane_target * half)
        dx, dy = tx - state.x, ty - state.y
        c, si = math.cos(state.yaw), math.sin(state.yaw)
        forward, left = dx * c + dy * si, -dx * si + dy * c
        distance = max(math.hypot(forward, left), 1.0)
        alpha = math.atan2(left, forward)
        slip = math.atan2(state.speedY, max(abs(state.speedX), 1.0))
        # The circle's curvature, capped where it would ask the tyres for more than
        # STEERING_MARGIN of the grip (a sharper input saturates them and the car snaps).
        cap = STEERING_MARGIN * p.grip * G / max(speed * speed, 1.0)
        curvature = max(-cap, min(cap, 2.0 * math.sin(alpha) / distance))
        return math.atan(p.wheelbase * curvature) + self.slip_gain * slip

    def _traction(self, state: SCRState, speed: float, spare: float) -> float:
        """The most throttle the rear tyres can put down: what the friction circle
        leaves beside the cornering force of this curve, cut while the rear wheels
        spin faster than the front ones."""
        p = self.params
        engine = min(p.max_accel, p.power_per_mass / max(speed, 1e-3))
        limit = min(1.0, spare / engine)
        front = 0.5 * (state.wheelSpinVel[0] + state.wheelSpinVel[1])
        rear = 0.5 * (state.wheelSpinVel[2] + state.wheelSpinVel[3])
        slip = (rear - front) / max(abs(front), 1.0)
        if slip > self.traction_slip:
            limit *= max(0.0, 1.0 - 10.0 * (slip - self.traction_slip))
        return limit


def _passing_line(state: SCRState, offset: float) -> tuple[float, float]:
    """The trackPos to drive at, and the distance to the closest car ahead on it.

    With an opponent ahead within PASSING_DISTANCE, drive at trackPos +-offset on the
    side away from it; otherwise on the axis.
    """
    target, ahead, lateral_gap = 0.0, math.inf, math.inf
    for k in range(13, 23):  # sectors within +-50 degrees of straight ahead
        d = state.opponents[k]
        if d < PASSING_DISTANCE and d < ahead:
            clockwise_bearing = math.radians(-180.0 + 10.0 * k + 5.0)
            lateral = -d * math.sin(clockwise_bearing)  # positive: the opponent is left
            target = -offset if lateral > 0.0 else offset
            ahead, lateral_gap = d, abs(lateral)
    # Behind it while the lateral gap is below a car's width and a margin.
    return target, ahead if lateral_gap < CAR_CLEARANCE else math.inf


#: SimpleDriver's own rangefinder angles (its ``init``), clockwise as SCR: -5 is left.
SIMPLE_DRIVER_BEAMS_DEG = (
    -90.0, -75.0, -60.0, -45.0, -30.0, -20.0, -15.0, -10.0, -5.0, 0.0,
    5.0, 10.0, 15.0, 20.0, 30.0, 45.0, 60.0, 75.0, 90.0,
)  # fmt: skip


@dataclass
class SimpleDriver:
    """The SCR championship's example client, SimpleDriver, ported from its published
    logic (the C++ and Java client kits of the SCR manual, arXiv:1304.1672).

    Steering: (angle - 0.5 trackPos) over the steering lock, divided further by
    (speedX - 80) above 80 km/h. Target speed: 150 km/h when the beam straight ahead
    sees more than 70 m or more than the beams at +-5 degrees, otherwise scaled down
    by the estimated sharpness of the turn ahead; accel/brake from the sigmoid
    2 / (1 + exp(speedX - target)) - 1. Off the track, a moderate 0.3 throttle.

    Its ABS filter as published: above 3 m/s, a car faster than its wheels' mean
    rim speed by more than 2 m/s has its brake eased by the excess over 3 (lkbench's
    wheel radius replaces the TORCS car's). It does nothing in the kinematic model,
    whose wheels never slip.

    Left out, because lkbench's car cannot do them: the stuck recovery (it reverses,
    and lkbench has no reverse gear), the gear table (the gearbox is automatic) and the
    clutch.
    """

    steer_lock: float = 0.366519
    steer_sensitivity_offset: float = 80.0
    wheel_sensitivity_coeff: float = 1.0
    max_speed_dist: float = 70.0
    max_speed: float = 150.0
    sin5: float = 0.08716
    cos5: float = 0.99619
    wheel_radius: float = 0.3
    abs_slip: float = 2.0
    abs_range: float = 3.0
    abs_min_speed: float = 3.0

    @classmethod
    def for_model(cls, model: str) -> SimpleDriver:
        """The driver tuned for a vehicle model: on the dynamic car, which spins when
        braked hard into a curve at 5 Hz, it brakes for curves as the kits' variants
        with ``maxSpeedDist = 100`` do (the original 70 on the kinematic car)."""
        return cls(max_speed_dist=100.0) if model == "dynamic" else cls()

    def act(self, observation: np.ndarray, state: SCRState) -> np.ndarray:
        steer = max(-1.0, min(1.0, self._steer(state)))
        accel_and_brake = self._accel(state)
        accel, brake = max(0.0, accel_and_brake), max(0.0, -accel_and_brake)
        return np.array([steer, accel, self._abs(state, brake)], dtype=np.float32)

    def _abs(self, st: SCRState, brake: float) -> float:
        speed = st.speedX / KMH
        if speed < self.abs_min_speed:
            return brake
        slip = speed - float(np.mean(st.wheelSpinVel)) * self.wheel_radius
        if slip > self.abs_slip:
            brake -= (slip - self.abs_slip) / self.abs_range
        return max(0.0, brake)

    def _steer(self, st: SCRState) -> float:
        target_angle = st.angle - st.trackPos * 0.5
        if st.speedX > self.steer_sensitivity_offset:
            return target_angle / (
                self.steer_lock
                * (st.speedX - self.steer_sensitivity_offset)
                * self.wheel_sensitivity_coeff
            )
        return target_angle / self.steer_lock

    def _accel(self, st: SCRState) -> float:
        if not -1.0 < st.trackPos < 1.0:
            return 0.3
        right, centre, left = float(st.track[10]), float(st.track[9]), float(st.track[8])
        if centre > self.max_speed_dist or (centre >= right and centre >= left):
            target = self.max_speed
        else:
            side = right if right > left else left  # the turn goes towards the longer beam
            h = centre * self.sin5
            b = side - centre * self.cos5
            sin_angle = b * b / (h * h + b * b)
            target = self.max_speed * (centre * sin_angle / self.max_speed_dist)
        return 2.0 / (1.0 + math.exp(max(-50.0, min(50.0, st.speedX - target)))) - 1.0


@dataclass
class LaneOnlyDriver:
    """SimpleDriver's steering below its sensitivity offset, (angle - 0.5 trackPos)
    over the steering lock, with the throttle at 0.5 up to ``kmh``: it reads the lane
    alone, as the benchmark's agents do (feature set ``lane``), and never senses the
    opponents. Tests and benchmarks drive it into traffic to see what contacts do to
    a car that does not avoid them."""

    kmh: float = 70.0
    steer_lock: float = 0.366

    def act(self, observation: np.ndarray, state: SCRState) -> np.ndarray:
        steer = max(-1.0, min(1.0, (state.angle - 0.5 * state.trackPos) / self.steer_lock))
        return np.array([steer, 0.5 if state.speedX < self.kmh else 0.0, 0.0], dtype=np.float32)


@dataclass
class RandomPolicy:
    """Random driving: uniform steer and throttle, the brake one step in ten.

    Uniform brake in [0, 1] would cancel the throttle (brakes are stronger than the
    engine) and keep the car standing still, which tests nothing.
    """

    rng: np.random.Generator
    brake_probability: float = 0.1

    def act(self, observation: np.ndarray, state: SCRState) -> np.ndarray:
        brake = self.rng.uniform(0, 1) if self.rng.uniform() < self.brake_probability else 0.0
        return np.array([self.rng.uniform(-1, 1), self.rng.uniform(0, 1), brake], dtype=np.float32)


class StandingPolicy:
    """Holds the brake: the car never moves (the stuck scheme's test case)."""

    def act(self, observation: np.ndarray, state: SCRState) -> np.ndarray:
        return np.array([0.0, 0.0, 1.0], dtype=np.float32)


PolicyFactory = Callable[[Track, VehicleParams, np.random.Generator], Policy]


@dataclass(frozen=True)
class ScriptedPolicy:
    """A registry entry: how to build the policy, and the beam angles it reads with
    (an SCR client chooses its 19 angles once, before the race starts)."""

    build: PolicyFactory
    description: str
    beams_deg: tuple[float, ...] | None = None
    """None: the scenario's (SCR's default unless its <sensors> say otherwise)."""


#: Scripted policies by name.
POLICIES: dict[str, ScriptedPolicy] = {
    "centerline": ScriptedPolicy(
        lambda track, params, rng: CenterlineDriver(track, params),
        "follows the axis at the grip limit's speed (reads the track's curvature)",
    ),
    "scr-simple": ScriptedPolicy(
        lambda track, params, rng: SimpleDriver.for_model(params.model),
        "the SCR championship's example driver (SCR sensors only)",
        SIMPLE_DRIVER_BEAMS_DEG,
    ),
    "full-throttle": ScriptedPolicy(
        lambda track, params, rng: CenterlineDriver(track, params, full_throttle=True),
        "centerline's steering at full throttle (slides off in curves)",
    ),
    "random": ScriptedPolicy(lambda track, params, rng: RandomPolicy(rng), "random actions"),
    "standing": ScriptedPolicy(lambda track, params, rng: StandingPolicy(), "holds the brake"),
}


def scripted_policy(name: str) -> ScriptedPolicy:
    return lookup(POLICIES, name, "policy")


def make_policy(name: str, track: Track, params: VehicleParams, seed: int) -> Policy:
    return scripted_policy(name).build(track, params, np.random.default_rng(seed))
