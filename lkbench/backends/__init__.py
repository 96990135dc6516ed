"""Simulator backends: each turns a Scenario into a running simulation of a Track.

Backends are imported lazily by name, so that ``import lkbench`` never loads a
simulator it does not use.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

from lkbench.backends.base import Backend
from lkbench.core.lookup import lookup

if TYPE_CHECKING:  # the scenario module imports the SCR adapter, which imports backends
    from lkbench.world.spec import Scenario

#: Backend name -> "module:class", imported on first use.
BACKENDS: dict[str, str] = {
    "highway": "lkbench.backends.highway:HighwayBackend",
    "sumo": "lkbench.backends.sumo:SumoBackend",
}


#: Backend name -> "module:function" answering (lanes, lap length) of a scenario's
#: track for the scenario checks, each None when it needs a simulation to know.
TRACK_FACTS: dict[str, str] = {
    "highway": "lkbench.backends.highway_roads:track_facts",
    "sumo": "lkbench.backends.sumo_network:track_facts",
}


def track_facts(scenario: Scenario) -> tuple[int | None, float | None]:
    """Lane count and lap length of a scenario's track, as its backend knows them
    (without starting a simulation): what the scenario's checks of meaning ask."""
    module, fn = lookup(TRACK_FACTS, scenario.backend, "backend").split(":")
    return getattr(import_module(module), fn)(scenario)


def make_backend(scenario: Scenario, **options: object) -> Backend:
    """Instantiate the backend a scenario names, with backend-specific options."""
    target = lookup(BACKENDS, scenario.backend, "backend")
    module, cls = target.split(":")
    return getattr(import_module(module), cls)(scenario, **options)
