"""Cell records -> leaderboard rows -> ``<suite>.csv`` and ``<suite>.md``.

One row per (scenario, backend, algorithm, termination scheme, reward, hyperparameter
overrides), over the suite's seeds. Columns (fixed; ``COLUMNS`` is their order):

- ``overrides``: the suite's hyperparameter overrides of the row's cells
  (``key=value; ...``), ``-`` for none: a sweep's variants are rows of their own;
- ``protocol``: the benchmark protocol of the row's cells (:data:`PROTOCOLS`);

- ``seeds``, ``converged`` (seeds that reached the learned laps in one training
  episode), ``converged_share``, ``censored`` (seeds that did not);
- ``episodes_iqm`` [``episodes_ci_low``, ``episodes_ci_high``]: training episodes up
  to and including the first that completed the learned laps, as interquartile mean
  with a 95% bootstrap interval over seeds. A seed that never converged counts at
  its budget (the episodes it ran) and is counted in ``censored``: never dropped, so
  a censored IQM is a lower bound;
- ``steps_iqm`` [``steps_ci_low``, ``steps_ci_high``]: the same in env steps (a
  censored seed counts at its step budget, ``budget_steps``);
- ``wall_time_s``: mean wall time of a cell (training and evaluation);
- evaluation (``lkbench eval``'s protocol: fixed seeds, deterministic actions; under
  protocol 2 scheme ``none`` at the end of the budget), IQM over seeds of each cell's
  mean, for cells that trained their whole budget only (blank for a suite with
  ``stop_when_learned``, whose evaluations describe the policy at its stop):
  ``eval_laps``, ``eval_lap_time_s`` (episodes with
  a lap only), ``eval_mean_abs_track_pos``, ``eval_off_track_share``,
  ``eval_collisions_per_km``, ``eval_steer_rate_straight``, ``eval_steer_rate_curve``
  (mean |change of steer| per second);
- lane keeping (docs/lane-keeping-metrics.md), the same way, blank where a cell's
  record predates a metric: ``lane_rms_offset_m``, ``lane_max_offset_m``,
  ``lane_min_edge_distance_m``, ``lane_min_tlc_s``, ``lane_max_lateral_accel``,
  ``lane_max_lateral_jerk``, ``lane_iso_accel_share``, ``lane_iso_jerk_share``,
  ``lane_admissibility``, ``lane_movement_smoothness``.

Reference rows: the scripted drivers (``centerline``, ``scr-simple``) evaluated by the
same protocol on each scenario, scheme ``none`` (they never leave the road, so the
scheme does not matter): the records of the suite's reference cells
(:class:`lkbench.bench.cells.ReferenceCell`), so publishing runs no episode; they have
no convergence columns.
"""

from __future__ import annotations

import csv
import io
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lkbench import scenario as scenario_io
from lkbench.bench.cells import RECORD, Status, is_reference, status
from lkbench.bench.results import (
    EVAL_METRICS,
    Run,
    backend_of,
    contestant,
    evaluation_of,
    run_of,
)
from lkbench.core.jsonio import read_json
from lkbench.report.stats import iqm, stratified_bootstrap_ci
from lkbench.scenario.tracksets import is_track_set
from lkbench.task.lane_metrics import LANE_METRICS

COLUMNS = (
    "scenario", "backend", "algorithm", "termination", "reward", "overrides", "protocol", "seeds",
    "converged",
    "converged_share", "censored", "episodes_iqm", "episodes_ci_low", "episodes_ci_high",
    "steps_iqm", "steps_ci_low", "steps_ci_high", "budget_steps", "wall_time_s",
    *(f"eval_{m}" for m in EVAL_METRICS), *(f"lane_{m}" for m in LANE_METRICS),
)  # fmt: skip
#: The evaluation columns and the record metric each one holds.
EVALUATION_COLUMNS = (
    *((f"eval_{m}", m) for m in EVAL_METRICS),
    *((f"lane_{m}", m) for m in LANE_METRICS),
)


@dataclass
class SuiteResults:
    """The finished cells of one suite's results directory, and where they ran."""

    name: str
    suite: dict[str, Any]
    runs: list[Run]
    cells: int
    """Cells of the suite as last run (finished or not)."""
    provenance: dict[str, list[str]] = field(default_factory=dict)
    references: list[dict[str, Any]] = field(default_factory=list)
    """The finished reference cells' records, in the suite's order."""


#: How a cell's training ended, by its suite's ``stop_when_learned``.
TRAINING = {
    False: "the whole budget",
    True: "until the first learned episode (stop_when_learned): no evaluation columns, "
    "which would describe the policy at that moment, not at the budget's end",
}
#: What each benchmark protocol evaluates (docs/benchmark.md).
PROTOCOLS = {
    1: "1 (each cell evaluated under its training scheme, after its training)",
    2: "2 (every cell evaluated under scheme none on the fixed seeds at the end of its "
    "budget, and at evenly spaced points of it)",
}


