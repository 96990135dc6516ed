"""The leaderboard statistics against values computed by hand, and against rliable's
definitions recomputed independently (brute force) on the same inputs."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from lkbench.report.stats import (
    difference_ci,
    iqm,
    probability_of_improvement,
    stratified_bootstrap_ci,
)


def test_iqm_by_hand():
    # 8 runs: the 25% trim drops 2 from each end (-50, 1; 6, 100) -> mean of 2, 3, 4, 5.
    assert iqm([100, 1, 4, 3, 6, 5, 2, -50]) == pytest.approx(3.5)
    # 4 runs: one from each end -> mean of the middle two.
    assert iqm([10, 0, 2, 4]) == pytest.approx(3.0)
    # Fewer than 4: nothing is trimmed (floor(0.25 n) = 0).
    assert iqm([1, 2, 9]) == pytest.approx(4.0)


def test_iqm_is_the_mean_of_the_middle_half_for_every_size():
    rng = np.random.default_rng(3)
    for n in range(1, 30):
        x = rng.normal(size=n)
        cut = int(0.25 * n)  # rliable: scipy.stats.trim_mean(x, 0.25)
        middle = np.sort(x)[cut : n - cut]
        assert iqm(x) == pytest.approx(middle.mean())


def test_probability_of_improvement_by_hand():
    # Pairs (x, y): x=3 beats 1 and 2, ties nothing; x=2 beats 1, ties 2 -> (2 + 1.5) / 4.
    assert probability_of_improvement([[3, 2]], [[1, 2]]) == pytest.approx(3.5 / 4)
    # Averaged over tasks, not pooled: task 1 gives 1.0, task 2 gives 0.0.
    assert probability_of_improvement([[5], [0, 0]], [[1], [9, 9, 9]]) == pytest.approx(0.5)
    assert probability_of_improvement([[1, 1]], [[1, 1]]) == pytest.approx(0.5)


def test_probability_of_improvement_is_mann_whitney_u_over_nx_ny():
    from scipy.stats import mannwhitneyu

    rng = np.random.default_rng(5)
    x, y = rng.integers(0, 5, 7), rng.integers(0, 5, 9)  # with ties
    u = mannwhitneyu(x, y).statistic
    assert probability_of_improvement([x], [y]) == pytest.approx(u / (len(x) * len(y)))


def test_stratified_bootstrap_never_mixes_tasks():
    # Task A's runs are all 0 and task B's all 10: every stratified resample holds 2 of
    # each, so the mean is always 5; an unstratified resample would spread it.
    point, low, high = stratified_bootstrap_ci([[0, 0], [10, 10]], statistic=_mean)
    assert (point, low, high) == (5.0, 5.0, 5.0)


def test_bootstrap_interval_matches_the_exact_resampling_distribution():
    # One task of 3 runs: all 27 equally likely resamples, enumerated by hand.
    runs = [0.0, 1.0, 5.0]
    exact = np.array([np.mean(c) for c in itertools.product(runs, repeat=3)])
    point, low, high = stratified_bootstrap_ci([runs], statistic=_mean, reps=200_000)
    assert point == pytest.approx(2.0)
    assert low == pytest.approx(np.quantile(exact, 0.025, method="inverted_cdf"), abs=0.02)
    assert high == pytest.approx(np.quantile(exact, 0.975, method="inverted_cdf"), abs=0.02)


def test_bootstrap_is_the_same_every_time():
    tasks = [[1.0, 4.0, 2.0, 8.0, 5.0], [3.0, 3.5, 9.0]]
    assert stratified_bootstrap_ci(tasks) == stratified_bootstrap_ci(tasks)
    assert difference_ci(tasks, [[0.0, 1.0]]) == difference_ci(tasks, [[0.0, 1.0]])


def test_difference_of_iqms():
    point, low, high = difference_ci([[10, 10, 10, 10]], [[1, 2, 3, 4]])
    assert point == pytest.approx(10 - 2.5)
    assert low > 0 and high <= 9.0


def test_empty_inputs_are_errors():
    with pytest.raises(ValueError):
        stratified_bootstrap_ci([[]])
    with pytest.raises(ValueError):
        probability_of_improvement([[1]], [[]])


def _mean(x: np.ndarray) -> np.ndarray:
    return np.mean(x, axis=-1)
