"""Checkpoints of a training run, so that a killed run continues (``train --resume``).

A checkpoint is the directory ``<run>/checkpoint/``: the agent's ``save_checkpoint``
files (model, replay memory, the learner's random generators) and ``state.json`` (the
training step, the episodes finished, their wall time, the env's random generator).
It is taken at the end of an episode, the first after ``every_s`` seconds since the
last one, so that the kept rows of ``episodes.csv`` are exactly the finished episodes.

Written whole or not at all: into ``checkpoint.tmp/``, then the old checkpoint is
renamed ``checkpoint.old/``, the new one renamed into place and the old one deleted; a
kill at any moment leaves a complete ``checkpoint/`` or ``checkpoint.old/``.

A checkpoint is marked due at the step that ends an episode and written at the next
boundary the learner offers (``Agent.learn``'s ``on_boundary``), once it has learned
from that step: SB3 stores a transition and trains after the step's callback, so a
checkpoint written in the callback would lose them. With the env's generator as it
was before the episode's reset and the learner's random streams, a resumed run
continues the uninterrupted one exactly (tests/run: Q-learning and DQN).
"""

from __future__ import annotations

import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lkbench.agents.base import checkpointable
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_json

CHECKPOINT = "checkpoint"
STATE = "state.json"
#: Default wall seconds between checkpoints.
CHECKPOINT_EVERY_S = 60.0


@dataclass(frozen=True)
class CheckpointState:
    """What ``state.json`` records beside the agent's files."""

    step: int
    episodes: int
    wall_time_s: float
    env_rng: dict[str, Any]


def _candidates(run: Path) -> list[Path]:
    return [run / CHECKPOINT, run / f"{CHECKPOINT}.old"]


def has_checkpoint(run: Path) -> bool:
    """Whether a run directory holds a complete checkpoint to resume from."""
    return any((directory / STATE).is_file() for directory in _candidates(run))


def latest(run: Path) -> tuple[Path, CheckpointState]:
    """The newest complete checkpoint of a run (InputError when there is none)."""
    for directory in _candidates(run):
        if (directory / STATE).is_file():
            return directory, CheckpointState(**read_json(directory / STATE))
    raise InputError(
        f"{run}: no checkpoint to resume from (none is taken before the first episode "
        "ends after --checkpoint-every seconds); start over with --force"
    )


class Checkpointer:
    """Takes a run's checkpoints during training (call :meth:`after_step` each step)."""

    def __init__(self, run: Path, agent: Any, env: Any, every_s: float) -> None:
        self.run = run
        self.agent = agent
        self.env = env
        """The LaneKeepingEnv (unwrapped): its random generator is saved."""
        self.every_s = every_s
        self._last = time.monotonic()
        self._pending: CheckpointState | None = None
        self.enabled = checkpointable(agent) and getattr(env, "resumable", True)
        """False for a contestant whose agents cannot be checkpointed, or an env whose
        state a checkpoint does not hold (a track rotation): none is taken."""

    def after_step(self, step: int, log: Any) -> None:
        """``log``: the run's EpisodeLog (episodes so far, whether this step ended one,
        wall time), read only when a checkpoint is due: this runs every training step.
        A due checkpoint waits for :meth:`at_boundary`."""
        if not self.enabled:
            return
        if log.ended and time.monotonic() - self._last >= self.every_s:
            self._pending = CheckpointState(step, log.episodes, log.wall_time_s, log.rng_at_end)
            self._last = time.monotonic()

    def at_boundary(self) -> None:
        """The learner has learned from the last step: write a due checkpoint."""
        if self._pending is not None:
            self.write(self._pending)
            self._pending = None

    def write(self, state: CheckpointState) -> None:
        tmp, final, old = (self.run / f"{CHECKPOINT}{suffix}" for suffix in (".tmp", "", ".old"))
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        self.agent.save_checkpoint(tmp)
        write_json(tmp / STATE, state.__dict__)
        if final.exists():
            shutil.rmtree(old, ignore_errors=True)
            final.rename(old)
        tmp.rename(final)
        shutil.rmtree(old, ignore_errors=True)

    def remove(self) -> None:
        """A finished run needs no checkpoint (replay memories are large)."""
        for directory in (*_candidates(self.run), self.run / f"{CHECKPOINT}.tmp"):
            shutil.rmtree(directory, ignore_errors=True)
