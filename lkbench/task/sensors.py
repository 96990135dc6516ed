"""The SCR adapter: (Track, ego, opponents) -> SCRState, and SCRState -> observations.

Names, units and signs follow the SCR championship manual (see ``shared/SCR.md``):

- ``angle``: track tangent minus car yaw, radians in [-pi, pi); positive when the car
  points to the RIGHT of the track axis.
- ``trackPos``: lateral offset over half the road width; +1 on the LEFT edge, -1 on the
  RIGHT edge.
- ``speedX``/``speedY``: velocity along the car's axis / to its left, km/h.
- ``track``: 19 rangefinders to the road edge, metres, capped at 200, all -1 while
  |trackPos| > 1. Beam angles are relative to the car axis and span CLOCKWISE, as in
  SCR: a NEGATIVE angle looks LEFT. The default is -90..+90 in 10 degree steps, so
  ``track[0]`` looks left, ``track[9]`` straight ahead, ``track[18]`` right. (Source:
  the SCR manual, arXiv:1304.1672, table 1, and the championship server's sensor code,
  which hands the negative of (tangent - yaw + beam angle) to its edge search, where a
  positive angle meets the left border; its SimpleDriver reads track[10] as "+5
  degrees, right".)
- ``opponents``: 36 sectors of 10 degrees spanning CLOCKWISE from -180 to +180, as in
  SCR: sector k holds clockwise bearings [-180 + 10k, -170 + 10k), so an opponent 90
  degrees to the left is in sector 9, to the right in sector 27, just right of the
  axis in 18, just left in 17 (the server computes (yaw - bearing) + 180, over 10).
  Centre-to-centre distance to the closest opponent, 200 when none within 200 m.
- ``laps``: completed laps, each one a whole track length of net forward progress
  since the episode started (starts need not be on the start line); ``distRaced`` is
  that net progress in metres (negative after driving backwards from the start).
- ``damage``: lkbench counts collisions (one point per contact with an opponent).
- ``wheelSpinVel``: the four wheels' spin velocities (rad/s) of the dynamic vehicle
  model (front, then rear; the two wheels of an axle are one in a single-track model);
  speed over wheel radius where the kinematic model has no wheel slip.
- ``racePos``: the car's place in a race of several (:class:`lkbench.task.race.RaceEnv`),
  by distance raced, 1 the leader; 1 when it races alone.
- Not simulated, hence omitted: focus, fuel, z, speedZ (always 0 on flat roads).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from lkbench.backends.base import EgoReading
from lkbench.core.errors import InputError
from lkbench.world.spec import DEFAULT_BEAMS_DEG, beams_problem
from lkbench.world.track import Track, wrap_angle

#: Rangefinder and opponent sensor range (metres), as SCR.
SENSOR_RANGE = 200.0
#: Version of the sensor directions. 1: rangefinders and opponent sectors counter-
#: clockwise (mirrored against SCR); 2: clockwise, as SCR. Recorded in every run's
#: config.json, so that a policy is never driven with mirrored inputs.
SENSOR_CONVENTION = 2
#: Relative noise (standard deviation over value) with SCR's ``-noisy`` flag.
TRACK_NOISE = 0.10
OPPONENT_NOISE = 0.02
#: Wheel radius (m) used to express speed as wheel spin for the scr29 feature set.
WHEEL_RADIUS = 0.3
KMH = 3.6


@dataclass(slots=True, eq=False)
class SCRState:
    """One reading of the SCR sensors, with SCR's field names (see module docstring)."""

    angle: float
    trackPos: float
    speedX: float
    speedY: float
    track: np.ndarray
    opponents: np.ndarray
    distFromStart: float
    distRaced: float
    laps: int
    curLapTime: float
    lastLapTime: float
    damage: float
    gear: int
    rpm: float
    wheelSpinVel: np.ndarray = field(default_factory=lambda: np.zeros(4))
    """rad/s: front left, front right, rear left, rear right (SCR's order)."""
    # lkbench extras, for metrics and plots (never in an observation by default).
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    curvature: float = 0.0
    """Signed curvature of the track at distFromStart (1/m, positive to the left)."""
    on_curve: bool = False
    """Whether distFromStart lies on a curve (the straight/curve label of the Track)."""
    racePos: int = 1
    """The car's place among the racing cars by distance raced (1: leading, or alone)."""

    def as_dict(self) -> dict[str, object]:
        return {name: _plain(getattr(self, name)) for name in self.__slots__}

    def __deepcopy__(self, memo: dict) -> SCRState:
        """A fast deep copy: vector envs (SB3's DummyVecEnv) deep-copy ``info`` every
        step, and the generic deepcopy of this state cost more than the env step."""
        clone = object.__new__(SCRState)
        for name in self.__slots__:
            value = getattr(self, name)
            object.__setattr__(
                clone, name, value.copy() if isinstance(value, np.ndarray) else value
            )
        return clone

    def __eq__(self, other: object) -> bool:
        """Field-by-field equality (arrays compared element-wise): for determinism checks."""
        if not isinstance(other, SCRState):
            return NotImplemented
        return all(np.array_equal(getattr(self, n), getattr(other, n)) for n in self.__slots__)


def _plain(value: object) -> object:
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


