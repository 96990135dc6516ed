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
  they say how far from an assist's comfort a policy drives;
- ``admissibility``: Learn-to-Race's trajectory admissibility, 1 - sqrt(the car's
  corners outside the road, summed over time, over the episode's duration): 1 when no
  corner ever left the road, 0 with one corner out all the time, -1 with all four
  (l2r's ``ProgressTracker.append_metrics``). The corners' lateral positions take the
  road as straight over the car's length;
- ``movement_smoothness``: the log dimensionless jerk of the car's horizontal
  acceleration (LDLJ-A, Balasubramanian et al. 2015, as Learn-to-Race applies it):
  -ln(T / a_peak^2 * integral of (da/dt)^2 dt); higher (less negative) is smoother.
  Learn-to-Race reports ln of the same quantity (the opposite sign) of the IMU's
  acceleration less gravity; lkbench has no gravity in its horizontal model;
- ``distance_on_road_m``: the distance raced before the car's centre first left the
  road (|trackPos| > 1), the whole distance when it never did: the route completion
  MetaDrive and Learn-to-Race score generalisation by, in metres (under scheme none an
  evaluation drives on off the road, so the distance it raced says nothing alone).

Derivatives are central differences (``numpy.gradient``), so a sine offset or a
steady circle gives the values of its formulas (tests/task/test_lane_metrics.py).
"""

from __future__ import annotations

import numpy as np

from lkbench.task.render import CAR_LENGTH, CAR_WIDTH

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
    angle: np.ndarray | None = None,
    dist_raced_m: np.ndarray | None = None,
) -> dict[str, float | None]:
    """The metrics of one episode's per-step values (see the module docstring);
    ``angle``: SCR's angle of the car to the road (rad), for the corners' positions
    (None: the car along the road); ``dist_raced_m``: SCR's distRaced after each step
    (None: no ``distance_on_road_m``)."""
    half = np.asarray(half_width_m, float)
    offset = np.asarray(track_pos, float) * half
    edge = half - np.abs(offset) - CAR_WIDTH / 2.0
    relative = np.zeros_like(offset) if angle is None else np.asarray(angle, float)
    metrics: dict[str, float | None] = {
        "rms_offset_m": float(np.sqrt(np.mean(offset**2))),
        "max_offset_m": float(np.max(np.abs(offset))),
        "min_edge_distance_m": float(np.min(edge)),
        "min_tlc_s": None,
        "max_lateral_accel": None,
        "max_lateral_jerk": None,
        "iso_accel_share": None,
        "iso_jerk_share": None,
        "admissibility": _admissibility(offset, half, relative),
        "movement_smoothness": None,
        "distance_on_road_m": _distance_on_road(track_pos, dist_raced_m),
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
    speed_y = np.asarray(speed_y_kmh, float) / KMH
    accel = speed_x * yaw_rate + np.gradient(speed_y, dt)
    longitudinal = np.gradient(speed_x, dt) - speed_y * yaw_rate
    jerk = np.gradient(accel, dt)
    window = max(1, round(ISO_WINDOW_S / dt))
    accel_mean, jerk_mean = _moving_mean(accel, window), _moving_mean(jerk, window)
    metrics.update(
        max_lateral_accel=float(np.max(np.abs(accel_mean))),
        max_lateral_jerk=float(np.max(np.abs(jerk_mean))),
        iso_accel_share=float(np.mean(np.abs(accel_mean) > ISO_LATERAL_ACCEL)),
        iso_jerk_share=float(np.mean(np.abs(jerk_mean) > ISO_LATERAL_JERK)),
        movement_smoothness=log_dimensionless_jerk(np.hypot(accel, longitudinal), dt),
    )
    return metrics


def _admissibility(offset: np.ndarray, half: np.ndarray, angle: np.ndarray) -> float:
    """1 - sqrt(mean number of the car's corners off the road), Learn-to-Race's rule
    (its corners' time off the road over the episode's time, with equal steps)."""
    along, across = CAR_LENGTH / 2.0 * np.sin(angle), CAR_WIDTH / 2.0 * np.cos(angle)
    corners = [offset + a * along + b * across for a in (-1, 1) for b in (-1, 1)]
    out = sum((np.abs(c) > half).astype(float) for c in corners)
    return float(1.0 - np.sqrt(np.mean(out)))


def _distance_on_road(track_pos: np.ndarray, dist_raced_m: np.ndarray | None) -> float | None:
    """distRaced at the last step before the first with |trackPos| > 1 (0 when the
    first step left the road), the last distRaced when none did."""
    if dist_raced_m is None:
        return None
    off = np.flatnonzero(np.abs(np.asarray(track_pos, float)) > 1.0)
    raced = np.asarray(dist_raced_m, float)
    if not len(off):
        return float(raced[-1])
    return float(raced[off[0] - 1]) if off[0] > 0 else 0.0


def log_dimensionless_jerk(acceleration: np.ndarray, dt: float) -> float | None:
    """LDLJ-A of an acceleration profile sampled every ``dt``: -ln(T / peak^2 *
    sum((diff(a) / dt)^2) * dt), T the profile's duration (its samples times dt, as the
    reference implementation takes it); None for a constant profile (to rounding),
    whose jerk is 0 and whose logarithm is undefined."""
    a = np.asarray(acceleration, float)
    peak = float(np.max(np.abs(a)))
    if np.ptp(a) <= 1e-9 * peak or peak == 0.0:
        return None
    jerk_sq = float(np.sum((np.diff(a) / dt) ** 2) * dt)
    return float(-np.log(len(a) * dt / peak**2 * jerk_sq))


def _moving_mean(values: np.ndarray, window: int) -> np.ndarray:
    """The mean of each run of ``window`` consecutive values."""
    if window <= 1 or len(values) < window:
        return values
    kernel = np.full(window, 1.0 / window)
    return np.convolve(values, kernel, mode="valid")


#: The metrics' keys, in order (what an evaluation row adds).
LANE_METRICS = (
    "rms_offset_m", "max_offset_m", "min_edge_distance_m", "min_tlc_s", "max_lateral_accel",
    "max_lateral_jerk", "iso_accel_share", "iso_jerk_share", "admissibility",
    "movement_smoothness", "distance_on_road_m",
)  # fmt: skip
