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


def machine() -> dict[str, object]:
    return {
        "hostname": platform.node(),
        "platform": platform.platform(),
        "processor": platform.machine(),
        "cpus": os.cpu_count(),
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
    }


def run_info() -> dict[str, object]:
    """Everything above, plus the command line."""
    return {
        "command": sys.argv,
        "git_commit": git_commit(),
        "versions": versions(),
        "machine": machine(),
    }
