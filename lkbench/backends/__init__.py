"""Simulator backends: each turns a Scenario into a running simulation of a Track.

Backends are imported lazily by name, so that ``import lkbench`` never loads a
simulator it does not use.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

from lkbench.backends.base import Backend
from lkbench.registry import lookup

if TYPE_CHECKING:  # the scenario module imports the SCR adapter, which imports backends
    from lkbench.scenario import Scenario

#: Backend name -> "module:class", imported on first use.
BACKENDS: dict[str, str] = {
    "highway": "lkbench.backends.highway:HighwayBackend",
    "sumo": "lkbench.backends.sumo:SumoBackend",
}


def make_backend(scenario: Scenario, **options: object) -> Backend:
    """Instantiate the backend a scenario names, with backend-specific options."""
    target = lookup(BACKENDS, scenario.backend, "backend")
    module, cls = target.split(":")
    return getattr(import_module(module), cls)(scenario, **options)
