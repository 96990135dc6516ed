"""The run directory: the one place that knows its file names.

A training run (``lkbench train --out DIR``, a bench cell's ``run/``) holds
``config.json`` (the resolved configuration and provenance), ``episodes.csv`` (one row
per training episode), the model, ``checkpoint/`` while it runs, and ``summary.json``,
written last: a directory without it is an unfinished run. An evaluation directory
(``eval/`` of a cell, a run directory itself after ``lkbench eval``, or its
``eval-<scenario>/``) holds ``eval.json`` and ``trajectory.csv`` (episode 0).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from lkbench.core.errors import InputError

#: A bench cell's directory holds its training run and its evaluation under these.
CELL_RUN = "run"
CELL_EVAL = "eval"


@dataclass(frozen=True)
class EvalDir:
    """Where one evaluation's files live."""

    path: Path

    @property
    def result(self) -> Path:
        return self.path / "eval.json"

    @property
    def trajectory(self) -> Path:
        return self.path / "trajectory.csv"


@dataclass(frozen=True)
class RunDir:
    """A training run's directory and its files."""

    path: Path

    @property
    def config(self) -> Path:
        return self.path / "config.json"

    @property
    def episodes(self) -> Path:
        return self.path / "episodes.csv"

    @property
    def summary(self) -> Path:
        return self.path / "summary.json"

    @property
    def curve(self) -> Path:
        """The learning curve's rows (:mod:`lkbench.run.curve`), when it has one."""
        return self.path / "curve.csv"

    @property
    def finished(self) -> bool:
        return self.summary.is_file()

    def evaluation(self, scenario: str | None = None) -> EvalDir:
        """Where ``lkbench eval`` writes: the run directory itself, or ``eval-<name>/``
        for an evaluation on another scenario."""
        return EvalDir(self.path if scenario is None else self.path / f"eval-{scenario}")

    def make_room(self, force: bool, resume: bool) -> None:
        """Get the directory ready for ``train``: a run directory never mixes two runs.

        An existing non-empty directory is refused unless ``force`` deletes it first or
        ``resume`` continues it (checked by :func:`lkbench.run.train.resume_config`)."""
        target = self.path
        if resume and force:
            raise InputError("--resume continues a run and --force deletes it: choose one")
        if resume or not target.exists():
            return
        if target.is_dir() and not any(target.iterdir()):
            return
        if not force:
            raise InputError(
                f"{target}: exists and is not an empty directory; choose another --out, "
                "--resume to continue a killed run, or --force to delete it first"
            )
        if target.is_dir():
            shutil.rmtree(target)
        else:
            target.unlink()


def locate_evaluation(path: Path, scenario: str | None = None) -> tuple[EvalDir, Path] | None:
    """The evaluation and the run configuration behind ``path``: a run directory after
    ``lkbench eval`` (``scenario``: its ``eval-<scenario>/``) or a bench cell; None
    when there is no trajectory and configuration there."""
    if scenario is not None:
        candidates = [RunDir(path).evaluation(Path(scenario).stem)]
    else:
        candidates = [EvalDir(path), EvalDir(path / CELL_EVAL)]
    found = next((e for e in candidates if e.trajectory.is_file()), None)
    configs = (RunDir(path).config, RunDir(path / CELL_RUN).config)
    config = next((c for c in configs if c.is_file()), None)
    return None if found is None or config is None else (found, config)
