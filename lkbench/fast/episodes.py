"""Episode metrics of a batch of envs, accumulated in compiled code.

The same sums as :class:`lkbench.task.metrics.EpisodeMetrics`, in the same order, so
that an episode's row (``episodes.csv``) is the reference path's to the last bit: one
row of :data:`METRICS` per env, added to after every step, read at the episode's end
by :func:`episode_summary`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lkbench.fast import kernels as k

#: The sums of one env's running episode (a row of the metrics array).
METRICS = (
    "steps", "return", "abs_track_pos", "off_track_steps", "steer_change_straight",
    "steer_change_curve", "steer_steps_straight", "steer_steps_curve", "last_steer",
)  # fmt: skip
STEPS, RETURN, ABS_TRACK_POS, OFF_TRACK, CHANGE0, CHANGE1, COUNT0, COUNT1, LAST_STEER = range(9)


def new_metrics(num_envs: int) -> np.ndarray:
    """Empty sums for ``num_envs`` envs (no last steer yet: nan)."""
    metrics = np.zeros((num_envs, len(METRICS)))
    metrics[:, LAST_STEER] = math.nan
    return metrics


@njit(cache=True, nogil=True)
def accumulate(metrics: np.ndarray, scr: np.ndarray, steer: np.ndarray, reward: np.ndarray) -> None:
    """Add one step of every env: the state reached, the steer that led there."""
    for e in range(metrics.shape[0]):
        m = metrics[e]
        m[STEPS] += 1.0
        m[RETURN] += reward[e]
        tp = abs(scr[e, k.TRACK_POS])
        m[ABS_TRACK_POS] += tp
        m[OFF_TRACK] += tp > 1.0
        if not math.isnan(m[LAST_STEER]):
            curve = int(scr[e, k.ON_CURVE])
            m[CHANGE0 + curve] += abs(steer[e] - m[LAST_STEER])
            m[COUNT0 + curve] += 1.0
        m[LAST_STEER] = steer[e]


def episode_summary(metrics: np.ndarray, scr: np.ndarray, cause: int, policy_dt: float) -> dict:
    """``EpisodeMetrics.summary()`` of one env's finished episode."""
    steps = int(metrics[STEPS])
    n = max(steps, 1)

    def rate(change: int, count: int) -> float:
        return metrics[change] / (metrics[count] * policy_dt) if metrics[count] else 0.0

    return {
        "steps": steps,
        "return": float(metrics[RETURN]),
        "laps": int(scr[k.LAPS]),
        "distance_m": float(scr[k.DIST_RACED]),
        "mean_abs_track_pos": float(metrics[ABS_TRACK_POS]) / n,
        "off_track_share": int(metrics[OFF_TRACK]) / n,
        "collisions": float(scr[k.DAMAGE]),
        "last_lap_time_s": float(scr[k.LAST_LAP_TIME]),
        "steer_rate_straight": float(rate(CHANGE0, COUNT0)),
        "steer_rate_curve": float(rate(CHANGE1, COUNT1)),
        "cause": k.CAUSES[cause],
    }
