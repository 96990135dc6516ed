"""The run directory: the one place that knows its file names.

A training run (``lkbench train --out DIR``, a bench cell's ``run/``) holds
``config.json`` (the resolved configuration and provenance), ``episodes.csv`` (one row
per training episode, appended while it runs), the model, ``checkpoint/`` while it
runs, and ``summary.json``, written last: a directory without it is an unfinished run.
A finished run's episode log is ``episodes.csv.xz`` (xz-compressed when the run ends: a
fifth of the bytes, and pandas and ``xzcat`` read it as they are).
An evaluation directory (``eval/`` of a cell, a run directory itself after ``lkbench
eval``, or its ``eval-<scenario>/``) holds ``eval.json`` and the trajectory of episode 0,
``trajectory.csv.xz``. Older records keep the names they were written with and still
read: ``trajectory.csv.gz`` and a plain ``episodes.csv`` (0.3.x), ``trajectory.csv``
(before 0.3.0). xz output has no timestamp: the same run gives the same bytes.
"""

from __future__ import annotations

import csv
import gzip
import io
import lzma
import shutil
from dataclasses import dataclass
from pathlib import Path

from lkbench.core.errors import InputError
from lkbench.core.jsonio import write_atomic, write_json

#: A bench cell's directory holds its training run and its evaluation under these.
CELL_RUN = "run"
CELL_EVAL = "eval"
#: The trajectory file of an evaluation, then the names older records used.
TRAJECTORY = "trajectory.csv.xz"
OLDER_TRAJECTORIES = ("trajectory.csv.gz", "trajectory.csv")
#: A training run's episode log while it runs, and once the run has finished.
EPISODE_LOG = "episodes.csv"
EPISODES = "episodes.csv.xz"


def compress(text: bytes) -> bytes:
    """xz at its strongest preset: deterministic bytes, and CSV compresses 5-10x."""
    return lzma.compress(text, preset=9)


@dataclass(frozen=True)
class EvalDir:
    """Where one evaluation's files live."""

    path: Path

    @property
    def result(self) -> Path:
        return self.path / "eval.json"

    @property
    def trajectory(self) -> Path:
        """The trajectory file there is (today's name when there is none yet)."""
        for name in (TRAJECTORY, *OLDER_TRAJECTORIES):
            if (self.path / name).is_file():
                return self.path / name
        return self.path / TRAJECTORY

    def write_trajectory(
        self, fields: tuple[str, ...], rows: list[tuple], decimals: dict[str, int]
    ) -> Path:
        """Write the rows compressed, each number with its field's decimals (integers
        as they are): a figure's resolution, not the float's, so a 3,000-step episode
        takes about 33 KB instead of 140 KB as float32 text."""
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
        write_atomic(path, compress(text.getvalue().encode()))
        return path


def read_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file, compressed (``.xz``, ``.gz``) or not."""
    if path.suffix == ".xz":
        with lzma.open(path, "rt", newline="") as f:
            return list(csv.DictReader(f))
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
        """The episode log there is: the compressed one of a finished run, or the one
        a run appends to."""
        compressed = self.path / EPISODES
        return compressed if compressed.is_file() else self.path / EPISODE_LOG

    def episode_log(self) -> Path:
        """The file a starting (or resuming) run appends its episodes to; a compressed
        log of an earlier, interrupted finish is removed, so one log is current."""
        (self.path / EPISODES).unlink(missing_ok=True)
        return self.path / EPISODE_LOG

    def finish(self, summary: dict) -> None:
        """End the run: the episode log compressed, then ``summary.json``, written last
        (a run killed in between is unfinished and still has its plain log)."""
        log = self.path / EPISODE_LOG
        write_atomic(self.path / EPISODES, compress(log.read_bytes()))
        write_json(self.summary, summary)
        log.unlink()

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

    def evaluation(self, scenario: str | None = None, path: str | None = None) -> EvalDir:
        """Where ``lkbench eval`` writes: the run directory itself, or ``eval-<name>/``
        for an evaluation on another scenario, ``eval-on-<path>/`` (``eval-<name>-on-
        <path>/``) for one on the other path: neither replaces the run's own."""
        parts = [part for part in (scenario, path and f"on-{path}") if part]
        return EvalDir(self.path / "-".join(["eval", *parts]) if parts else self.path)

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
