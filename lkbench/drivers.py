"""Scripted policies: the centerline reference driver and simple baselines.

The centerline driver is the sanity check of the SCR adapter's signs (it steers from
SCR's angle and trackPos alone, plus the track's curvature ahead) and the reference
row of every leaderboard. Its speed plan respects the grip limit: the speed allowed
by each curve, braked for in advance.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from lkbench.dynamics import G, VehicleModel, VehicleParams
from lkbench.registry import lookup
from lkbench.scr import KMH, SCRState
from lkbench.track import Track

#: Share of the grip the speed plan uses in curves and when braking.
LATERAL_MARGIN = 0.65
BRAKING_MARGIN = 0.6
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

    def __post_init__(self) -> None:
        self.speed_plan = self._plan_speeds()
        # Brake no harder than the plan assumes: with LATERAL_MARGIN of the grip in
        # cornering, the pair stays inside the friction circle (0.65^2 + 0.6^2 < 1).
        self._max_brake = min(1.0, BRAKING_MARGIN * self.params.grip * G / self.params.max_brake)

    def _plan_speeds(self) -> np.ndarray:
        mu_g = self.params.grip * G
        top = 0.95 * VehicleModel(self.params).top_speed()
        kappa = np.maximum(np.abs(self.track.curvature), 1e-6)
        v = np.minimum(np.sqrt(LATERAL_MARGIN * mu_g / kappa), top)
        ds = self.track.segment_lengths
        brake = BRAKING_MARGIN * mu_g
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
        delta = (
            math.atan(p.wheelbase * self.track.curvature_at(preview))
            + self.heading_gain * state.angle
            - self.offset_gain * (state.trackPos - lane_target)
        )
        steer = max(-1.0, min(1.0, delta / p.max_steer))
        if self.full_throttle:
            return np.array([steer, 1.0, 0.0], dtype=np.float32)
        target = self.speed_plan[self.track.index_at(state.distFromStart)]
        if gap < FOLLOW_DISTANCE:  # a car ahead on our line: keep a time gap
            target = min(target, max(0.0, (gap - 6.0) / 1.5))
        error = target - speed
        accel = max(0.0, min(1.0, 0.5 * error))
        brake = max(0.0, min(self._max_brake, -0.3 * error))
        return np.array([steer, accel, brake], dtype=np.float32)


def _passing_line(state: SCRState, offset: float) -> tuple[float, float]:
    """The trackPos to drive at, and the distance to the closest car ahead on it.

    With an opponent ahead within PASSING_DISTANCE, drive at trackPos +-offset on the
    side away from it; otherwise on the axis.
    """
    target, ahead, lateral_gap = 0.0, math.inf, math.inf
    for k in range(13, 23):  # sectors within +-50 degrees of straight ahead
        d = state.opponents[k]
        if d < PASSING_DISTANCE and d < ahead:
            bearing = math.radians(-180.0 + 10.0 * k + 5.0)
            lateral = d * math.sin(bearing)
            target = -offset if lateral > 0.0 else offset
            ahead, lateral_gap = d, abs(lateral)
    # Behind it while the lateral gap is below a car's width and a margin.
    return target, ahead if lateral_gap < CAR_CLEARANCE else math.inf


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

#: Scripted policies by name: (track, vehicle params, rng) -> policy.
POLICIES: dict[str, PolicyFactory] = {
    "centerline": lambda track, params, rng: CenterlineDriver(track, params),
    "full-throttle": lambda track, params, rng: CenterlineDriver(track, params, full_throttle=True),
    "random": lambda track, params, rng: RandomPolicy(rng),
    "standing": lambda track, params, rng: StandingPolicy(),
}


def make_policy(name: str, track: Track, params: VehicleParams, seed: int) -> Policy:
    return lookup(POLICIES, name, "policy")(track, params, np.random.default_rng(seed))
