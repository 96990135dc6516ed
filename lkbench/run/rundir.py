"""The run directory: the one place that knows its file names.

A training run (``lkbench train --out DIR``, a bench cell's ``run/``) holds
``config.json`` (the resolved configuration and provenance), ``episodes.csv`` (one row
per training episode), the model, ``checkpoint/`` while it runs, and ``summary.json``,
written last: a directory without it is an unfinished run. An evaluation directory
(``eval/`` of a cell, a run directory itself after ``lkbench eval``, or its
``eval-<scenario>/``) holds ``eval.json`` and the trajectory of episode 0:
``trajectory.csv.gz`` (float32 values, gzip without a timestamp, so the same run
gives the same bytes), or ``trajectory.csv`` in records before lkbench 0.3.0.
"""

from __future__ import annotations

import csv
import gzip
import io
import shutil
from dataclasses import dataclass
from pathlib import Path

from lkbench.core.errors import InputError

#: A bench cell's directory holds its training run and its evaluation under these.
CELL_RUN = "run"
CELL_EVAL = "eval"
#: The trajectory file of an evaluation.
TRAJECTORY = "trajectory.csv.gz"


@dataclass(frozen=True)
class EvalDir:
    """Where one evaluation's files live."""

    path: Path

    @property
    def result(self) -> Path:
        return self.path / "eval.json"

    @property
    def trajectory(self) -> Path:
        """The trajectory file there is (the compressed one when both could be)."""
        compressed = self.path / TRAJECTORY
        old = self.path / "trajectory.csv"
        return old if old.is_file() and not compressed.is_file() else compressed

    def write_trajectory(
        self, fields: tuple[str, ...], rows: list[tuple], decimals: dict[str, int]
    ) -> Path:
        """Write the rows compressed, each number with its field's decimals (integers
        as they are): a figure's resolution, not the float's, so a 3,000-step episode
        takes about 50 KB instead of 140 KB as float32 text."""
        path = self.path / TRAJECTORY
        text = io.StringIO()
        writer = csv.writer(text)
        writer.writerow(fields)
        places = [decimals.get(f) for f in fields]
        for row in rows:
            writer.writerow(
                [
                    v if isinstance(v, int) or d is None else f"{v:.{d}f}"
                    for v, d in zip(row, places, strict=True)
                ]
            )
        with path.open("wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0) as out:
            out.write(text.getvalue().encode())
        return path


def read_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file, compressed (``.gz``) or not."""
    if path.suffix == ".gz":
        with gzip.open(path, "rt", newline="") as f:
            return list(csv.DictReader(f))
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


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