@dataclass
class _LapState:
    hint: int = 0
    s: float = 0.0
    progress: float = 0.0
    """Net arc length driven along the axis since reset (negative when reversing)."""
    laps: int = 0
    time: float = 0.0
    lap_start_time: float = 0.0
    last_lap_time: float = 0.0


@dataclass
class SCRAdapter:
    """Turns backend readings into SCRStates for one track; keeps lap bookkeeping.

    One adapter per env: ``reset`` at the start of an episode, ``read`` after every
    policy step with the time step that passed.
    """

    track: Track
    beams_deg: Sequence[float] = DEFAULT_BEAMS_DEG
    noisy: bool = False
    rng: np.random.Generator = field(default_factory=np.random.default_rng)
    noise_scale: float = 1.0
    """The noise's deviations times this (1: SCR's); an env with a noise band sets it
    every episode."""

    def __post_init__(self) -> None:
        problem = beams_problem(self.beams_deg)
        if problem:
            raise InputError(f"beams_deg: {problem}")
        # Stored counter-clockwise (world angle = yaw + beam): SCR's clockwise angles negated.
        self._beams = -np.radians(np.asarray(self.beams_deg, dtype=float))
        self._ux = np.empty(19)
        self._uy = np.empty(19)
        self._lap = _LapState()

    def reset(self, ego: EgoReading, opponents: Sequence[tuple[float, float]]) -> SCRState:
        proj = self.track.project(ego.x, ego.y)
        self._lap = _LapState(hint=proj.index, s=proj.s)
        return self._state(ego, opponents, proj, damage=0.0)

    def read(
        self,
        ego: EgoReading,
        opponents: Sequence[tuple[float, float]],
        dt: float,
        damage: float,
    ) -> SCRState:
        lap = self._lap
        proj = self.track.project(ego.x, ego.y, lap.hint)
        lap.progress += self.track.progress(lap.s, proj.s)
        lap.hint, lap.s = proj.index, proj.s
        lap.time += dt
        # A lap counts when net progress first reaches a new multiple of the length:
        # laps run from wherever the episode started, across the start line, and
        # driving backwards and forwards again over a line does not count twice.
        laps = int(lap.progress // self.track.length)
        if laps > lap.laps:
            lap.laps = laps
            lap.last_lap_time = lap.time - lap.lap_start_time
            lap.lap_start_time = lap.time
        return self._state(ego, opponents, proj, damage)

    def _state(self, ego, opponents, proj, damage: float) -> SCRState:
        lap = self._lap
        c, s = math.cos(ego.yaw), math.sin(ego.yaw)
        track_pos = proj.r / proj.half_width
        i = proj.index
        speed_x = (ego.vx * c + ego.vy * s) * KMH
        return SCRState(
            angle=wrap_angle(proj.heading - ego.yaw),
            trackPos=track_pos,
            speedX=speed_x,
            speedY=(-ego.vx * s + ego.vy * c) * KMH,
            track=self._rangefinders(ego, i, abs(track_pos) > 1.0),
            opponents=self._opponents(ego, opponents),
            distFromStart=proj.s,
            distRaced=lap.progress,
            laps=lap.laps,
            curLapTime=lap.time - lap.lap_start_time,
            lastLapTime=lap.last_lap_time,
            damage=damage,
            gear=ego.gear,
            rpm=ego.rpm,
            wheelSpinVel=self._wheel_spin(ego, speed_x),
            x=ego.x,
            y=ego.y,
            yaw=ego.yaw,
            curvature=float(self.track.curvature[i]),
            on_curve=bool(self.track.is_curve[i]),
        )

    @staticmethod
    def _wheel_spin(ego: EgoReading, speed_x: float) -> np.ndarray:
        """The backend's wheel speeds, or rolling without slip where it has none."""
        if ego.wheel_spin is None:
            return np.full(4, speed_x / KMH / WHEEL_RADIUS)
        return np.array(ego.wheel_spin)

    def _rangefinders(self, ego: EgoReading, index: int, off_track: bool) -> np.ndarray:
        if off_track:
            return np.full(19, -1.0)
        np.cos(self._beams + ego.yaw, out=self._ux)
        np.sin(self._beams + ego.yaw, out=self._uy)
        out = np.empty(19)
        self.track.rays.cast(ego.x, ego.y, index, self._ux, self._uy, SENSOR_RANGE, out)
        if self.noisy:
            out *= 1.0 + TRACK_NOISE * self.noise_scale * self.rng.standard_normal(19)
            np.clip(out, 0.0, SENSOR_RANGE, out=out)
        return out

    def _opponents(self, ego: EgoReading, opponents: Sequence[tuple[float, float]]) -> np.ndarray:
        out = np.full(36, SENSOR_RANGE)
        for ox, oy in opponents:
            dx, dy = ox - ego.x, oy - ego.y
            dist = math.hypot(dx, dy)
            if dist >= SENSOR_RANGE:
                continue
            clockwise_bearing = wrap_angle(ego.yaw - math.atan2(dy, dx))
            sector = int((math.degrees(clockwise_bearing) + 180.0) // 10.0) % 36
            if self.noisy:
                dist *= 1.0 + OPPONENT_NOISE * self.noise_scale * float(self.rng.standard_normal())
            if dist < out[sector]:
                out[sector] = dist
        return out
