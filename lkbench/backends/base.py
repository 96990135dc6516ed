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
#: A race's grid (several cars, ``cars``): car k starts this far behind car k - 1 (m
#: of arc length), one lane to its left, as TORCS's staggered grid.
GRID_GAP_M = 10.0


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
    model: VehicleModel
    """The cars' vehicle model, read at every reset (an env may set another one
    before it: an episode's grip)."""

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


class RaceBackend(Backend, Protocol):
    """A backend that races several cars on one track (``cars`` > 1), each moved by
    its own vehicle model; car 0 is the ego of the single-car API above."""

    cars: int

    def grid_offset(self, car: int) -> float:
        """How far behind car 0 car ``car`` starts (m of arc length)."""

    def step_cars(self, controls: list[tuple[float, float, float]], off_road: list[bool]) -> None:
        """Hold each racing car's (steer, accel, brake) for one policy step."""

    def car(self, k: int) -> EgoReading:
        """Car k's pose and velocity now."""

    def opponents_of(self, k: int) -> list[tuple[float, float]]:
        """What car k sees as opponents: the traffic and the other racing cars."""

    def collisions_of(self, k: int) -> int:
        """Car k's contacts since reset, with traffic and with the other cars."""

    def retire(self, k: int) -> None:
        """Take car k off the track (its episode has ended): nobody sees or hits it."""


class BackendBase:
    """The simulator-independent half of a backend (subclasses add the simulator).

    Subclasses call ``__init__`` once their Track and lane count are known, draw the
    ego's start from :meth:`start_state` and the opponents' from
    :meth:`opponent_start`, and report each policy step's contact to
    :meth:`count_contact`.
    """

    def __init__(self, scenario: Scenario, track: Track, lane_count: int, cars: int = 1) -> None:
        self.scenario = scenario
        self.track = track
        self.lane_count = lane_count
        self.cars = cars
        self.model = VehicleModel(scenario.vehicle)
        episode = scenario.episode
        self.substeps = episode.simulation_frequency // episode.policy_frequency
        self.sim_dt = 1.0 / episode.simulation_frequency
        self.reset_contacts()

    @property
    def collisions(self) -> int:
        return self._collisions[0]

    # A backend of one car races alone: the race API on top of the single-car one
    # (HighwayBackend races several).
    def step_cars(self, controls: list[tuple[float, float, float]], off_road: list[bool]) -> None:
        (steer, accel, brake), (off,) = controls[0], off_road
        self.step(steer, accel, brake, off)  # type: ignore[attr-defined]

    def car(self, k: int) -> EgoReading:
        return self.ego()  # type: ignore[attr-defined]

    def opponents_of(self, k: int) -> list[tuple[float, float]]:
        return self.opponents()  # type: ignore[attr-defined]

    def retire(self, k: int) -> None:
        """A car alone has nobody to get out of the way of."""

    def collisions_of(self, k: int) -> int:
        return self._collisions[k]

    def lane_offset(self, s: float, lane: int) -> float:
        """Lateral offset (m, left of the axis) of the centre of lane ``lane`` at s."""
        half = self.track.widths[self.track.index_at(s)] / 2.0
        return -half + (lane + 0.5) * (2.0 * half / self.lane_count)

    @staticmethod
    def grid_offset(car: int) -> float:
        """How far behind car 0 car ``car`` starts (m of arc length)."""
        return car * GRID_GAP_M

    def start_state(self, car: int = 0) -> VehicleState:
        """Car ``car``'s state at the scenario's start (gear and rpm set by one zero
        step): the ego's start for car 0, its place on the grid for the others."""
        ego = self.scenario.ego
        s = (ego.start - self.grid_offset(car)) % self.track.length
        lane = (ego.lane + car) % self.lane_count
        x, y, yaw = self.track.pose_at(s, self.lane_offset(s, lane))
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
        self._collisions = [0] * self.cars
        self._in_contact = [False] * self.cars
        self.pair_contacts: dict[tuple[int, int], int] = {}
        """Contacts between racing cars i < j since reset, each counted once."""
        self._touching_pairs: set[tuple[int, int]] = set()

    def count_contact(self, touching: bool, car: int = 0) -> None:
        """Count a contact with traffic once, when it begins (TORCS's damage counts
        hits, not time)."""
        if touching and not self._in_contact[car]:
            self._collisions[car] += 1
        self._in_contact[car] = touching

    def count_pair_contacts(self, touching: set[tuple[int, int]]) -> None:
        """Count each contact between two racing cars once, when it begins: a point of
        damage for each of the two."""
        for pair in touching - self._touching_pairs:
            self.pair_contacts[pair] = self.pair_contacts.get(pair, 0) + 1
            for car in pair:
                self._collisions[car] += 1
        self._touching_pairs = set(touching)
