"""The protocol every simulator backend implements.

A backend knows its simulator and nothing of SCR: it reports the ego's pose and
velocity, the opponents' positions and the collisions so far; the SCR adapter does
the geometry. The ego is always moved by :class:`lkbench.dynamics.VehicleModel`.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from lkbench.dynamics import VehicleState
from lkbench.scr import EgoReading
from lkbench.track import Track


def ego_reading(state: VehicleState) -> EgoReading:
    """What every backend reports of its ego: the vehicle model's state."""
    c, s = math.cos(state.yaw), math.sin(state.yaw)
    return EgoReading(
        state.x, state.y, state.yaw, state.speed * c, state.speed * s, state.gear, state.rpm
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
