"""The digest of lkbench's own source, and whether its checkout has uncommitted changes.

A cell's identity hashes the code that makes it (protocol 2): two cells of one suite
made by different code have different ids, so a code change between them cannot hide.
The digest covers the package's Python files and its hyperparameter tables, by their
paths inside the package, so an editable checkout and a wheel of the same commit agree.
Suite files (``lkbench/suites/``) are data, not code: a cell hashes what it takes from
its suite, and adding a suite must not change every other suite's cells.
"""

from __future__ import annotations

import hashlib
import subprocess
from functools import cache
from pathlib import Path

#: The package's root directory (``lkbench/``).
PACKAGE_ROOT = Path(__file__).resolve().parents[1]
#: The patterns of the files the digest covers.
SOURCE_PATTERNS = ("**/*.py", "hyperparams/*.yml")


def source_files(root: Path = PACKAGE_ROOT) -> list[Path]:
    """The files of the digest, in a stable order (paths relative to ``root``)."""
    found = {p for pattern in SOURCE_PATTERNS for p in root.glob(pattern)}
    return sorted(p.relative_to(root) for p in found if "__pycache__" not in p.parts)


@cache
def source_digest(root: Path = PACKAGE_ROOT) -> str:
    """The first 12 hex digits of the SHA-256 over each source file's path and bytes."""
    digest = hashlib.sha256()
    for relative in source_files(root):
        digest.update(relative.as_posix().encode() + b"\0")
        digest.update((root / relative).read_bytes() + b"\0")
    return digest.hexdigest()[:12]


def uncommitted_changes(root: Path = PACKAGE_ROOT) -> list[str]:
    """The files under ``lkbench/`` that differ from the checkout's commit (git's
    porcelain lines); empty when clean, or when the package is not in a git checkout
    (an installed wheel has no tree to be dirty)."""
    try:
        done = subprocess.run(
            ["git", "status", "--porcelain", "--", "."],
            cwd=root,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return []
    if done.returncode != 0:
        return []
    return [line for line in done.stdout.splitlines() if line.strip()]
