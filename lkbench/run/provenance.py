"""What every run records about where it ran: machine, commit, package versions."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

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
    """The commit of the lkbench checkout, with ``-dirty`` if it has changes."""
    root = Path(__file__).resolve().parents[2]  # lkbench/run/provenance.py -> the checkout
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=5
        )
        if sha.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=root,
            capture_output=True,
            text=True,
            timeout=5,
        )
        return sha.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return None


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