def load_suite_results(suite_dir: Path) -> SuiteResults:
    """The finished cells that ``suite.json`` lists (cells of older definitions of the
    suite, left in the directory, are not part of it), and its reference cells."""
    meta = read_json(suite_dir / "suite.json")
    runs: list[Run] = []
    references: list[dict[str, Any]] = []
    provenance: dict[str, set[str]] = defaultdict(set)
    stops: set[bool] = set()
    for cell_id in [*meta["cells"], *meta.get("references", [])]:
        directory = suite_dir / cell_id
        if status(directory) is not Status.FINISHED:
            continue
        record = read_json(directory / RECORD)
        if is_reference(record["cell"]):
            references.append(record)
        else:
            runs.append(run_of(record, directory))
            stops.add(bool(record["cell"].get("stop_when_learned")))
        _add_provenance(provenance, record)
        provenance["protocol"].add(PROTOCOLS[record["cell"].get("protocol", 1)])
    if True in stops:  # said only where it applies: older leaderboards keep their bytes
        provenance["training"] = {TRAINING[stop] for stop in stops}
    return SuiteResults(
        name=suite_dir.name,
        suite=meta["suite"],
        runs=runs,
        cells=len(meta["cells"]),
        provenance={k: sorted(v) for k, v in provenance.items()},
        references=references,
    )


def _add_provenance(provenance: dict[str, set[str]], record: dict[str, Any]) -> None:
    """Where and with what a record was made: commit, machine, package versions."""
    info = record["run"]
    provenance["git commit"].add(str(info["git_commit"]))
    machine = info["machine"]
    # records written before cpu_model was recorded name the architecture only
    processor = machine.get("cpu_model") or machine["processor"]
    provenance["machine"].add(f"{machine['platform']} ({processor}, {machine['cpus']} cpus)")
    for package, version in sorted(info["versions"].items()):
        if package != "lkbench":
            provenance[package].add(str(version))
    # The code that ran is the version the cell's id hashes: the records' own field
    # came from the install's metadata, which an old editable install left at 0.1.0.
    provenance["lkbench"].add(str(record["cell"]["identity"]["lkbench"]))


def _iqm_or_none(values: Iterable[float | None]) -> float | None:
    present = [v for v in values if v is not None]
    return float(iqm(present)) if present else None


def _iqm_of_all(values: list[float | None]) -> float | None:
    """The IQM when every run has the value (a lane metric some records predate must
    not be an IQM over the newer seeds only)."""
    present = [v for v in values if v is not None]
    return float(iqm(present)) if len(present) == len(values) else None


def aggregate(runs: list[Run]) -> list[dict[str, Any]]:
    """One leaderboard row per (scenario, backend, algorithm, scheme, reward, overrides)."""
    groups: dict[tuple, list[Run]] = defaultdict(list)
    for run in runs:
        groups[run.key].append(run)
    rows = []
    for key, group in sorted(groups.items()):
        group.sort(key=lambda r: r.seed)
        converged = sum(r.converged for r in group)
        episodes = stratified_bootstrap_ci([[r.episodes for r in group]])
        steps = stratified_bootstrap_ci([[r.steps for r in group]])
        row: dict[str, Any] = dict(zip(COLUMNS[:6], key, strict=True))
        row.update(
            protocol=max(r.protocol for r in group),
            seeds=len(group),
            converged=converged,
            converged_share=converged / len(group),
            censored=len(group) - converged,
            episodes_iqm=episodes[0],
            episodes_ci_low=episodes[1],
            episodes_ci_high=episodes[2],
            steps_iqm=steps[0],
            steps_ci_low=steps[1],
            steps_ci_high=steps[2],
            budget_steps=max(r.budget for r in group),
            wall_time_s=float(np.mean([r.wall_time_s for r in group])),
        )
        at_budget = all(r.whole_budget for r in group)
        for column, metric in EVALUATION_COLUMNS:
            values = [r.evaluation[metric] for r in group]
            mean = _iqm_or_none if column.startswith("eval_") else _iqm_of_all
            row[column] = mean(values) if at_budget else None
        rows.append(row)
    return rows


def reference_rows(suite: SuiteResults) -> list[dict[str, Any]]:
    """The scripted drivers' rows, from the suite's reference cells' records."""
    return [
        evaluation_row(record, f"{record['cell']['driver']} (scripted)")
        for record in suite.references
    ]


