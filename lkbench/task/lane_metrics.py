"""Lane-keeping metrics as driver-assistance engineers measure them (docs/lane-keeping-metrics.md).

Computed on an evaluation episode's states, one every policy step (dt):

- ``rms_offset_m``, ``max_offset_m``: the car's lateral offset from the road axis
  (trackPos times the half road width), its root mean square and largest magnitude;
- ``min_edge_distance_m``: the smallest distance from the car's side to the road's
  edge (negative: a wheel was over it), the car 2 m wide;
- ``min_tlc_s``: the smallest time to line crossing, the edge distance over the
  lateral speed towards that edge, at the steps that approach it (None when no step
  did);
- ``max_lateral_accel``, ``max_lateral_jerk``: the car's lateral acceleration
  (speedX times the yaw rate, plus the change of speedY) and its rate of change, each
  averaged over ISO 11270's 0.5 s (the whole number of steps nearest to it), and
  ``iso_accel_share``, ``iso_jerk_share``: the share of steps over ISO 11270's limits
  for a lane-keeping assist (3 m/s^2, 5 m/s^3). A racing line exceeds them by design;
  they say how far from an assist's comfort a policy drives.

Derivatives are central differences (``numpy.gradient``), so a sine offset or a
steady circle gives the values of its formulas (tests/task/test_lane_metrics.py).
"""

from __future__ import annotations

import numpy as np

from lkbench.task.render import CAR_WIDTH

#: ISO 11270 (lane keeping assistance systems): the lateral acceleration and jerk an
#: assist may impose, and the window their means are taken over.
ISO_LATERAL_ACCEL = 3.0
ISO_LATERAL_JERK = 5.0
ISO_WINDOW_S = 0.5
KMH = 3.6


def lane_keeping_metrics(
    track_pos: np.ndarray,
    half_width_m: np.ndarray,
    speed_x_kmh: np.ndarray,
    speed_y_kmh: np.ndarray,
    yaw: np.ndarray,
    dt: float,
) -> dict[str, float | None]:
    """The metrics of one episode's per-step values (see the module docstring)."""
    offset = np.asarray(track_pos, float) * np.asarray(half_width_m, float)
    edge = np.asarray(half_width_m, float) - np.abs(offset) - CAR_WIDTH / 2.0
    metrics: dict[str, float | None] = {
        "rms_offset_m": float(np.sqrt(np.mean(offset**2))),
        "max_offset_m": float(np.max(np.abs(offset))),
        "min_edge_distance_m": float(np.min(edge)),
        "min_tlc_s": None,
        "max_lateral_accel": None,
        "max_lateral_jerk": None,
        "iso_accel_share": None,
        "iso_jerk_share": None,
    }
    if len(offset) < 3:
        return metrics  # too few steps for derivatives
    lateral_speed = np.gradient(offset, dt)
    towards = lateral_speed * np.sign(offset) > 1e-3
    approaching = towards & (edge > 0.0)
    if approaching.any():
        metrics["min_tlc_s"] = float(np.min(edge[approaching] / np.abs(lateral_speed[approaching])))
    yaw_rate = np.gradient(np.unwrap(np.asarray(yaw, float)), dt)
    speed_x = np.asarray(speed_x_kmh, float) / KMH
    accel = speed_x * yaw_rate + np.gradient(np.asarray(speed_y_kmh, float) / KMH, dt)
    jerk = np.gradient(accel, dt)
    window = max(1, round(ISO_WINDOW_S / dt))
    accel_mean, jerk_mean = _moving_mean(accel, window), _moving_mean(jerk, window)
    metrics.update(
        max_lateral_accel=float(np.max(np.abs(accel_mean))),
        max_lateral_jerk=float(np.max(np.abs(jerk_mean))),
        iso_accel_share=float(np.mean(np.abs(accel_mean) > ISO_LATERAL_ACCEL)),
        iso_jerk_share=float(np.mean(np.abs(jerk_mean) > ISO_LATERAL_JERK)),
    )
    return metrics


def _moving_mean(values: np.ndarray, window: int) -> np.ndarray:
    """The mean of each run of ``window`` consecutive values."""
    if window <= 1 or len(values) < window:
        return values
    kernel = np.full(window, 1.0 / window)
    return np.convolve(values, kernel, mode="valid")


#: The metrics' keys, in order (what an evaluation row adds).
LANE_METRICS = (
    "rms_offset_m", "max_offset_m", "min_edge_distance_m", "min_tlc_s", "max_lateral_accel",
    "max_lateral_jerk", "iso_accel_share", "iso_jerk_share",
)  # fmt: skip
