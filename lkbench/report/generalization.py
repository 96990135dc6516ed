"""The generalization leaderboard: how far each agent transfers to tracks it never saw.

From the records only (publishing never simulates): a cell with held-out tracks holds
its policy's row on each of its scored training tracks and of the held-out tracks
(:func:`lkbench.bench.worker.scored_on_tracks`), its suite's reference cells the
centerline driver's on the same tracks and episodes. A track's score is the policy's
distance on the road over the reference driver's (:func:`lkbench.run.generalization.
scores`), a cell's score on a set the mean over its tracks, and its **generalisation
gap** its training-track score less its held-out score. Per agent, training set and
scheme: IQM over seeds with a 95% stratified bootstrap interval (one task: the seeds),
and the scripted SimpleDriver's held-out score as a reference row (it learns nothing,
so its gap is what the tracks alone make).
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import numpy as np

from lkbench.bench.results import Run
from lkbench.report.stats import stratified_bootstrap_ci
from lkbench.run.generalization import REFERENCE_DRIVER, scores
from lkbench.scenario.tracksets import track_set

#: The scripted driver shown beside the agents (it plans on each track: no training).
SCRIPTED_ROW = "scr-simple"
#: The table's score columns: (heading, the row's key); ``test_grip`` is shown where
#: the cells were also scored under a held-out grip band.
SCORE_COLUMNS = (
    ("score on its training tracks", "train"),
    ("score on held-out tracks", "test"),
    ("gap (training - held-out)", "gap"),
    ("held-out tracks at a held-out grip", "test_grip"),
)
#: The parts of a record's ``generalization`` scored against the reference driver's
#: rows of the same tracks (``test_grip``: the held-out tracks at the nominal grip:
#: the score says what the lower grip costs against the reference on a dry road).
PARTS = ("train", "test", "test_grip")


def driver_rows_by_set(references: list[dict[str, Any]], driver: str) -> dict[str, list[dict]]:
    """A driver's rows by track set, from the reference records that drove sets."""
    return {
        record["cell"]["scenario"]: record["tracks"]
        for record in references
        if record["cell"]["driver"] == driver and "tracks" in record
    }


def cell_scores(run: Run, reference: dict[str, list[dict]]) -> dict[str, float] | None:
    """A cell's mean score on its scored training tracks and on the held-out ones, and
    the gap; None when the reference driver's rows of either set are not recorded."""
    if run.generalization is None:
        return None
    means = {}
    for part in PARTS:
        scored = run.generalization.get(part)
        if scored is None:
            continue
        rows = reference.get(scored["tracks"])
        if rows is None:
            return None
        means[part] = float(np.mean(scores(scored["rows"], rows)))
    return means | {"gap": means["train"] - means["test"]}


def generalization_rows(runs: list[Run], references: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """A row per agent, training set and scheme (IQM [low, high] of each score column
    over seeds), then the scripted driver's row per held-out set; empty when no run has
    held-out tracks."""
    reference = driver_rows_by_set(references, REFERENCE_DRIVER)
    groups: dict[tuple[str, str, str], list[dict[str, float]]] = defaultdict(list)
    test_sets: set[str] = set()
    for run in runs:
        if run.generalization is not None:
            test_sets.add(run.generalization["test"]["tracks"])
        scored = cell_scores(run, reference)
        if scored is not None:
            groups[(run.contestant, run.scenario, run.termination)].append(scored)
    rows = []
    for (agent, scenario, termination), cells in sorted(
        groups.items(), key=lambda item: (item[0][0], len(track_set(item[0][1])), item[0][2])
    ):
        row: dict[str, Any] = {
            "agent": agent, "training_tracks": len(track_set(scenario)), "scenario": scenario,
            "termination": termination, "seeds": len(cells),
        }  # fmt: skip
        for _, key in SCORE_COLUMNS:
            values = [c[key] for c in cells if key in c]
            row[key] = stratified_bootstrap_ci([values]) if len(values) == len(cells) else None
        rows.append(row)
    scripted = driver_rows_by_set(references, SCRIPTED_ROW)
    for test in sorted(test_sets):
        if test in scripted and test in reference:
            value = float(np.mean(scores(scripted[test], reference[test])))
            rows.append(
                {
                    "agent": f"{SCRIPTED_ROW} (scripted)", "training_tracks": 0,
                    "scenario": "-", "termination": "-", "seeds": 1,
                    "train": None, "test": (value, value, value), "gap": None,
                    "test_grip": None,
                }
            )  # fmt: skip
    return rows


def shown_columns(rows: list[dict[str, Any]]) -> list[tuple[str, str]]:
    """The score columns some row has (the held-out grip's only where it was scored)."""
    return [(h, k) for h, k in SCORE_COLUMNS if any(r[k] is not None for r in rows)]


def generalization_table(rows: list[dict[str, Any]]) -> str:
    """The rows as a Markdown table (the held-out grip's column where a row has it)."""
    columns = shown_columns(rows)
    header = "| agent | training tracks | scheme | seeds | " + " | ".join(h for h, _ in columns)
    lines = [header + " |", "|" + "---|" * (4 + len(columns))]
    for r in rows:
        cells = [interval_text(r[key]) for _, key in columns]
        tracks = r["training_tracks"] or "-"
        lines.append(
            f"| {r['agent']} | {tracks} | {r['termination']} | {r['seeds']} | "
            + " | ".join(cells)
            + " |"
        )
    return "\n".join(lines)


def interval_text(value: tuple[float, float, float] | None) -> str:
    """``point [low, high]``, the point alone for an exact value, ``-`` for none."""
    if value is None:
        return "-"
    point, low, high = (_two_decimals(v) for v in value)
    return point if low == high else f"{point} [{low}, {high}]"


def _two_decimals(value: float) -> str:
    """Two decimals, without the minus sign of a value that rounds to zero."""
    text = f"{value:.2f}"
    return "0.00" if text == "-0.00" else text


def generalization_section(rows: list[dict[str, Any]]) -> list[str]:
    """The table under its heading, or nothing when the suite has no held-out tracks."""
    if not rows:
        return []
    return [
        "## Generalization",
        "",
        generalization_table(rows),
        "",
        "A track's score is the policy's distance on the road (before it first left it) "
        f"over the {REFERENCE_DRIVER} reference driver's on the same episodes (scheme none, "
        "the fixed seeds, the suite's episode cap); a cell's score on a set is the mean "
        "over the set's tracks; the gap is its score on its training tracks (the first "
        "ones, as many as the held-out set has) less its score on the held-out tracks. "
        "At a held-out grip (where the suite gives test_grip_band): the held-out tracks "
        "with each episode's grip drawn from that band, against the reference driver at "
        "the scenario's grip. IQM over seeds with a 95% stratified bootstrap interval; "
        "docs/generalization.md.",
        "",
    ]
