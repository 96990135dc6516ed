"""What every agent offers (the Agent protocol of the contestant API), and ``--hp``.

A contestant's settings (:mod:`lkbench.agents.contestant`; the built-ins' are
``lkbench/hyperparams/<algo>.yml``) have a ``default`` entry and optional entries per
scenario; ``--hp key=value`` overrides them. A contestant that declares its
hyperparameters as a frozen dataclass gets every key and value checked.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import yaml

from lkbench.core.errors import InputError
from lkbench.task.sensors import SCRState

#: Called after every training step with the number of steps so far; returning
#: False stops training.
StepCallback = Callable[[int], bool]


class TrainingDiverged(RuntimeError):
    """A NaN or infinity appeared in an observation, an action or a loss."""


class Agent(Protocol):
    """A learning agent: trains on an env, then acts deterministically."""

    def learn(
        self,
        total_steps: int,
        callback: StepCallback,
        start_step: int = 0,
        on_boundary: Callable[[], None] | None = None,
    ) -> None:
        """Train up to ``total_steps`` env steps in all (the env was given at
        construction); ``start_step`` > 0 continues a restored checkpoint, with the
        exploration schedules where they were. ``on_boundary`` is called where the
        learner has learned from every step so far (where a checkpoint is whole)."""

    def act(self, observation: np.ndarray, state: SCRState | None = None) -> np.ndarray:
        """The deterministic SCR action (steer, accel, brake) for an observation."""

    def save(self, directory: Path) -> Path:
        """Write the model into ``directory``; return the file."""


class Checkpointable(Agent, Protocol):
    """An agent a killed run can continue: optional for a contestant (without these
    two methods, a killed cell or ``train`` run starts over). The built-ins have them."""

    def save_checkpoint(self, directory: Path) -> None:
        """Write what continuing needs: the model (as ``save``), the replay memory
        where there is one, the learner's random generators. Called inside ``learn``
        (from the callback), between two steps."""

    def restore_checkpoint(self, directory: Path) -> None:
        """Take back what ``save_checkpoint`` wrote beside the model (the contestant's
        ``load`` has read the model from the same directory)."""


def checkpointable(agent: Agent) -> bool:
    """Whether an agent can be checkpointed (and a run of it resumed)."""
    return callable(getattr(agent, "save_checkpoint", None)) and callable(
        getattr(agent, "restore_checkpoint", None)
    )


def parse_overrides(pairs: list[str]) -> dict[str, Any]:
    """``["lr=1e-3", "net_arch=[64, 64]"]`` -> typed values (parsed as YAML)."""
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--hp takes key=value, got {pair!r}")
        out[key.strip()] = yaml.safe_load(value)
    return out


def check_finite(what: str, value: np.ndarray | float, step: int) -> None:
    """Stop training at the first NaN or infinity, naming what and the step."""
    if not np.all(np.isfinite(value)):
        raise TrainingDiverged(f"{what} is not finite at training step {step}: {value}")
