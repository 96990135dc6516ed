"""Writing records so that no reader ever sees half a file, and JSON that any parser reads.

Every record lkbench writes goes through here: a temporary file in the same folder,
flushed and fsynced, then renamed over the target (atomic on POSIX). A process
killed mid-write leaves the old file or none, never a truncated one. JSON is strict:
NaN and infinity become ``null`` (JavaScript's ``JSON.parse`` and ``jq`` reject them).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from lkbench.core.errors import InputError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename. The file gets
    the mode a plain ``open`` would give it (0644 under umask 022), not the temporary
    file's 0600: records are shared (a Ray cluster's storage, a served page)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def strict(value: Any) -> Any:
    """``value`` with numpy scalars made plain and non-finite floats made None."""
    if isinstance(value, dict):
        return {str(k): strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict(v) for v in value]
    if isinstance(value, np.ndarray):
        return strict(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dumps(value: Any) -> str:
    """Strict, indented, key-ordered JSON (the same value gives the same bytes)."""
    return json.dumps(strict(value), indent=2, sort_keys=True, allow_nan=False) + "\n"


def write_json(path: Path, value: Any) -> None:
    """Write ``value`` as strict JSON, atomically."""
    write_atomic(path, dumps(value).encode())


def read_json(path: Path) -> Any:
    """Read a JSON record; NaN or infinity in it is an error (ValueError)."""

    def reject(constant: str) -> None:
        raise InputError(f"{path}: {constant} is not JSON")

    return json.loads(Path(path).read_text(), parse_constant=reject)