def submitted_rows(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The submitted policies' rows (:mod:`lkbench.bench.submissions`)."""
    return [evaluation_row(record, f"{record['cell']['name']} (submitted)") for record in records]


def submitted_provenance(records: list[dict[str, Any]]) -> dict[str, list[str]]:
    """Where the submissions' records were made, and what each policy is."""
    provenance: dict[str, set[str]] = defaultdict(set)
    for record in records:
        _add_provenance(provenance, record)
        cell = record["cell"]
        who = f", trained by {cell['trained_by']}" if cell.get("trained_by") else ""
        sha = str(cell["policy_sha256"])[:12]
        provenance[f"policy {cell['name']}"].add(
            f"{cell['policy_kind']} {cell['policy']} (sha256 {sha}){who}"
        )
    return {k: sorted(v) for k, v in provenance.items()}


def evaluation_row(record: dict[str, Any], algorithm: str) -> dict[str, Any]:
    """A leaderboard row of a record that holds an evaluation and no training."""
    cell = record["cell"]
    name = cell["scenario"]  # a track set's name as it is
    if not is_track_set(name):
        name = scenario_io.load(name).name
    evaluation = evaluation_of(record)
    row: dict[str, Any] = dict.fromkeys(COLUMNS)
    row.update(
        scenario=name,
        backend=backend_of(cell["scenario"]),
        algorithm=algorithm,
        termination=cell["termination"],
        reward="-",
        overrides="-",
        protocol=cell.get("protocol", 1),
    )
    for column, metric in EVALUATION_COLUMNS:
        row[column] = evaluation[metric]
    return row


def _cell(value: Any) -> str:
    """A value as the CSV writes it: fixed decimals, so files compare byte for byte."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.4f}"
    return str(value)


def to_csv(rows: list[dict[str, Any]]) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([_cell(row[c]) for c in COLUMNS])
    return out.getvalue()


def _fmt(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:,.{digits}f}"


def _interval(row: dict[str, Any], name: str, digits: int = 1) -> str:
    if row[f"{name}_iqm"] is None:
        return "-"
    text = (
        f"{_fmt(row[f'{name}_iqm'], digits)} "
        f"[{_fmt(row[f'{name}_ci_low'], digits)}, {_fmt(row[f'{name}_ci_high'], digits)}]"
    )
    return text + ("*" if row["censored"] else "")


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The headline table: what a person reads first."""
    header = (
        "| scenario | algorithm | termination | reward | converged | episodes to converge "
        "(IQM [95% CI]) | steps to converge | eval laps | lap time (s) | mean \\|trackPos\\| "
        "| off track | collisions/km | steer rate straight / curve (1/s) |"
    )
    lines = [header, "|" + "---|" * 13]
    for r in rows:
        converged = "-" if r["seeds"] is None else f"{r['converged']}/{r['seeds']}"
        off = "-" if r["eval_off_track_share"] is None else f"{r['eval_off_track_share']:.1%}"
        lines.append(
            f"| {r['scenario']} ({r['backend']}) | {contestant(r['algorithm'], r['overrides'])} | "
            f"{r['termination']} | "
            f"{r['reward']} | {converged} | {_interval(r, 'episodes')} | "
            f"{_interval(r, 'steps', 0)} | {_fmt(r['eval_laps'])} | "
            f"{_fmt(r['eval_lap_time_s'])} | {_fmt(r['eval_mean_abs_track_pos'], 3)} | {off} | "
            f"{_fmt(r['eval_collisions_per_km'], 2)} | "
            f"{_fmt(r['eval_steer_rate_straight'], 2)} / {_fmt(r['eval_steer_rate_curve'], 2)} |"
        )
    return "\n".join(lines)


#: The lane-keeping table's columns: header, CSV column, format ("%": a share).
LANE_TABLE = (
    ("RMS offset (m)", "lane_rms_offset_m", ".2f"),
    ("min edge distance (m)", "lane_min_edge_distance_m", ".2f"),
    ("min TLC (s)", "lane_min_tlc_s", ".2f"),
    ("max lateral accel (m/s²)", "lane_max_lateral_accel", ".1f"),
    ("over ISO accel", "lane_iso_accel_share", "%"),
    ("max lateral jerk (m/s³)", "lane_max_lateral_jerk", ".1f"),
    ("over ISO jerk", "lane_iso_jerk_share", "%"),
    ("admissibility", "lane_admissibility", ".3f"),
    ("smoothness (LDLJ)", "lane_movement_smoothness", ".2f"),
)


def lane_rows(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows with any lane-keeping metric (records before them have none)."""
    return [r for r in rows if any(r.get(column) is not None for _, column, _ in LANE_TABLE)]


def lane_keeping_table(rows: list[dict[str, Any]]) -> str | None:
    """The lane-keeping metrics of the rows that have any (None when none has: the
    suite's records predate them)."""
    measured = lane_rows(rows)
    if not measured:
        return None
    header = "| scenario | algorithm | termination | " + " | ".join(h for h, _, _ in LANE_TABLE)
    lines = [header + " |", "|" + "---|" * (3 + len(LANE_TABLE))]
    for r in measured:
        cells = [
            "-" if r[c] is None else f"{r[c]:.1%}" if form == "%" else f"{r[c]:,{form}}"
            for _, c, form in LANE_TABLE
        ]
        lines.append(
            f"| {r['scenario']} ({r['backend']}) | {contestant(r['algorithm'], r['overrides'])} | "
            f"{r['termination']} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines)


def provenance_lines(provenance: dict[str, list[str]]) -> list[str]:
    """A provenance mapping as Markdown list items, in key order."""
    return [f"- {name}: {', '.join(values)}" for name, values in sorted(provenance.items())]
