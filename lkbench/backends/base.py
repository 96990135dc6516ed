"""The protocol every simulator backend implements, and what they all share.

A backend knows its simulator and nothing of SCR: it reports the ego's pose and
velocity (an :class:`EgoReading`, the boundary's one type), the opponents' positions
and the collisions so far; the SCR adapter does the geometry. The ego is always moved
by :class:`lkbench.world.dynamics.VehicleModel`. :class:`BackendBase` holds the logic every
backend must apply identically (the ego's start, lane offsets, opponent placement,
counting contacts), so that "the same track on both simulators" is one code path
rather than copies kept equal by hand.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple, Protocol

import numpy as np

from lkbench.world.dynamics import VehicleModel, VehicleState
from lkbench.world.track import Track

if TYPE_CHECKING:
    from lkbench.world.spec import Scenario

#: Opponents are not placed closer than this to the ego's start (m of arc length).
START_CLEARANCE = 15.0


class EgoReading(NamedTuple):
    """What a backend reports of the ego after a step (world frame, SI units)."""

    x: float
    y: float
    yaw: float
    vx: float
    vy: float
    gear: int = 0
    rpm: float = 0.0
    wheel_spin: tuple[float, float, float, float] | None = None
    """Spin velocity of each wheel (rad/s; front left, front right, rear left, rear
    right), None where the wheels roll without slip (the kinematic model)."""


def ego_reading(state: VehicleState) -> EgoReading:
    """What every backend reports of its ego: the vehicle model's state (its velocity
    turned into the world frame)."""
    c, s = math.cos(state.yaw), math.sin(state.yaw)
    lateral = state.lateral_speed
    spin = None
    if state.wheel_front is not None and state.wheel_rear is not None:
        spin = (state.wheel_front, state.wheel_front, state.wheel_rear, state.wheel_rear)
    return EgoReading(
        state.x,
        state.y,
        state.yaw,
        state.speed * c - lateral * s,
        state.speed * s + lateral * c,
        state.gear,
        state.rpm,
        spin,
    )


class Backend(Protocol):
    """A running simulation of one scenario."""

    track: Track
    """The closed track the ego drives, in the simulator's world coordinates."""
    lane_count: int
    """Lanes side by side on the road (equal widths), lane 0 the rightmost."""

    def reset(self, rng: np.random.Generator) -> None:
        """Start a new episode; all randomness (opponent placement...) from ``rng``."""

    def step(self, steer: float, accel: float, brake: float, off_road: bool) -> None:
        """Hold the SCR action for one policy step (several physics steps).

        ``off_road`` says whether the ego is past the road's edge (from the SCR state
        of the previous step), for the vehicle model's surface.
        """

    def ego(self) -> EgoReading:
        """The ego's pose, velocity, gear and rpm now."""

    def opponents(self) -> list[tuple[float, float]]:
        """Positions (x, y) of the opponents' centres now."""

    @property
    def collisions(self) -> int:
        """Contacts between the ego and an opponent since reset (SCR's damage)."""

    def close(self) -> None:
        """Release the simulator."""


class BackendBase:
    """The simulator-independent half of a backend (subclasses add the simulator).

    Subclasses call ``__init__`` once their Track and lane count are known, draw the
    ego's start from :meth:`start_state` and the opponents' from
    :meth:`opponent_start`, and report each policy step's contact to
    :meth:`count_contact`.
    """

    def __init__(self, scenario: Scenario, track: Track, lane_count: int) -> None:
        self.scenario = scenario
        self.track = track
        self.lane_count = lane_count
        self.model = VehicleModel(scenario.vehicle)
        episode = scenario.episode
        self.substeps = episode.simulation_frequency // episode.policy_frequency
        self.sim_dt = 1.0 / episode.simulation_frequency
        self._collisions = 0
        self._in_contact = False

    @property
    def collisions(self) -> int:
        return self._collisions

    def lane_offset(self, s: float, lane: int) -> float:
        """Lateral offset (m, left of the axis) of the centre of lane ``lane`` at s."""
        half = self.track.widths[self.track.index_at(s)] / 2.0
        return -half + (lane + 0.5) * (2.0 * half / self.lane_count)

    def start_state(self) -> VehicleState:
        """The ego's state at the scenario's start (gear and rpm set by one zero step)."""
        ego = self.scenario.ego
        x, y, yaw = self.track.pose_at(ego.start, self.lane_offset(ego.start, ego.lane))
        state = VehicleState(x, y, yaw, ego.speed)
        self.model.step(state, 0.0, 0.0, 0.0, 0.0)
        return state

    def opponent_start(self, rng: np.random.Generator, k: int) -> tuple[float, int, float]:
        """Opponent k's arc length, lane and speed: the k-th of n spread evenly ahead, or
        anywhere clear of the ego's start (``random``)."""
        opponents = self.scenario.opponents
        length = self.track.length
        if opponents.placement == "even":
            gap = (k + 1) * length / (opponents.count + 1)
            lane = k % self.lane_count
        else:
            gap = rng.uniform(START_CLEARANCE, max(START_CLEARANCE, length - START_CLEARANCE))
            lane = int(rng.integers(self.lane_count))
        speed = float(rng.uniform(opponents.min_speed, opponents.max_speed))
        return (self.scenario.ego.start + gap) % length, lane, speed

    def reset_contacts(self) -> None:
        self._collisions, self._in_contact = 0, False

    def count_contact(self, touching: bool) -> None:
        """Count a contact once, when it begins (TORCS's damage counts hits, not time)."""
        if touching and not self._in_contact:
            self._collisions += 1
        self._in_contact = touching
