"""Where cells run: local processes, or Ray tasks on a local instance or a cluster.

Either way a job is one process, ``python -m lkbench.bench.worker CELL_DIR...``, with
one torch thread: one cell on the reference path, a batch of cells trained together
on the fast path (its output goes to the first cell's log); an executor only starts
jobs and reports their exit codes. A cell
process dies with the process that started it (Linux's parent-death signal), so a
harness killed with ``kill -9`` leaves no orphan writing into a cell directory that
the next ``lkbench bench`` runs again.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Protocol

from lkbench.agents import ONE_THREAD
from lkbench.bench.cells import LOG
from lkbench.core.errors import InputError

_PR_SET_PDEATHSIG = 1


#: A job: the cell directories one process runs (one, or a fast-path batch).
Job = tuple[Path, ...]


class Executor(Protocol):
    """Starts job processes and reports the ones that ended."""

    slots: int
    """How many jobs may run at once."""

    def submit(self, job: Job) -> None: ...

    def poll(self) -> list[tuple[Job, int]]:
        """Jobs that ended since the last call, with their exit codes."""

    def shutdown(self) -> None:
        """Stop every running job now (their cells are rerun next time)."""


def worker_command(job: Job) -> list[str]:
    return [sys.executable, "-m", "lkbench.bench.worker", *map(str, job)]


def worker_environment() -> dict[str, str]:
    return os.environ | ONE_THREAD


def _die_with_parent(parent: int) -> None:
    """In the child, before exec: get SIGKILL when the parent dies."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except OSError:  # not Linux: orphans are possible, and harmless but for wasted work
        return
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)


def start_cell_process(job: Job) -> subprocess.Popen:
    """Start a job's process in its own session (a terminal's Ctrl-C reaches only
    the harness, which then stops the cells), its output appended to the first
    cell's worker.log."""
    parent = os.getpid()
    with (job[0] / LOG).open("ab") as log:
        return subprocess.Popen(
            worker_command(job),
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            env=worker_environment(),
            start_new_session=True,
            preexec_fn=lambda: _die_with_parent(parent),
        )


class LocalExecutor:
    """Cells as child processes of the harness, ``slots`` at a time."""

    def __init__(self, workers: int) -> None:
        self.slots = workers
        self._running: dict[Job, subprocess.Popen] = {}

    def submit(self, job: Job) -> None:
        self._running[job] = start_cell_process(job)

    def poll(self) -> list[tuple[Job, int]]:
        ended = [(j, p.returncode) for j, p in self._running.items() if p.poll() is not None]
        for job, _ in ended:
            del self._running[job]
        return ended

    def shutdown(self) -> None:
        for process in self._running.values():
            process.kill()
        for process in self._running.values():
            process.wait()
        self._running.clear()


def run_cell_process(job: list[str]) -> int:
    """A Ray task: one job's process on whichever node Ray chose; its exit code."""
    process = start_cell_process(tuple(Path(d) for d in job))
    try:
        return process.wait()
    finally:
        if process.poll() is None:
            process.kill()


class RayExecutor:
    """Cells as Ray tasks (one CPU each), each running the cell's process.

    Results go to the same results directory, so on a cluster it must be shared
    storage. Ray retries a task whose worker died (``max_retries``); a cell that
    failed is retried by the harness like any other.
    """

    def __init__(self, workers: int | None, address: str | None) -> None:
        try:
            import ray
        except ImportError:
            raise InputError("the Ray executor needs Ray: pip install 'lkbench[ray]'") from None
        self._ray = ray
        ray.init(
            address=address,
            num_cpus=workers if address is None else None,
            include_dashboard=False,
            log_to_driver=False,
            ignore_reinit_error=True,
            configure_logging=False,
        )
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.slots = min(workers, cpus) if workers else cpus
        self._task = ray.remote(num_cpus=1, max_retries=3)(run_cell_process)
        self._refs: dict[object, Job] = {}

    def submit(self, job: Job) -> None:
        self._refs[self._task.remote([str(d) for d in job])] = job

    def poll(self) -> list[tuple[Job, int]]:
        if not self._refs:
            return []
        ready, _ = self._ray.wait(list(self._refs), num_returns=len(self._refs), timeout=0)
        ended = []
        for ref in ready:
            job = self._refs.pop(ref)
            try:
                code = int(self._ray.get(ref))
            except Exception:  # the task itself was lost beyond Ray's retries
                code = -1
            ended.append((job, code))
        return ended

    def shutdown(self) -> None:
        for ref in self._refs:
            self._ray.cancel(ref, force=True)
        self._refs.clear()
        self._ray.shutdown()


def make_executor(name: str, workers: int | None, address: str | None) -> Executor:
    if name == "local":
        if address:
            raise InputError("--ray-address goes with --executor ray")
        return LocalExecutor(workers or os.cpu_count() or 1)
    if name == "ray":
        return RayExecutor(workers, address)
    raise InputError(f"unknown executor {name!r}; choose one of local, ray")
