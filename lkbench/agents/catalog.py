"""Algorithms by name: their hyperparameters, how to build one, how to load one."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import import_module
from pathlib import Path
from typing import Any

import gymnasium as gym

from lkbench.agents import params as P
from lkbench.agents.base import Agent
from lkbench.core.lookup import lookup


@dataclass(frozen=True)
class Algorithm:
    """One contestant: what it is, its hyperparameter schema, where its code lives."""

    name: str
    description: str
    params: type
    maker: str
    """``module:function`` building an agent from (env, params, seed, tensorboard)."""
    loader: str
    """``module:function`` loading a saved agent from (name, directory, env, params)."""

    def make(self, env: gym.Env, params: Any, seed: int, tensorboard: str | None) -> Agent:
        module, fn = self.maker.split(":")
        return getattr(import_module(module), fn)(env, params, seed, tensorboard)

    def load(self, directory: Path, env: gym.Env, params: Any) -> Agent:
        module, fn = self.loader.split(":")
        return getattr(import_module(module), fn)(self.name, directory, env, params)


ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in (
        Algorithm(
            "qlearn",
            "tile-coded Q-learning (the paper's tabular learner)",
            P.QLearningParams,
            "lkbench.agents.qlearn:make_qlearn",
            "lkbench.agents.qlearn:load_qlearn",
        ),
        Algorithm(
            "dqn",
            "tiled DQN with replay memory and target network",
            P.DQNParams,
            "lkbench.agents.sb3:make_dqn",
            "lkbench.agents.sb3:load_sb3",
        ),
        Algorithm(
            "dqn-noreplay",
            "tiled DQN without replay memory (the paper's finding)",
            P.DQNNoReplayParams,
            "lkbench.agents.sb3:make_dqn_noreplay",
            "lkbench.agents.sb3:load_sb3",
        ),
        Algorithm(
            "ddac",
            "deep deterministic actor-critic: DDPG with stateful OU noise",
            P.DDACParams,
            "lkbench.agents.sb3:make_ddac",
            "lkbench.agents.sb3:load_sb3",
        ),
        Algorithm(
            "td3",
            "TD3 (2018), a modern reference",
            P.TD3Params,
            "lkbench.agents.sb3:make_td3",
            "lkbench.agents.sb3:load_sb3",
        ),
        Algorithm(
            "sac",
            "SAC (2018), a modern reference",
            P.SACParams,
            "lkbench.agents.sb3:make_sac",
            "lkbench.agents.sb3:load_sb3",
        ),
    )
}


def algorithm(name: str) -> Algorithm:
    return lookup(ALGORITHMS, name, "algorithm")


def describe_algorithms(scenario: str) -> list[str]:
    """``lkbench algos``' lines: each algorithm (rich markup) and its default
    hyperparameters on ``scenario`` (a bundled scenario's name)."""
    import dataclasses

    from lkbench.agents.base import load_hyperparameters

    lines = []
    for algo in ALGORITHMS.values():
        params = load_hyperparameters(algo.name, scenario, {}, algo.params)
        lines.append(f"[bold]{algo.name}[/bold]: {algo.description}")
        lines += [f"    {key} = {value}" for key, value in dataclasses.asdict(params).items()]
    return lines
