"""A scenario's compiled Track: the one way to get it outside an env.

The backend the scenario names compiles it (highway-env's road, SUMO's network through
netconvert); nothing is simulated, and the backend is closed at once.
"""

from __future__ import annotations

from lkbench.backends import make_backend
from lkbench.scenario import load
from lkbench.world.spec import Scenario
from lkbench.world.track import Track


def compiled_track(scenario: Scenario | str) -> tuple[Track, int]:
    """The Track and lane count of a scenario (or a bundled name or file)."""
    backend = make_backend(scenario if isinstance(scenario, Scenario) else load(scenario))
    try:
        return backend.track, backend.lane_count
    finally:
        backend.close()
