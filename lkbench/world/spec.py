"""What a scenario is: the frozen description of a world (its track, opponents, the
ego's start, the episode's clock, the vehicle and the sensors), with its defaults.

These dataclasses are the scenario files' model and the Python API (build a Scenario
in code, ``lkbench.scenario.save`` it); their defaults equal the XSD's (a test checks
it). They live below the simulator backends, which take a Scenario to build a world;
reading, writing and checking files is :mod:`lkbench.scenario`'s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from lkbench.core.errors import InputError
from lkbench.world.dynamics import VehicleParams
from lkbench.world.segments import Segment

#: SCR's default beam angles (degrees, clockwise: negative looks left of the car axis).
DEFAULT_BEAMS_DEG = tuple(float(a) for a in range(-90, 91, 10))
#: The feature sets a scenario may name: those of :data:`lkbench.task.features.FEATURE_SETS`
#: (a test keeps the two equal), listed here so that a file is checked where it is read.
FEATURE_SET_NAMES = ("paper", "lane", "scr29", "scr65")


def beams_problem(beams_deg: Sequence[float]) -> str | None:
    """What is wrong with a set of rangefinder angles, or None.

    SCR asks for 19 angles in [-180, 180] degrees (clockwise, negative = left); it
    requires no order (a client may send any 19 angles), and neither does lkbench.
    """
    try:
        angles = [float(a) for a in beams_deg]
    except (TypeError, ValueError):
        return f"rangefinder angles must be numbers, got {beams_deg!r}"
    if len(angles) != 19:
        return f"SCR has 19 rangefinders, got {len(angles)} angles"
    for k, a in enumerate(angles):
        if not math.isfinite(a):
            return f"angle {k} is {a}: rangefinder angles must be finite"
        if not -180.0 <= a <= 180.0:
            return f"angle {k} is {a:g} degrees, outside SCR's [-180, 180]"
    return None


@dataclass(frozen=True)
class HighwayRoadTrack:
    """A road shipped with highway-env (or built by lkbench from its lane classes)."""

    road: str
    """Name in :data:`lkbench.backends.highway_roads.HIGHWAY_ROADS`."""
    lanes: int | None = None
    """Lane count for roads that take one; None for the road's own."""


@dataclass(frozen=True)
class SegmentTrack:
    """A loop of segments from the origin heading +x, lanes laid around the axis."""

    segments: tuple[Segment, ...]
    lanes: int = 2
    lane_width: float = 4.0

    @property
    def width(self) -> float:
        return self.lanes * self.lane_width


@dataclass(frozen=True)
class SumoTrack:
    """SUMO plain XML files beside the scenario file, and the loop of edges to drive."""

    nodes: str
    edges: str
    loop: tuple[str, ...]
    connections: str | None = None


TrackSpec = HighwayRoadTrack | SegmentTrack | SumoTrack


@dataclass(frozen=True)
class OpponentSpec:
    """Opponents that lap the track."""

    count: int = 0
    min_speed: float = 6.0
    """Lowest initial and target speed (m/s), drawn uniformly per opponent."""
    max_speed: float = 9.0
    behaviour: str = "idm"
    """Car following: ``idm`` (highway-env's IDM with MOBIL lane changes)."""
    placement: str = "random"
    """``random`` (anywhere 15 m or more from the ego) or ``even`` (spread ahead)."""

    def __post_init__(self) -> None:  # what the XSD checks in a file
        if self.behaviour != "idm":
            raise InputError(f"opponents behaviour must be 'idm', got {self.behaviour!r}")
        if self.placement not in ("random", "even"):
            raise InputError(
                f"opponents placement must be 'random' or 'even', got {self.placement!r}"
            )


@dataclass(frozen=True)
class EgoStart:
    """Where and how the ego starts every episode."""

    start: float = 0.0
    """Distance from the start line along the track axis (m)."""
    lane: int = 0
    """Lane index, 0 the rightmost."""
    speed: float = 0.0
    """Initial speed (m/s)."""


@dataclass(frozen=True)
class EpisodeSpec:
    """Episode length and clock."""

    max_steps: int = 3000
    """Policy steps before truncation (cause ``time-limit``)."""
    simulation_frequency: int = 15
    """Physics steps per simulated second (Hz)."""
    policy_frequency: int = 5
    """Agent decisions per simulated second (Hz); divides simulation_frequency."""
    learned_laps: int = 10
    """Laps completed in one episode that count as "learned" (the paper's 10)."""

    @property
    def policy_dt(self) -> float:
        return 1.0 / self.policy_frequency


@dataclass(frozen=True)
class SensorSpec:
    """Defaults of the env's observation; gymnasium.make keywords override them."""

    noisy: bool = False
    features: str = "lane"
    beams_deg: tuple[float, ...] = DEFAULT_BEAMS_DEG
    """The 19 rangefinder angles (degrees, SCR's clockwise convention: negative = left)."""


@dataclass(frozen=True)
class Scenario:
    """Everything needed to build an env, validated once."""

    name: str
    backend: str
    track: TrackSpec
    opponents: OpponentSpec = field(default_factory=OpponentSpec)
    ego: EgoStart = field(default_factory=EgoStart)
    episode: EpisodeSpec = field(default_factory=EpisodeSpec)
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    sensors: SensorSpec = field(default_factory=SensorSpec)
    description: str = ""
    source: str = field(default="", compare=False)
    """The file it was read from: for messages, and to find files beside it."""

    @property
    def directory(self) -> Path:
        return Path(self.source).parent if self.source else Path.cwd()
