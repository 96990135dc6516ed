"""``run_suite``: what ``lkbench bench`` does, as one library call.

Hold the suite's lock, write suite.json and the cells' configurations, copy the cells
another suite of the same results directory has finished, start the executor and run
every unfinished cell; on Ctrl-C, stop the cells and say how many are kept. The grid
of ``--dry-run`` and the suite catalogue of ``lkbench suites`` are here too, as rows.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from lkbench.bench.cells import ERROR, AnyCell, Cell, Status, expand, reference_cells, status
from lkbench.bench.executors import make_executor
from lkbench.bench.results import Run, finished_runs
from lkbench.bench.runner import (
    BenchState,
    check_clean,
    check_continuation,
    finished_elsewhere,
    prepare,
    reuse_finished,
    run_cells,
    suite_directory,
    suite_lock,
)
from lkbench.bench.suites import Suite, bundled_suites, load_suite


class SuiteInterrupted(Exception):
    """Ctrl-C stopped the suite; ``state`` says what is finished and kept."""

    def __init__(self, state: BenchState) -> None:
        self.state = state
        super().__init__("interrupted")


@dataclass(frozen=True)
class Reused:
    """The finished cells of other suites copied into this one, and those suites."""

    count: int
    suites: list[str]


@dataclass
class SuiteRun:
    """A suite that ran to its end (some cells may have failed)."""

    suite: Suite
    cells: list[Cell]
    directory: Path
    state: BenchState
    reused: list[str]
    """``<suite>/<cell id>`` of the finished cells copied instead of run."""

    def runs(self) -> list[Run]:
        """The finished training cells' runs (reference cells are the leaderboard's)."""
        return finished_runs([cs.directory for cs in self.state.cells])

    def failures(self) -> list[str]:
        """One line per cell that failed twice, naming its error file."""
        return [f"failed: {cs.cell.label}: see {cs.directory / ERROR}" for cs in self.state.failed]


def run_suite(
    suite: Suite,
    results: Path,
    executor: str = "local",
    workers: int | None = None,
    ray_address: str | None = None,
    on_start: Callable[[BenchState, Reused], None] = lambda state, reused: None,
    on_change: Callable[[BenchState], None] = lambda state: None,
    allow_dirty: bool = False,
    replace: bool = False,
) -> SuiteRun:
    """Run every unfinished cell of ``suite`` into ``results/<suite>/``.

    ``on_start`` hears the state and what was copied before any cell runs,
    ``on_change`` every change while they run (the live display). Raises
    :class:`SuiteInterrupted` on Ctrl-C (the finished cells are kept), and
    :class:`lkbench.bench.runner.SuiteLocked` when another harness runs the suite."""
    dirty = check_clean(suite, allow_dirty)
    if executor == "local" and suite.device != "cpu":
        from lkbench.fast.learners import torch_device

        torch_device(suite.device)  # here, before any cell starts (a Ray node checks its own)
    cells = expand(suite)
    references = reference_cells(suite)
    directory = suite_directory(results, suite)
    with suite_lock(directory):
        ids = {c.cell_id for c in cells} | {c.cell_id for c in references}
        check_continuation(directory, ids, replace)
        states = prepare(suite, cells, results, references, mark_dirty=dirty and allow_dirty)
        reused = reuse_finished(states, results)
        runner = make_executor(executor, workers, ray_address)
        state = BenchState(states, runner.slots)
        on_start(state, Reused(len(reused), sorted({o.split("/")[0] for o in reused})))
        try:
            run_cells(state, runner, on_change)
        except KeyboardInterrupt:
            raise SuiteInterrupted(state) from None
    return SuiteRun(suite, cells, directory, state, reused)


def finished_suite_runs(suite: Suite, results: Path) -> list[Run]:
    """The runs of the suite's cells that are finished in ``results`` (``--dry-run
    --markdown``: the table so far, without running the others)."""
    directory = suite_directory(results, suite)
    return finished_runs([directory / cell.cell_id for cell in expand(suite)])


@dataclass(frozen=True)
class GridRow:
    """One cell of ``--dry-run``'s grid: its label, budget, estimate and state."""

    label: str
    steps: int
    estimate_s: float
    state: str
    todo_s: float
    """Seconds it adds to the time left: its estimate unless finished (here or elsewhere)."""


def grid(suite: Suite, results: Path) -> tuple[Path, list[GridRow]]:
    """The suite's cells and where each stands, for ``--dry-run``."""
    directory = suite_directory(results, suite)
    rows = []
    every: list[AnyCell] = [*expand(suite), *reference_cells(suite)]
    for cell in every:
        cell_dir = directory / cell.cell_id
        state = status(cell_dir).value
        todo = 0.0
        if state != Status.FINISHED.value:
            source = finished_elsewhere(cell_dir, directory.parent)
            if source is None:
                todo = cell.estimate_seconds()
            else:
                state = f"finished in {source.parent.name} (copied)"
        rows.append(GridRow(cell.label, cell.steps, cell.estimate_seconds(), state, todo))
    return directory, rows


@dataclass(frozen=True)
class SuiteEntry:
    """One suite of ``lkbench suites``."""

    name: str
    cells: int
    estimate_s: float
    suite: Suite


def catalogue(workers: int | None = None, include_experiments: bool = False) -> list[SuiteEntry]:
    """Every bundled suite (and, with ``include_experiments``, the tuning suites of
    ``experiments/``) with its cell count and estimated time on ``workers``."""
    workers = workers or os.cpu_count() or 1
    entries = []
    for name in bundled_suites(include_experiments):
        suite = load_suite(name)
        cells = expand(suite)
        every: list[AnyCell] = [*cells, *reference_cells(suite)]
        estimate = sum(c.estimate_seconds() for c in every) / workers
        entries.append(SuiteEntry(name, len(cells), estimate, suite))
    return entries
