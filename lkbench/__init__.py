"""lkbench: a lane-keeping benchmark for deep RL, after El Sallab et al. (2016).

Importing lkbench registers one gymnasium id per bundled scenario,
``lkbench/<Scenario>-v3`` (e.g. ``lkbench/Racetrack-v3``); registering twice is safe.

The package is layered (``docs/architecture.md``): ``core`` < ``world`` < ``backends``
< ``scenario`` < ``task`` < ``agents`` < ``run``/``scr`` < ``bench`` < ``report`` <
``cli``. The names users reach for are importable from here (``lkbench.LaneKeepingEnv``,
``lkbench.load_scenario``...), loaded on first use so that ``import lkbench`` stays
light.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from lkbench._moved import install as install_moved_modules
from lkbench.core.version import ENV_VERSION, __version__
from lkbench.task.registration import env_id, register_envs

#: Public name -> module that defines it (imported when the name is first used).
_PUBLIC = {
    "LaneKeepingEnv": "lkbench.task.env",
    "SCRState": "lkbench.task.sensors",
    "FEATURE_SETS": "lkbench.task.features",
    "Scenario": "lkbench.scenario",
    "load_scenario": "lkbench.scenario",
    "make_policy": "lkbench.agents.scripted",
    "SimpleDriver": "lkbench.agents.scripted",
    "CenterlineDriver": "lkbench.agents.scripted",
    "SCRClient": "lkbench.scr.client",
    "evaluate": "lkbench.run.evaluation",
    "run_episode": "lkbench.run.evaluation",
}

__all__ = ["ENV_VERSION", "__version__", "env_id", "register_envs", *_PUBLIC]


def __getattr__(name: str) -> Any:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'lkbench' has no attribute {name!r}")
    attr = "load" if name == "load_scenario" else name
    return getattr(import_module(module), attr)


register_envs()
install_moved_modules()
