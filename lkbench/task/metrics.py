"""Per-episode metrics from the SCR states an episode went through.

One accumulator for every consumer (``lkbench drive``, training logs, evaluation), so
a number called "laps" or "steering smoothness" means the same everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lkbench.task.sensors import SCRState


@dataclass
class EpisodeMetrics:
    """Accumulates one episode; ``summary()`` gives the record."""

    policy_dt: float
    steps: int = 0
    reward: float = 0.0
    laps: int = 0
    distance: float = 0.0
    collisions: float = 0.0
    cause: str | None = None
    _abs_track_pos: float = 0.0
    _off_track_steps: int = 0
    _last_steer: float | None = None
    _steer_change: dict[bool, float] = field(default_factory=lambda: {False: 0.0, True: 0.0})
    _steer_steps: dict[bool, int] = field(default_factory=lambda: {False: 0, True: 0})
    last_lap_time: float = 0.0

    def update(self, state: SCRState, steer: float, reward: float, cause: str | None) -> None:
        """Record one policy step: the state reached, the steer that led there."""
        self.steps += 1
        self.reward += reward
        self.laps = state.laps
        self.distance = state.distRaced
        self.collisions = state.damage
        self.last_lap_time = state.lastLapTime
        self.cause = cause
        self._abs_track_pos += abs(state.trackPos)
        self._off_track_steps += abs(state.trackPos) > 1.0
        if self._last_steer is not None:
            self._steer_change[state.on_curve] += abs(steer - self._last_steer)
            self._steer_steps[state.on_curve] += 1
        self._last_steer = steer

    def steer_rate(self, on_curve: bool) -> float:
        """Mean |change of steer| per second on curves (True) or straights (False)."""
        n = self._steer_steps[on_curve]
        return self._steer_change[on_curve] / (n * self.policy_dt) if n else 0.0

    def summary(self) -> dict[str, float | int | str | None]:
        n = max(self.steps, 1)
        return {
            "steps": self.steps,
            "return": self.reward,
            "laps": self.laps,
            "distance_m": self.distance,
            "mean_abs_track_pos": self._abs_track_pos / n,
            "off_track_share": self._off_track_steps / n,
            "collisions": self.collisions,
            "last_lap_time_s": self.last_lap_time,
            "steer_rate_straight": self.steer_rate(False),
            "steer_rate_curve": self.steer_rate(True),
            "cause": self.cause,
        }
