"""The paper's four termination schemes, by name.

Every scheme ends an episode when the car turns horizontal or backwards on the track
(|angle| >= 90 degrees with |trackPos| <= 1, as ../shared/SCR.md words it): that is
scheme ``none``'s only end, where leaving the track costs reward but nothing else (a
car that spins off the road drives on and must find its way back). The other schemes
add out-of-track (|trackPos| > 1, with a large negative reward) and/or stuck (speedX
below a threshold after a grace period of initial acceleration).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from lkbench.core.lookup import lookup
from lkbench.task.sensors import SCRState

HORIZONTAL = "horizontal"
OUT_OF_TRACK = "out-of-track"
STUCK = "stuck"
TIME_LIMIT = "time-limit"


@dataclass(frozen=True)
class Termination:
    """A termination scheme: which conditions end an episode, and their numbers."""

    name: str
    out_of_track: bool
    stuck: bool
    stuck_grace_steps: int = 100
    """Policy steps of initial acceleration before the stuck condition applies."""
    stuck_speed_kmh: float = 5.0
    """speedX (km/h) below which the car is stuck."""
    out_of_track_reward: float = -10.0
    """Reward of the step that leaves the track when out-of-track ends the episode
    (the default reward is about +1 a step at 100 km/h on the axis)."""
    revision: int = 1
    """Revision of what the scheme ends, counted from lkbench 0.2.0; a cell's identity
    names it past 1 (lkbench.bench.cells), so that the cells of the schemes a change
    left alone keep their ids and results. 2: turning horizontal off the track no
    longer ends the episode (before: anywhere); it changed none and stuck, while
    out-of-track ends an off-track step first anyway."""

    def cause(self, state: SCRState, step: int) -> str | None:
        """The cause that ends the episode after policy step ``step``, or None.

        Out-of-track comes first: a car that leaves the road and spins in the same
        step is penalised as having left the road.
        """
        if self.out_of_track and abs(state.trackPos) > 1.0:
            return OUT_OF_TRACK
        if abs(state.angle) >= math.pi / 2 and abs(state.trackPos) <= 1.0:
            return HORIZONTAL
        if self.stuck and step >= self.stuck_grace_steps and state.speedX < self.stuck_speed_kmh:
            return STUCK
        return None

    def with_options(self, grace_steps: int | None, speed_kmh: float | None) -> Termination:
        """The same scheme with other stuck numbers (None keeps the default)."""
        return dataclasses.replace(
            self,
            stuck_grace_steps=self.stuck_grace_steps if grace_steps is None else grace_steps,
            stuck_speed_kmh=self.stuck_speed_kmh if speed_kmh is None else speed_kmh,
        )


#: The paper's four schemes, in its order.
TERMINATIONS: dict[str, Termination] = {
    t.name: t
    for t in (
        Termination("none", out_of_track=False, stuck=False, revision=2),
        Termination("out-of-track", out_of_track=True, stuck=False),
        Termination("stuck", out_of_track=False, stuck=True, revision=2),
        Termination("out-of-track+stuck", out_of_track=True, stuck=True),
    )
}


def termination(name: str) -> Termination:
    return lookup(TERMINATIONS, name, "termination scheme")
