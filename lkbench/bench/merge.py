"""``lkbench results merge``: cells finished on another machine or cluster, brought
into a results directory after each record is verified, refusing every conflict.

Every record of the other directory is checked first (``lkbench results verify``'s
checks); a problem anywhere refuses the whole merge. Then, suite by suite:

- a suite the target lacks is copied (its suite.json and its finished cells);
- a suite the target has must be the same definition with the same cells (the same
  code: a cell id hashes lkbench's source); otherwise the two are different
  experiments and the merge is refused;
- a finished cell the target also has finished must have the same results (its
  summary and evaluation; wall times and machines may differ), or it is a conflict;
  an unfinished cell of the target is replaced by the finished one;
- submissions (``submitted/``) are merged as cells, their lists united.

Nothing is written unless everything merges; each cell is copied into a temporary
directory and renamed into place, so a kill leaves every cell whole or absent (and
running the merge again finishes it).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lkbench.bench.cells import RECORD
from lkbench.bench.submissions import SUBMITTED
from lkbench.bench.verify import SUITE_FILE, running, verify_results
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_json

#: The lists of a suite.json that name cells.
LISTS = ("cells", "references", "submissions")


@dataclass
class MergePlan:
    """What a merge copies, what it skips and why it may not happen."""

    copies: list[tuple[Path, Path]] = field(default_factory=list)
    """(finished cell of the other directory, where it goes)."""
    suites: list[tuple[Path, dict[str, Any]]] = field(default_factory=list)
    """suite.json files to write (new suites, united submission lists)."""
    already: int = 0
    """Cells the target has finished with the same results."""
    conflicts: list[str] = field(default_factory=list)


def plan_merge(other: Path, results: Path) -> MergePlan:
    """What merging ``other`` into ``results`` would do (nothing is written)."""
    found = verify_results(other)  # InputError when it is not a directory
    if found.problems:
        raise InputError(
            f"{other}: {len(found.problems)} records fail verification, e.g. "
            f"{found.problems[0]}; nothing merged (lkbench results verify {other})"
        )
    plan = MergePlan()
    for meta_path in sorted(other.glob(f"*/{SUITE_FILE}")):
        _plan_suite(meta_path.parent, results / meta_path.parent.name, plan)
    return plan


def _plan_suite(source: Path, target: Path, plan: MergePlan) -> None:
    meta = read_json(source / SUITE_FILE)
    listed = [c for key in LISTS for c in meta.get(key, [])]
    if (target / SUITE_FILE).is_file():
        mine = read_json(target / SUITE_FILE)
        if source.name == SUBMITTED:
            united = list(dict.fromkeys([*mine.get("submissions", []), *listed]))
            if united != mine.get("submissions", []):
                plan.suites.append((target / SUITE_FILE, mine | {"submissions": united}))
        elif {k: mine.get(k) for k in ("suite", *LISTS)} != {
            k: meta.get(k) for k in ("suite", *LISTS)
        }:
            plan.conflicts.append(
                f"{source.name}: the two directories ran different definitions or code of "
                "the suite (their suite.json files list other cells); merge into another "
                "results directory"
            )
            return
        if running(target):
            plan.conflicts.append(f"{source.name}: its harness is running in {target}")
            return
    else:
        plan.suites.append((target / SUITE_FILE, meta))
    for cell_id in listed:
        record = source / cell_id / RECORD
        if not record.is_file():
            continue  # unfinished there: nothing to bring
        mine_record = target / cell_id / RECORD
        if not mine_record.is_file():
            plan.copies.append((source / cell_id, target / cell_id))
        elif _results(read_json(mine_record)) == _results(read_json(record)):
            plan.already += 1
        else:
            plan.conflicts.append(
                f"{source.name}/{cell_id}: finished in both directories with different results"
            )


def _results(record: dict[str, Any]) -> tuple[Any, ...]:
    """What must agree between two records of one cell (not wall times, not machines)."""
    summary = {k: v for k, v in (record.get("summary") or {}).items() if "wall" not in k}
    summary.pop("steps_per_s", None)
    return summary, record["eval"]


def merge(other: Path, results: Path) -> MergePlan:
    """Merge ``other`` into ``results`` (see the module docstring); the plan carried
    out. InputError, and nothing written, on any conflict."""
    plan = plan_merge(other, results)
    if plan.conflicts:
        more = f" (and {len(plan.conflicts) - 1} more)" if len(plan.conflicts) > 1 else ""
        raise InputError(f"{plan.conflicts[0]}{more}; nothing merged")
    for source, target in plan.copies:
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = target.with_name(f"{target.name}.merging")
        shutil.rmtree(staging, ignore_errors=True)
        shutil.copytree(source, staging)
        shutil.rmtree(target, ignore_errors=True)  # an unfinished cell of the target
        staging.rename(target)
    for path, meta in plan.suites:
        write_json(path, meta)
    return plan
