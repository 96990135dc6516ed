"""What every run records about where it ran: machine, commit, package versions."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from lkbench.core.source import uncommitted_changes

PACKAGES = (
    "gymnasium",
    "highway-env",
    "numpy",
    "numba",
    "torch",
    "stable-baselines3",
    "eclipse-sumo",
    "libsumo",
)


def git_commit() -> str | None:
    """The commit of the lkbench checkout, with ``-dirty`` if lkbench/ has uncommitted
    changes (its code is not the commit's): the same rule as the reported suites'
    refusal and ``--allow-dirty``'s mark, so results written meanwhile (a suite
    running beside) do not make a record dirty."""
    root = Path(__file__).resolve().parents[2]  # lkbench/run/provenance.py -> the checkout
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=5
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if sha.returncode != 0:
        return None
    return sha.stdout.strip() + ("-dirty" if uncommitted_changes() else "")


def versions() -> dict[str, str | None]:
    """Installed versions; lkbench's is the running code's own, because an editable
    install's metadata keeps the version it was installed at."""
    from lkbench.core.version import __version__

    out: dict[str, str | None] = {"python": platform.python_version(), "lkbench": __version__}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def cpu_model() -> str | None:
    """The processor's name (Linux's /proc/cpuinfo, else what ``platform`` knows): the
    workplace's machines differ in it from one day to the next, and speeds with them,
    so that a record or a benchmark's numbers say which one made them."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and value.strip():
                return value.strip()
    except OSError:
        pass
    return platform.processor() or None


def machine() -> dict[str, object]:
    return {
        "hostname": platform.node(),
        "platform": platform.platform(),
        "processor": platform.machine(),
        "cpu_model": cpu_model(),
        "cpus": os.cpu_count(),
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
    }


def machine_line() -> str:
    """One line naming this machine, for a benchmark's output to begin with."""
    name = cpu_model() or platform.machine()
    return f"machine: {name}, {os.cpu_count()} cpus, {platform.platform()}"


def run_info() -> dict[str, object]:
    """Everything above, plus the command line."""
    return {
        "command": sys.argv,
        "git_commit": git_commit(),
        "versions": versions(),
        "machine": machine(),
    }
