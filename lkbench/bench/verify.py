"""``lkbench results verify`` and ``prune``: a results directory checked against its
own suites, record by record, and cleared of what no suite lists.

A record is checked for what a reviewer would recompute: its id is the digest of the
identity it carries (an edited configuration shows), its configuration agrees with
that identity and its summary with the configuration, it is strict JSON with every
field a leaderboard reads, and it says where it ran (commit, versions, machine). A
record of protocol 2 made from a tree with uncommitted changes fails unless its cell
says ``allow_dirty`` (the harness ran with ``--allow-dirty``); records of protocol 1,
made before records were tied to their code, are reported but pass.

Orphans are the directories no suite lists (cells of older definitions of a suite)
and the listed cells with no record (pending: they run again when their suite runs).
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from lkbench.bench.cells import RECORD, identity_digest, is_evaluation_only
from lkbench.bench.runner import LOCK
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json

SUITE_FILE = "suite.json"
#: What every record holds, and what a training cell's record adds.
RECORD_KEYS = ("cell_id", "cell", "eval", "wall_time_s", "run")
TRAINING_KEYS = ("summary",)
RUN_KEYS = ("git_commit", "versions", "machine")
#: Fields of a training cell's configuration that its summary repeats.
SUMMARY_FIELDS = ("algo", "termination", "seed", "steps")


@dataclass
class Verification:
    """What ``verify`` found: problems fail it, notes do not, orphans can be pruned."""

    checked: int = 0
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    orphans: list[Path] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems and not self.orphans

    def lines(self) -> list[str]:
        """What ``lkbench results verify`` prints: each problem, then each orphan."""
        return [*self.problems, *(f"orphan: {orphan}" for orphan in self.orphans)]


def verify_results(results: Path) -> Verification:
    """Check every suite directory under ``results`` (see the module docstring)."""
    if not results.is_dir():
        raise InputError(f"{results}: no such results directory")
    found = Verification()
    for directory in sorted(p for p in results.iterdir() if p.is_dir()):
        meta_path = directory / SUITE_FILE
        if not meta_path.is_file():
            found.orphans.append(directory)
            continue
        try:
            meta = read_json(meta_path)
        except (ValueError, OSError) as err:
            found.problems.append(f"{meta_path}: not a suite.json ({err})")
            continue
        listed = [c for k in ("cells", "references", "submissions") for c in meta.get(k, [])]
        for cell_dir in sorted(p for p in directory.iterdir() if p.is_dir()):
            if cell_dir.name not in listed or not (cell_dir / RECORD).is_file():
                found.orphans.append(cell_dir)
        for cell_id in listed:
            if (directory / cell_id / RECORD).is_file():
                found.checked += 1
                _check_record(directory / cell_id, found)
    return found


def _check_record(cell_dir: Path, found: Verification) -> None:
    path = cell_dir / RECORD
    try:
        record = read_json(path)
    except (ValueError, OSError) as err:
        found.problems.append(f"{path}: not strict JSON ({err})")
        return
    missing = [k for k in RECORD_KEYS if k not in record]
    cell = record.get("cell", {})
    if not is_evaluation_only(cell):
        missing += [k for k in TRAINING_KEYS if k not in record]
    if missing:
        found.problems.append(f"{path}: incomplete, no {', '.join(missing)}")
        return
    for problem in [*schema_problems(record), *_identity_problems(cell_dir.name, record)]:
        found.problems.append(f"{path}: {problem}")
    _check_provenance(path, record, found)


@cache
def _record_validator() -> Any:
    """The validator of lkbench/schemas/record.schema.json (read once)."""
    import jsonschema

    schema = json.loads((resources.files("lkbench.schemas") / "record.schema.json").read_text())
    return jsonschema.Draft202012Validator(schema)


def schema_problems(record: dict[str, Any]) -> list[str]:
    """Where a record departs from the record schema (docs/record-format.md): one line
    per problem, naming the JSON path."""
    return [
        f"{error.json_path}: {error.message[:200]}"
        for error in sorted(_record_validator().iter_errors(record), key=lambda e: e.json_path)
    ]


def _identity_problems(cell_id: str, record: dict[str, Any]) -> list[str]:
    cell = record["cell"]
    identity = cell.get("identity", {})
    problems = []
    if record["cell_id"] != cell_id or cell.get("cell_id") != cell_id:
        problems.append(f"its cell_id is not its directory's ({cell_id})")
    if not cell_id.endswith(identity_digest(identity)):
        problems.append("its id is not the digest of its identity (an edited identity)")
    for key, value in identity.items():
        if key in cell and key != "scenario" and cell[key] != value:
            problems.append(f"cell.{key} is {cell[key]!r}, its identity says {value!r}")
    summary = record.get("summary")
    if summary is not None:
        for key in SUMMARY_FIELDS:
            if summary.get(key) != cell.get(key):
                problems.append(
                    f"summary.{key} is {summary.get(key)!r}, the cell's {cell.get(key)!r}"
                )
    return problems


def _check_provenance(path: Path, record: dict[str, Any], found: Verification) -> None:
    run = record["run"]
    missing = [k for k in RUN_KEYS if not run.get(k)]
    if missing:
        found.problems.append(f"{path}: no provenance ({', '.join(missing)})")
        return
    commit = str(run["git_commit"])
    if not commit.endswith("-dirty"):
        return
    cell = record["cell"]
    if cell.get("protocol", 1) >= 2 and not cell.get("allow_dirty"):
        found.problems.append(
            f"{path}: made from uncommitted changes ({commit}) and not marked allow_dirty"
        )
    else:
        found.notes.append(f"{path}: made from uncommitted changes ({commit})")


def prune(results: Path, orphans: list[Path]) -> list[Path]:
    """Delete the orphans, except those of a suite whose harness is running now."""
    removed = []
    for orphan in orphans:
        suite_dir = orphan.parent if (orphan.parent / SUITE_FILE).is_file() else orphan
        if running(suite_dir):
            continue
        if orphan.resolve().parent not in (results.resolve(), suite_dir.resolve()):
            raise InputError(f"{orphan}: not inside {results}; refusing to delete it")
        shutil.rmtree(orphan)
        removed.append(orphan)
    return removed


def running(suite_dir: Path) -> bool:
    """Whether a harness holds the suite's lock (its pending cells are running)."""
    import fcntl

    lock = suite_dir / LOCK
    if not lock.is_file():
        return False
    with lock.open("a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(handle, fcntl.LOCK_UN)
    return False
