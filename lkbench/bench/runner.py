"""Run a suite: expand it into cells, run what is not finished, retry failures once.

The results of suite S live in ``<results>/S/``: ``suite.json`` (the suite as run and
its cell ids), a ``.lock`` held while a harness runs (a second one refuses), and one
directory per cell (see :mod:`lkbench.bench.cells`). Finished cells are never run
again; unfinished, interrupted or corrupt ones run from scratch. A cell is identified by
its whole configuration, so one that another suite of the same results directory has
finished is the same experiment: it is copied (:func:`reuse_finished`), not retrained.
"""

from __future__ import annotations

import dataclasses
import fcntl
import os
import shutil
import statistics
import time
from collections import defaultdict
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lkbench.bench.cells import (
    CELL,
    ERROR,
    EVAL,
    LOG,
    PROGRESS,
    RECORD,
    RUN,
    AnyCell,
    Cell,
    ReferenceCell,
    Status,
    read_record,
    status,
)
from lkbench.bench.executors import Executor
from lkbench.bench.suites import Suite
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_json
from lkbench.core.source import source_digest, uncommitted_changes
from lkbench.run.provenance import git_commit

#: A failing cell runs once more before it counts as failed.
ATTEMPTS = 2
POLL_S = 0.25
LOCK = ".lock"


class SuiteLocked(InputError):
    """Another harness is running the same suite into the same results directory."""


class SuiteChanged(InputError):
    """The suite's results hold finished cells that this code and suite do not make."""


class DirtyTree(InputError):
    """A reported suite asked to run from uncommitted changes to lkbench/."""


def check_clean(suite: Suite, allow_dirty: bool) -> bool:
    """Refuse a reported suite from a checkout with uncommitted changes to lkbench/:
    its records would name a commit that is not the code that made them. Whether the
    code has such changes (and the user allowed them: the cells are marked)."""
    changes = uncommitted_changes()
    if changes and suite.reported and not allow_dirty:
        shown = ", ".join(line[3:] for line in changes[:3]) + (", ..." if len(changes) > 3 else "")
        raise DirtyTree(
            f"suite {suite.name} is reported, and lkbench/ has uncommitted changes ({shown}): "
            "commit them, or run with --allow-dirty (its records are marked dirty)"
        )
    return bool(changes)


def check_continuation(directory: Path, ids: set[str], replace: bool) -> None:
    """Refuse to drop finished cells from a suite: when its suite.json lists finished
    cells that today's code and suite file do not make (another commit, another
    setting), going on would publish a suite of two definitions. ``replace`` starts it
    again under this code; the old cells stay on disk (``lkbench results prune``)."""
    meta_path = directory / "suite.json"
    if replace or not meta_path.is_file():
        return
    meta = read_json(meta_path)
    listed = [*meta.get("cells", []), *meta.get("references", [])]
    dropped = [c for c in listed if c not in ids and status(directory / c) is Status.FINISHED]
    if not dropped:
        return
    made_by = meta.get("git_commit")
    how = (
        f"with the code of commit {made_by} (git worktree add DIR {made_by.removesuffix('-dirty')})"
        if made_by
        else "with the code and suite file that made them"
    )
    raise SuiteChanged(
        f"{directory}: {len(dropped)} finished cells of this suite (e.g. {dropped[0]}) are "
        f"not cells of this code and suite file (source {source_digest()}); continue them "
        f"{how}, or start the suite again under this code with --replace"
    )


@dataclass
class CellState:
    """The harness's view of one cell while the suite runs."""

    cell: AnyCell
    directory: Path
    attempts: int = 0
    started: float | None = None
    duration: float | None = None
    error: str | None = None


@dataclass
class BenchState:
    """Everything the progress display shows; updated by :func:`run_cells`."""

    cells: list[CellState]
    workers: int
    done: list[CellState] = field(default_factory=list)
    skipped: int = 0
    failed: list[CellState] = field(default_factory=list)
    running: list[CellState] = field(default_factory=list)
    queue: list[CellState] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def eta_seconds(self) -> float:
        """Seconds left: finished cells' mean duration per algorithm (the suite's
        estimate where none finished yet) over the workers."""
        measured: dict[str, list[float]] = defaultdict(list)
        for cs in self.done:
            if cs.duration is not None:
                measured[cs.cell.algo].append(cs.duration)

        def duration(cs: CellState) -> float:
            runs = measured.get(cs.cell.algo)
            return statistics.fmean(runs) if runs else cs.cell.estimate_seconds()

        now = time.monotonic()
        left = sum(duration(cs) for cs in self.queue)
        left += sum(max(0.0, duration(cs) - (now - (cs.started or now))) for cs in self.running)
        return left / max(1, self.workers)


