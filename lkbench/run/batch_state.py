"""A fast-path batch's checkpoint: everything its training loop holds, between two steps.

A batch of DQN without replay runs for hours; killed (a session's end, a power cut),
it resumes from its last checkpoint instead of from zero, and its runs are an
uninterrupted batch's to the last bit (tests/fast/test_batch.py). The checkpoint is
the loop's whole state pickled at once (the batched learner with its networks,
optimisers, memories and generators; the envs with theirs; the episode sums, episode
counts, convergence watchers and curve points; the process's global torch and numpy
generators), written atomically into the batch's first run directory every
:func:`checkpoint_interval` seconds, and removed when the batch finishes. It is
read back only by the same batch: the runs' configurations are part of it.
"""

from __future__ import annotations

import dataclasses
import os
import pickle
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from lkbench.core.errors import InputError

#: The checkpoint's file, in the batch's first run directory.
BATCH_CHECKPOINT = "batch-checkpoint.pkl"
#: Seconds between two checkpoints (a checkpoint of 20 agents with replay memories is
#: hundreds of MB: not every minute, as a single run's); the environment variable
#: ``LKBENCH_BATCH_CHECKPOINT_S`` sets another interval for every batch of a machine.
BATCH_CHECKPOINT_EVERY_S = 300.0


def checkpoint_interval() -> float:
    """Seconds between a batch's checkpoints: $LKBENCH_BATCH_CHECKPOINT_S or the default."""
    value = os.environ.get("LKBENCH_BATCH_CHECKPOINT_S")
    try:
        return BATCH_CHECKPOINT_EVERY_S if value is None else max(0.0, float(value))
    except ValueError:
        raise InputError(f"LKBENCH_BATCH_CHECKPOINT_S={value!r}: give seconds") from None


@dataclass
class BatchState:
    """The training loop's state after ``step`` steps."""

    configs: list[dict[str, Any]]
    """The runs' configurations: a checkpoint resumes only the batch that wrote it."""
    step: int
    wall_time_s: float
    learner: Any
    vec: Any
    metrics: np.ndarray
    episodes: list[int]
    convergences: list[Any]
    curves: list[Any]
    global_rngs: dict[str, Any] = dataclasses.field(default_factory=dict)


def checkpoint_path(first_run: Path) -> Path:
    return Path(first_run) / BATCH_CHECKPOINT


def save(state: BatchState, first_run: Path) -> None:
    """Write the checkpoint atomically (a kill mid-write leaves the previous one)."""
    state.global_rngs = {"torch": torch.get_rng_state(), "numpy": np.random.get_state()}
    path = checkpoint_path(first_run)
    temporary = path.with_suffix(".tmp")
    with temporary.open("wb") as out:
        pickle.dump(state, out, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(temporary, path)


def load(configs: Sequence[dict[str, Any]], first_run: Path) -> BatchState | None:
    """The checkpoint of this batch (the same configurations), or None; the process's
    global generators are restored with it."""
    path = checkpoint_path(first_run)
    if not path.is_file():
        return None
    with path.open("rb") as source:
        state = pickle.load(source)
    if not isinstance(state, BatchState) or state.configs != list(configs):
        return None
    torch.set_rng_state(state.global_rngs["torch"])
    np.random.set_state(state.global_rngs["numpy"])
    return state


def remove(first_run: Path) -> None:
    checkpoint_path(first_run).unlink(missing_ok=True)
    checkpoint_path(first_run).with_suffix(".tmp").unlink(missing_ok=True)
