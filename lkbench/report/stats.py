"""The statistics of the leaderboards, as rliable defines them (Agarwal et al., 2021).

rliable itself does not import with today's pandas (its ``arch`` pin), so these are
written here with numpy and scipy, and tested against hand-computed values:

- IQM: the interquartile mean, scipy's ``trim_mean`` with 25% cut at each end.
- Stratified bootstrap confidence intervals: resample the runs of each task with
  replacement (tasks are never mixed), recompute the statistic over all tasks'
  resampled runs, and take the percentile interval. A fixed generator seed makes
  every interval, and so every leaderboard file, the same bytes on every run.
- Probability of improvement P(X > Y): per task, the Mann-Whitney U statistic over
  n_x * n_y (ties count one half), averaged over tasks.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy.stats import trim_mean

#: Bootstrap resamples (rliable's default is 50,000; the intervals' last digit
#: moves by less than the tables print at 10,000).
BOOTSTRAP_REPS = 10_000
#: Seed of the bootstrap's generator: the same inputs give the same intervals.
BOOTSTRAP_SEED = 0

Statistic = Callable[..., Any]
"""Maps runs along the last axis to one value per row (vectorised over resamples)."""


def iqm(values: Sequence[float] | np.ndarray, axis: int = -1) -> np.ndarray | float:
    """Interquartile mean: the mean of the middle 50% (25% trimmed at each end)."""
    return trim_mean(np.asarray(values, dtype=float), 0.25, axis=axis)


def stratified_bootstrap_ci(
    tasks: Sequence[Sequence[float]],
    statistic: Statistic = iqm,
    confidence: float = 0.95,
    reps: int = BOOTSTRAP_REPS,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float, float]:
    """(point estimate, low, high) of ``statistic`` over the runs of all tasks, with
    a percentile interval from resampling each task's runs with replacement."""
    groups = [np.asarray(t, dtype=float) for t in tasks if len(t)]
    if not groups:
        raise ValueError("no runs to bootstrap")
    point = float(statistic(np.concatenate(groups)))
    values = statistic(_resample(groups, np.random.default_rng(seed), reps))
    return (point, *_percentile_interval(np.asarray(values), confidence))


def _resample(groups: list[np.ndarray], rng: np.random.Generator, reps: int) -> np.ndarray:
    """``reps`` stratified resamples: each group's runs drawn with replacement from
    that group alone, then the groups side by side (shape reps x all runs)."""
    return np.concatenate(
        [g[rng.integers(0, len(g), size=(reps, len(g)))] for g in groups if len(g)], axis=1
    )


def _percentile_interval(values: np.ndarray, confidence: float) -> tuple[float, float]:
    tail = (1.0 - confidence) / 2.0 * 100.0
    low, high = np.percentile(values, [tail, 100.0 - tail])
    return float(low), float(high)


def probability_of_improvement(
    x_tasks: Sequence[Sequence[float]], y_tasks: Sequence[Sequence[float]]
) -> float:
    """P(X > Y) averaged over tasks: per task, Mann-Whitney U / (n_x n_y), where U
    counts the pairs with x > y and half of the ties."""
    if len(x_tasks) != len(y_tasks) or not x_tasks:
        raise ValueError("x and y need the same, non-empty list of tasks")
    per_task = []
    for x, y in zip(x_tasks, y_tasks, strict=True):
        xa, ya = np.asarray(x, dtype=float)[:, None], np.asarray(y, dtype=float)[None, :]
        if xa.size == 0 or ya.size == 0:
            raise ValueError("every task needs runs of both")
        per_task.append(float(np.mean((xa > ya) + 0.5 * (xa == ya))))
    return float(np.mean(per_task))


def difference_ci(
    x_tasks: Sequence[Sequence[float]],
    y_tasks: Sequence[Sequence[float]],
    confidence: float = 0.95,
    reps: int = BOOTSTRAP_REPS,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float, float]:
    """(IQM(x) - IQM(y), low, high): both resampled within their tasks, independently."""
    x_groups = [np.asarray(t, dtype=float) for t in x_tasks]
    y_groups = [np.asarray(t, dtype=float) for t in y_tasks]
    if not any(len(g) for g in x_groups) or not any(len(g) for g in y_groups):
        raise ValueError("no runs to compare")
    rng = np.random.default_rng(seed)
    point = float(iqm(np.concatenate(x_groups)) - iqm(np.concatenate(y_groups)))
    values = iqm(_resample(x_groups, rng, reps)) - iqm(_resample(y_groups, rng, reps))
    return (point, *_percentile_interval(np.asarray(values), confidence))
