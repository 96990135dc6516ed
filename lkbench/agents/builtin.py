"""The six built-in contestants, as the contestant API describes them.

Each is a :class:`~lkbench.agents.contestant.Contestant` like any user's: its
settings are ``lkbench/hyperparams/<name>.yml`` (the benchmark's settings, which the
reported suites use), its code is imported only when an agent is built or loaded
(torch and SB3 load with the first SB3 agent). ``--algo lkbench.agents.builtin:dqn``
names the same contestant as ``--algo dqn``.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module, resources
from pathlib import Path
from typing import Any

import yaml

from lkbench.agents import params as P
from lkbench.agents.contestant import Contestant
from lkbench.core.version import __version__


def _lazy(target: str, *bound: Any) -> Callable[..., Any]:
    """``module:function``, imported at the first call, with ``bound`` arguments first."""
    module, _, function = target.partition(":")

    def call(*args: Any) -> Any:
        return getattr(import_module(module), function)(*bound, *args)

    return call


def _settings(name: str) -> dict[str, Any]:
    """The YAML table of a built-in's settings (``default`` and per-scenario entries)."""
    path = Path(str(resources.files("lkbench.hyperparams") / f"{name}.yml"))
    return yaml.safe_load(path.read_text()) or {}


def _builtin(name: str, description: str, params: type, module: str, make: str) -> Contestant:
    loader = "load_qlearn" if module == "qlearn" else "load_sb3"
    return Contestant(
        name=name,
        build=_lazy(f"lkbench.agents.{module}:{make}"),
        load=_lazy(f"lkbench.agents.{module}:{loader}", name),
        description=description,
        params=params,
        settings=_settings(name),
        version=__version__,
    )


qlearn = _builtin(
    "qlearn", "tile-coded Q-learning (the paper's tabular learner)",
    P.QLearningParams, "qlearn", "make_qlearn",
)  # fmt: skip
dqn = _builtin(
    "dqn", "tiled DQN with replay memory and target network",
    P.DQNParams, "sb3", "make_dqn",
)  # fmt: skip
dqn_noreplay = _builtin(
    "dqn-noreplay", "tiled DQN without replay memory (the paper's finding)",
    P.DQNNoReplayParams, "sb3", "make_dqn_noreplay",
)  # fmt: skip
ddac = _builtin(
    "ddac", "deep deterministic actor-critic: DDPG with stateful OU noise",
    P.DDACParams, "sb3", "make_ddac",
)  # fmt: skip
td3 = _builtin("td3", "TD3 (2018), a modern reference", P.TD3Params, "sb3", "make_td3")
sac = _builtin("sac", "SAC (2018), a modern reference", P.SACParams, "sb3", "make_sac")

#: The built-ins by name, in the leaderboards' order.
BUILTINS: dict[str, Contestant] = {c.name: c for c in (qlearn, dqn, dqn_noreplay, ddac, td3, sac)}
