"""Bundled names and files: the one rule by which every command finds its input.

A scenario or a suite is given either as the name of one that ships with lkbench
(``racetrack``, ``standard``) or as a file path. A name with the file suffix, or one
that exists on disk, is a path; anything else is looked up among the bundled files.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path

from lkbench.core.errors import InputError, Problem, ProblemsError


def bundled_names(directories: Sequence[Path], suffix: str) -> list[str]:
    """The stems of the ``*suffix`` files in ``directories``, sorted."""
    return sorted({p.stem for d in directories for p in d.glob(f"*{suffix}")})


def cache_root() -> Path:
    """Where lkbench keeps what it builds and can build again (SUMO networks,
    generated tracks): $LKBENCH_CACHE, or ~/.cache/lkbench. Never edited by hand."""
    return Path(os.environ.get("LKBENCH_CACHE") or Path.home() / ".cache" / "lkbench")


def resolve_input(
    name_or_path: str | Path,
    directories: Sequence[Path],
    suffixes: tuple[str, ...],
    what: str,
    error: Callable[[list[Problem]], ProblemsError],
) -> Path:
    """``name_or_path`` as a file: itself when it is a path, else the bundled
    ``<name><suffixes[0]>`` found first in ``directories``; ``error`` (a ProblemsError
    class) when neither exists, listing the bundled names."""
    path = Path(name_or_path)
    if path.suffix in suffixes or path.exists():
        if not path.is_file():
            raise error([Problem(str(path), 0, f"no such {what} file")])
        return path
    for directory in directories:
        candidate = directory / f"{name_or_path}{suffixes[0]}"
        if candidate.is_file():
            return candidate
    names = ", ".join(bundled_names(directories, suffixes[0]))
    raise error(
        [Problem(str(name_or_path), 0, f"not a {what} file nor a bundled {what} ({names})")]
    )


def check_creatable(path: Path) -> None:
    """Check, creating nothing, that ``path`` could be made: its nearest existing
    ancestor is a writable directory (a run directory is made only once the inputs
    are known to be good, so a mistake leaves nothing behind)."""
    ancestor = path
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(f"{path}: cannot write there ({ancestor} is not a directory)")
    if not os.access(ancestor, os.W_OK):
        raise InputError(f"{path}: cannot write there ({ancestor} is not writable)")


def ensure_writable(path: Path) -> None:
    """Create a file's folder (as a user expects of -o a/b.png) and check that it can
    be written, before any work: a place that cannot is an InputError."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"{path}: cannot write there ({err.strerror})") from None
    if not os.access(path.parent, os.W_OK) or (path.exists() and path.is_dir()):
        raise InputError(f"{path}: cannot write there")
