"""Finished cell records read as typed runs: the one reader of ``record.json``.

The bench's summary table and every leaderboard number start from :class:`Run`, so a
column means the same wherever it is printed.
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from lkbench import scenario as scenario_io
from lkbench.bench.cells import Status, is_reference, overrides_label, read_record, status
from lkbench.task.lane_metrics import LANE_METRICS

EVAL_METRICS = (
    "laps", "lap_time_s", "mean_abs_track_pos", "off_track_share", "collisions_per_km",
    "steer_rate_straight", "steer_rate_curve",
)  # fmt: skip


@dataclass(frozen=True)
class Run:
    """One finished cell, as the leaderboard sees it."""

    scenario: str
    backend: str
    algo: str
    termination: str
    reward: str
    overrides: str
    """The suite's hyperparameter overrides of this cell, ``key=value; ...`` or ``-``."""
    seed: int
    converged: bool
    episodes: int
    """Episodes to converge, or (censored) the episodes run within the budget."""
    steps: int
    """Steps to converge, or (censored) the step budget."""
    budget: int
    max_episode_steps: int
    wall_time_s: float
    evaluation: dict[str, float | None]
    directory: Path
    stopped_when_learned: bool = False
    """Training ended with the converging episode (the suite's ``stop_when_learned``)."""
    whole_budget: bool = True
    """The cell's suite trains whole budgets (no ``stop_when_learned``): its evaluation
    describes the policy at the budget's end, as every other such cell's."""
    protocol: int = 1
    """The benchmark protocol of the cell (:data:`lkbench.bench.cells.PROTOCOL`)."""
    curve: tuple[dict[str, float], ...] = ()
    """The learning curve's points (protocol 2): step and evaluation means."""
    curve_points: int = 0
    """The points the curve was asked for (its last is the budget's end)."""
    generalization: dict[str, Any] | None = None
    """Its policy's rows on its scored training tracks and on held-out tracks."""

    @property
    def key(self) -> tuple[str, str, str, str, str, str]:
        return (
            self.scenario, self.backend, self.algo, self.termination, self.reward, self.overrides
        )  # fmt: skip

    @property
    def contestant(self) -> str:
        """The algorithm, with its overrides when a sweep gave it any."""
        return contestant(self.algo, self.overrides)


def contestant(algo: str, overrides: str, separator: str = " ") -> str:
    """The algorithm, with its overrides when a sweep gave it any; a figure's tick label
    passes ``separator="\\n"`` to put them on a line of their own."""
    return algo if overrides == "-" else f"{algo}{separator}[{overrides}]"


@cache
def backend_of(scenario: str) -> str:
    """A scenario's backend (a track set's: its first track's, as all of its tracks')."""
    from lkbench.scenario.tracksets import is_track_set, track_set

    return scenario_io.load(track_set(scenario)[0] if is_track_set(scenario) else scenario).backend


def evaluation_of(record: dict[str, Any]) -> dict[str, float | None]:
    """A cell's evaluation means (the lane-keeping metrics' too, None where the record
    predates them); lap time over the episodes that completed a lap."""
    mean = record["eval"]["mean"]
    per_episode = record["eval"]["per_episode"]
    lap_times = [e["last_lap_time_s"] for e in per_episode if e["laps"] >= 1]
    per_km = [e["collisions_per_km"] for e in per_episode if e["collisions_per_km"] is not None]
    out: dict[str, float | None] = {m: mean.get(m) for m in (*EVAL_METRICS, *LANE_METRICS)}
    out["lap_time_s"] = float(np.mean(lap_times)) if lap_times else None
    out["collisions_per_km"] = float(np.mean(per_km)) if per_km else None
    return out


def run_of(record: dict[str, Any], directory: Path) -> Run:
    s, cell = record["summary"], record["cell"]
    converged = s["converged_episode"] is not None
    return Run(
        scenario=s["scenario"],
        backend=backend_of(cell["scenario"]),
        algo=s["algo"],
        termination=s["termination"],
        reward=cell["reward"],
        overrides=overrides_label(cell["hp"]),
        seed=s["seed"],
        converged=converged,
        episodes=s["converged_episode"] + 1 if converged else s["episodes"],
        steps=s["converged_step"] if converged else s["steps"],
        budget=s["steps"],
        max_episode_steps=cell["max_episode_steps"],
        wall_time_s=record["wall_time_s"],
        evaluation=evaluation_of(record),
        directory=directory,
        stopped_when_learned=converged and bool(cell.get("stop_when_learned")),
        whole_budget=not cell.get("stop_when_learned"),
        protocol=cell.get("protocol", 1),
        curve=tuple(record.get("curve", ())),
        curve_points=cell.get("curve_points", 0),
        generalization=record.get("generalization"),
    )


def finished_runs(cell_dirs: list[Path]) -> list[Run]:
    """The runs of the finished training cells among ``cell_dirs`` (unfinished and
    reference cells are skipped)."""
    records = [(read_record(d), d) for d in cell_dirs if status(d) is Status.FINISHED]
    return [run_of(record, d) for record, d in records if not is_reference(record["cell"])]


def summary_rows(runs: list[Run]) -> list[dict[str, Any]]:
    """The bench's summary, per (scenario, algorithm with its overrides, scheme,
    reward): seeds converged, median episodes to converge (of the converged seeds),
    mean evaluation laps and |trackPos|."""
    groups: dict[tuple[str, str, str, str], list[Run]] = defaultdict(list)
    for run in runs:
        groups[(run.scenario, run.contestant, run.termination, run.reward)].append(run)
    rows = []
    for (scenario, algo, termination, reward), group in sorted(groups.items()):
        converged = [run.episodes for run in group if run.converged]
        rows.append(
            {
                "scenario": scenario,
                "algo": algo,
                "termination": termination,
                "reward": reward,
                "converged": f"{len(converged)}/{len(group)}",
                "median_episodes": statistics.median(converged) if converged else None,
                "eval_laps": statistics.fmean(_present(run, "laps") for run in group),
                "mean_abs_track_pos": statistics.fmean(
                    _present(run, "mean_abs_track_pos") for run in group
                ),
            }
        )
    return rows


def _present(run: Run, metric: str) -> float:
    """An evaluation mean every record has (laps, |trackPos|: never null)."""
    value = run.evaluation[metric]
    assert value is not None, (run.directory, metric)
    return value
