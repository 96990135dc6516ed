"""Tiles shared by the discrete agents: action tiles and Sutton-style tile coding.

The paper approximates states by tiles and snaps actions to predefined tiles, for
both its tabular Q-learning and its DQN. :class:`ActionTiles` is that action grid
(steer x longitudinal), used by every discrete agent; :class:`TileCoder` is the state
side, used by Q-learning.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import gymnasium as gym
import numpy as np

from lkbench.agents.params import TileCodingParams
from lkbench.core.errors import InputError

#: Longitudinal tiles: (accel, brake) pairs.
LONGITUDINAL = {"accel": (1.0, 0.0), "coast": (0.0, 0.0), "brake": (0.0, 1.0)}


@dataclass(frozen=True)
class ActionTiles:
    """A grid over steer x longitudinal: ``steer_tiles`` evenly spaced steering values
    in [-1, 1] times accel / coast / brake; 7 x 3 = 21 actions by default."""

    steer_tiles: int = 7
    longitudinal: tuple[str, ...] = ("accel", "coast", "brake")

    def __post_init__(self) -> None:
        if self.steer_tiles < 2:
            raise InputError("at least 2 steering tiles are needed")
        unknown = set(self.longitudinal) - set(LONGITUDINAL)
        if unknown:
            raise InputError(
                f"unknown longitudinal tiles {sorted(unknown)}; use {list(LONGITUDINAL)}"
            )
        self._table  # noqa: B018  (built once, here)

    @cached_property
    def _table(self) -> np.ndarray:
        """(steer, accel, brake) of every tile, row ``index``."""
        steer = np.linspace(-1.0, 1.0, self.steer_tiles)
        table = [(s, *LONGITUDINAL[name]) for s in steer for name in self.longitudinal]
        return np.array(table, dtype=np.float32)

    @property
    def n(self) -> int:
        return len(self._table)

    @property
    def table(self) -> np.ndarray:
        """(steer, accel, brake) of every tile, row by index (a copy)."""
        return self._table.copy()

    def action(self, index: int) -> np.ndarray:
        """The SCR action (steer, accel, brake) of tile ``index``."""
        return self._table[index]

    def snap(self, action: np.ndarray) -> int:
        """The tile nearest to a continuous action (Euclidean in action space)."""
        d = np.sum((self._table - np.asarray(action, dtype=np.float32)) ** 2, axis=1)
        return int(np.argmin(d))


class TileCoder:
    """Sutton-style tile coding: ``tilings`` offset grids over a box, hashed to a table.

    Each input dimension is scaled by ``tiles`` over [low, high]; tiling k is shifted
    by k / tilings of a tile (uniform offsets, as in Sutton & Barto's tiles3 with
    asymmetric displacement 1, 3, 5...). Active tiles hash into ``size`` entries.
    """

    def __init__(
        self, low: np.ndarray, high: np.ndarray, tiles: int, tilings: int, size: int
    ) -> None:
        self.low = np.asarray(low, dtype=np.float64)
        self.scale = tiles / (np.asarray(high, dtype=np.float64) - self.low)
        self.tilings = tilings
        self.size = size
        dims = len(self.low)
        # Asymmetric displacements (1, 3, 5, ...) per dimension, as Sutton recommends.
        self._offsets = (np.arange(tilings)[:, None] * (2 * np.arange(dims) + 1)[None, :]) / tilings
        self._tiling_ids = np.arange(tilings, dtype=np.int64)
        self._mult = np.array([(1_000_003**k) % (2**31 - 1) for k in range(dims)], dtype=np.int64)

    def active(self, x: np.ndarray) -> np.ndarray:
        """Indices (one per tiling) of the tiles containing x."""
        scaled = (np.asarray(x, dtype=np.float64) - self.low) * self.scale
        coords = np.floor(scaled[None, :] + self._offsets).astype(np.int64)
        h = coords @ self._mult + self._tiling_ids * 2_654_435_761
        return np.mod(h, self.size)


class StateTiles:
    """The tile coding of named observation entries: ``inputs`` maps each entry of the
    env's feature set to its [low, high]; values are clipped into that box.

    The entries are coded in the observation's order, never in the mapping's: a run's
    hyperparameters come back from ``config.json`` with their keys sorted, and a coder
    that followed the mapping's order would hash every state of a reloaded agent to
    other tiles than the ones it was trained on.
    """

    def __init__(
        self,
        names: tuple[str, ...],
        inputs: dict[str, list[float]],
        tiles: int,
        tilings: int,
        size: int,
    ) -> None:
        unknown = [n for n in inputs if n not in names]
        if unknown:
            raise InputError(f"tile inputs {unknown} are not observation entries: {list(names)}")
        ordered = sorted(inputs, key=names.index)
        self._index = np.array([names.index(n) for n in ordered])
        bounds = np.array([inputs[n] for n in ordered], dtype=np.float64)
        self._low, self._high = bounds[:, 0], bounds[:, 1]
        self.coder = TileCoder(self._low, self._high, tiles, tilings, size)
        self.size = size

    def active(self, obs: np.ndarray) -> np.ndarray:
        """Indices of the active tiles (one per tiling)."""
        return self.coder.active(np.clip(obs[self._index], self._low, self._high))

    def arrays(self) -> tuple[Any, ...]:
        """The coding as arrays, for compiled code (:mod:`lkbench.fast.qlearn`): the
        entries' indices, their low and high bounds, the coder's scale, offsets,
        tiling ids, hash multipliers and table size."""
        c = self.coder
        return (
            self._index.astype(np.int64), self._low, self._high, c.scale, c._offsets,
            c._tiling_ids, c._mult, np.int64(c.size),
        )  # fmt: skip

    def binary(self, obs: np.ndarray) -> np.ndarray:
        """The state as a float32 vector of ``size`` entries, 1 on the active tiles."""
        out = np.zeros(self.size, dtype=np.float32)
        out[self.active(obs)] = 1.0
        return out


def state_tiles(env: gym.Env, params: TileCodingParams) -> StateTiles:
    """The StateTiles of tile-coding hyperparameters over an env's observation entries."""
    names = env.get_wrapper_attr("feature_names")
    return StateTiles(names, params.inputs, params.tiles, params.tilings, params.table_size)
