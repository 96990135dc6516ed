"""Feature sets: named maps from an :class:`SCRState` to the float32 vector an agent
observes, with the bounds of each entry (the env's observation space).

``lane`` is the scenarios' default (what a lane keeper needs); ``paper`` is exactly the
two inputs of El Sallab et al. (2016); ``scr29`` and ``scr65`` are the states of
DDPG-Keras-Torcs and of SCR clients that read the opponents too.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lkbench.core.errors import InputError
from lkbench.core.lookup import lookup
from lkbench.task.sensors import SENSOR_RANGE, SCRState


@dataclass(frozen=True)
class FeatureSet:
    """A named map SCRState -> float32 vector, with the bounds of each entry."""

    name: str
    description: str
    encode: Callable[[SCRState], np.ndarray]
    names: tuple[str, ...]
    """Name of each entry, e.g. ``trackPos`` or ``track9`` (agents select inputs by it)."""
    low: np.ndarray
    high: np.ndarray

    @property
    def size(self) -> int:
        return len(self.low)

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise InputError(
                f"feature set {self.name!r} has no entry {name!r}; it has {', '.join(self.names)}"
            ) from None


#: trackPos enters observations clipped to +-this: past 10 half-widths off the road
#: the exact distance tells a policy nothing more, and bounded spaces are checkable.
TRACK_POS_CLIP = 10.0


def _track_pos(st: SCRState) -> float:
    return max(-TRACK_POS_CLIP, min(TRACK_POS_CLIP, st.trackPos))


def _bounds(*parts: tuple[int, float, float]) -> tuple[np.ndarray, np.ndarray]:
    low = np.concatenate([np.full(n, lo, dtype=np.float32) for n, lo, _ in parts])
    high = np.concatenate([np.full(n, hi, dtype=np.float32) for n, _, hi in parts])
    return low, high


def _names(*parts: str | tuple[str, int]) -> tuple[str, ...]:
    out: list[str] = []
    for part in parts:
        if isinstance(part, tuple):
            out.extend(f"{part[0]}{k}" for k in range(part[1]))
        else:
            out.append(part)
    return tuple(out)


SCR29_NAMES = _names(
    "angle", ("track", 19), "trackPos", "speedX", "speedY", "speedZ", ("wheelSpinVel", 4), "rpm"
)
ANGLE = (1, -1.0, 1.0)
TRACK_POS = (1, -TRACK_POS_CLIP, TRACK_POS_CLIP)
SPEED = (1, -1.0, 1.0)
RANGES = (19, -1.0 / SENSOR_RANGE, 1.0)
SCR29_BOUNDS = _bounds(ANGLE, RANGES, TRACK_POS, SPEED, SPEED, SPEED, (4, 0.0, 2.0), (1, 0.0, 1.0))


def _paper(st: SCRState) -> np.ndarray:
    return np.array([_track_pos(st), st.speedX / 300.0], dtype=np.float32)


def _lane(st: SCRState) -> np.ndarray:
    out = np.empty(23, dtype=np.float32)
    out[0] = st.angle / math.pi
    out[1] = _track_pos(st)
    out[2] = st.speedX / 300.0
    out[3] = st.speedY / 300.0
    out[4:] = st.track / SENSOR_RANGE
    return out


def _scr29(st: SCRState) -> np.ndarray:
    out = np.empty(29, dtype=np.float32)
    out[0] = st.angle / math.pi
    out[1:20] = st.track / SENSOR_RANGE
    out[20] = _track_pos(st)
    out[21] = st.speedX / 300.0
    out[22] = st.speedY / 300.0
    out[23] = 0.0  # speedZ: flat roads
    out[24:28] = st.wheelSpinVel / 100.0
    out[28] = st.rpm / 10000.0
    return out


def _scr65(st: SCRState) -> np.ndarray:
    return np.concatenate((_scr29(st), (st.opponents / SENSOR_RANGE).astype(np.float32)))


#: Named feature sets. ``lane`` is the scenarios' default: what a lane keeper needs.
FEATURE_SETS: dict[str, FeatureSet] = {
    fs.name: fs
    for fs in (
        FeatureSet(
            "paper",
            "trackPos, speedX/300: exactly the two inputs of El Sallab et al. (2016)",
            _paper,
            ("trackPos", "speedX"),
            *_bounds(TRACK_POS, SPEED),
        ),
        FeatureSet(
            "lane",
            "angle/pi, trackPos, speedX/300, speedY/300, track/200 (19): the default",
            _lane,
            _names("angle", "trackPos", "speedX", "speedY", ("track", 19)),
            *_bounds(ANGLE, TRACK_POS, SPEED, SPEED, RANGES),
        ),
        FeatureSet(
            "scr29",
            "DDPG-Keras-Torcs's 29 values: angle/pi, track/200 (19), trackPos, "
            "speedX/Y/Z/300, wheelSpinVel/100 (4), rpm/10000",
            _scr29,
            SCR29_NAMES,
            *SCR29_BOUNDS,
        ),
        FeatureSet(
            "scr65",
            "scr29 followed by opponents/200 (36)",
            _scr65,
            SCR29_NAMES + _names(("opponents", 36)),
            np.concatenate((SCR29_BOUNDS[0], np.zeros(36, dtype=np.float32))),
            np.concatenate((SCR29_BOUNDS[1], np.ones(36, dtype=np.float32))),
        ),
    )
}


def feature_set(name: str) -> FeatureSet:
    return lookup(FEATURE_SETS, name, "feature set")
