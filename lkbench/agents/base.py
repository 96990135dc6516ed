"""What every agent offers, and hyperparameters as data.

Hyperparameters live in one YAML file per algorithm (``lkbench/hyperparams/<algo>.yml``)
with a ``default`` entry and optional entries per scenario; ``--hp key=value``
overrides them. Each algorithm declares its hyperparameters as a frozen dataclass, so
an unknown key is an error, never silently ignored.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import yaml

from lkbench.agents.param_checks import checked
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

    def save_checkpoint(self, directory: Path) -> None:
        """Write what continuing needs: the model (as ``save``), the replay memory
        where there is one, the learner's random generators. Called inside ``learn``
        (from the callback), between two steps."""

    def restore_checkpoint(self, directory: Path) -> None:
        """Take back what ``save_checkpoint`` wrote beside the model (the registry's
        loader has read the model from the same directory)."""


def load_hyperparameters(
    algo: str, scenario: str, overrides: Mapping[str, Any], schema: type
) -> Any:
    """The resolved hyperparameters: YAML default < YAML scenario entry < overrides."""
    path = Path(str(resources.files("lkbench.hyperparams") / f"{algo}.yml"))
    table = yaml.safe_load(path.read_text()) or {}
    values: dict[str, Any] = dict(table.get("default") or {})
    values.update(table.get(scenario) or {})
    values.update(overrides)
    known = {f.name for f in dataclasses.fields(schema)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise InputError(
            f"unknown hyperparameter(s) {', '.join(unknown)} for {algo}; "
            f"known: {', '.join(sorted(known))}"
        )
    return schema(**checked(schema, values, algo))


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