def suite_directory(results: Path, suite: Suite) -> Path:
    return results / suite.name


@contextmanager
def suite_lock(directory: Path) -> Iterator[None]:
    """Hold ``directory/.lock`` (flock: released by the kernel if the harness dies)."""
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / LOCK
    handle = path.open("a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.seek(0)
        holder = handle.read().strip() or "?"
        handle.close()
        raise SuiteLocked(
            f"{directory}: another lkbench bench (pid {holder}) is running this suite into "
            "this results directory; wait for it to end or stop it"
        ) from None
    handle.seek(0)
    handle.truncate()
    handle.write(str(os.getpid()))
    handle.flush()
    try:
        yield
    finally:
        fcntl.flock(handle, fcntl.LOCK_UN)
        handle.close()


def prepare(
    suite: Suite,
    cells: list[Cell],
    results: Path,
    references: Sequence[ReferenceCell] = (),
    mark_dirty: bool = False,
) -> list[CellState]:
    """Write suite.json and each cell.json; the cells' states (finished or not), the
    reference cells' after the training cells'. ``mark_dirty``: the code has
    uncommitted changes and the user allowed it (each cell.json, hence its record,
    says ``allow_dirty``)."""
    directory = suite_directory(results, suite)
    meta: dict[str, Any] = {
        "suite": dataclasses.asdict(suite),
        "cells": [c.cell_id for c in cells],
        "references": [c.cell_id for c in references],
        "source_sha256": source_digest(),
        "git_commit": git_commit(),
    }
    write_json(directory / "suite.json", meta)
    states = []
    every: list[AnyCell] = [*cells, *references]
    for cell in every:
        cell_dir = directory / cell.cell_id
        cell_dir.mkdir(parents=True, exist_ok=True)
        if not (cell_dir / CELL).is_file():
            marked = {"allow_dirty": True} if mark_dirty else {}
            write_json(cell_dir / CELL, cell.as_dict() | marked)
        states.append(CellState(cell, cell_dir))
    return states


#: What a copied cell leaves behind: its process's leftovers and partial checkpoints.
_NOT_REUSED = shutil.ignore_patterns(LOG, PROGRESS, ERROR, LOCK, "checkpoint*")


def finished_elsewhere(cell_dir: Path, results: Path) -> Path | None:
    """The same cell (same id) finished by another suite under ``results``, if any."""
    return next(
        (
            other
            for other in sorted(results.glob(f"*/{cell_dir.name}"))
            if other != cell_dir and status(other) is Status.FINISHED
        ),
        None,
    )


def reuse_finished(states: list[CellState], results: Path) -> list[str]:
    """Copy into each pending cell the same cell (same id) finished by another suite
    under ``results``; return the sources, ``<suite>/<cell id>``.

    The copy's record is the source's with this suite's ``cell`` and a ``reused_from``
    naming the source; its run information (machine, commit, wall time) stays the
    source's, because that is where and how the experiment ran. The record is written
    last, so an interrupted copy is a pending cell again.
    """
    reused = []
    for cs in states:
        if status(cs.directory) is not Status.PENDING:
            continue
        source = finished_elsewhere(cs.directory, results)
        if source is None:
            continue
        for part in (RUN, EVAL):
            target = cs.directory / part
            if target.exists():
                shutil.rmtree(target)
            if (source / part).is_dir():
                shutil.copytree(source / part, target, ignore=_NOT_REUSED)
        origin = f"{source.parent.name}/{source.name}"
        record = read_record(source) | {"cell": cs.cell.as_dict(), "reused_from": origin}
        write_json(cs.directory / RECORD, record)
        reused.append(origin)
    return reused


def batch_key(cell: AnyCell) -> tuple | None:
    """What fast-path cells share to train in one batch (everything but their seed
    and scheme); None for a cell that runs alone (the reference path, a scripted
    driver)."""
    if not isinstance(cell, Cell) or cell.path != "fast":
        return None
    shared = dataclasses.asdict(cell)
    for own in ("seed", "termination", "identity", "suite"):
        shared.pop(own)
    return tuple(sorted((k, repr(v)) for k, v in shared.items()))


def jobs_of(states: list[CellState]) -> list[list[CellState]]:
    """The processes to start: the batches of fast-path cells that share a key, the
    longest first by their estimates (the last to start is then a short one: the grid
    once ended on one batch of DQN without replay running alone for 30 minutes), then
    every other cell alone, in its order."""
    batches: dict[tuple, list[CellState]] = {}
    alone: list[list[CellState]] = []
    for cs in states:
        key = batch_key(cs.cell)
        if key is None:
            alone.append([cs])
        else:
            batches.setdefault(key, []).append(cs)

    def seconds(job: list[CellState]) -> float:
        return sum(cs.cell.estimate_seconds() for cs in job)

    return sorted(batches.values(), key=seconds, reverse=True) + alone


def run_cells(
    state: BenchState,
    executor: Executor,
    on_change: Callable[[BenchState], None] = lambda s: None,
) -> BenchState:
    """Run every unfinished cell of ``state``; KeyboardInterrupt stops all of them."""
    for cs in state.cells:
        st = status(cs.directory)
        if st is Status.FINISHED:
            state.skipped += 1
            continue
        if st is Status.CORRUPT:
            state.notes.append(f"{cs.directory.name}: record.json is unreadable; running it again")
        state.queue.append(cs)
    # Seed by seed: the first seed of every configuration, then the second...: a suite
    # stopped half-way has every configuration with some seeds, not some with all.
    seeds = sorted({cs.cell.seed for cs in state.queue})
    state.queue.sort(key=lambda cs: seeds.index(cs.cell.seed))
    jobs = jobs_of(state.queue)
    running: dict[tuple[Path, ...], list[CellState]] = {}
    on_change(state)
    try:
        while jobs or running:
            for job, code in executor.poll():
                members = running.pop(job)
                retry = []
                for cs in members:
                    state.running.remove(cs)
                    if _finish(state, cs, code, len(members)):
                        retry.append(cs)
                jobs.extend(jobs_of(retry))
            while jobs and len(running) < executor.slots:
                members = jobs.pop(0)
                for cs in members:
                    cs.attempts += 1
                    cs.started = time.monotonic()
                    state.queue.remove(cs)
                    state.running.append(cs)
                job = tuple(cs.directory for cs in members)
                executor.submit(job)
                running[job] = members
            on_change(state)
            time.sleep(POLL_S)
    finally:
        executor.shutdown()
    return state


def _finish(state: BenchState, cs: CellState, code: int, batch: int = 1) -> bool:
    """File a cell whose process ended: done, failed for good, or to run again
    (True). A cell of a batch of n counts 1/n of the batch's time."""
    cs.duration = (time.monotonic() - (cs.started or time.monotonic())) / batch
    if code == 0 and status(cs.directory) is Status.FINISHED:
        (cs.directory / ERROR).unlink(missing_ok=True)
        state.done.append(cs)
        return False
    cs.error = _error_tail(cs.directory / LOG)
    write_json(
        cs.directory / ERROR,
        {"cell_id": cs.cell.cell_id, "attempt": cs.attempts, "exit_code": code, "log": cs.error},
    )
    (cs.directory / PROGRESS).unlink(missing_ok=True)
    if cs.attempts < ATTEMPTS:
        state.notes.append(f"{cs.cell.label}: failed (exit {code}); retrying once")
        state.queue.append(cs)
        return True
    state.failed.append(cs)
    state.notes.append(f"{cs.cell.label}: failed twice; see {cs.directory / ERROR}")
    return False


def _error_tail(log: Path, lines: int = 40) -> str:
    """The end of a cell's log: its traceback, when Python printed one."""
    try:
        text = log.read_text(errors="replace")
    except OSError:
        return ""
    return "\n".join(text.splitlines()[-lines:])


def progress_of(cs: CellState) -> dict[str, Any]:
    """What a running cell last reported (episode, steps, best laps), or {}."""
    try:
        return read_json(cs.directory / PROGRESS)
    except (OSError, ValueError):
        return {}
