"""The lane-keeping metrics against trajectories whose values are known by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lkbench.task.lane_metrics import LANE_METRICS, lane_keeping_metrics

DT = 0.2
T = np.arange(0.0, 60.0, DT)
HALF = np.full_like(T, 4.0)  # a road 8 m wide
STILL = np.zeros_like(T)


def test_a_sine_offset_has_its_rms_and_amplitude():
    amplitude, period = 1.5, 10.0
    track_pos = amplitude * np.sin(2 * math.pi * T / period) / 4.0
    m = lane_keeping_metrics(track_pos, HALF, np.full_like(T, 36.0), STILL, STILL, DT)
    assert m["rms_offset_m"] == pytest.approx(amplitude / math.sqrt(2), rel=1e-3)
    assert m["max_offset_m"] == pytest.approx(amplitude, rel=3e-3)  # sampled every 0.2 s
    assert m["min_edge_distance_m"] == pytest.approx(4.0 - amplitude - 1.0, rel=3e-3)
    # heading straight on: no lateral acceleration of the car (only its offset moves)
    assert m["max_lateral_accel"] == pytest.approx(0.0) and m["iso_accel_share"] == 0.0
    # the smallest time to the line: where the offset's speed and the edge distance meet
    speed = amplitude * 2 * math.pi / period * np.cos(2 * math.pi * T / period)
    offset = amplitude * np.sin(2 * math.pi * T / period)
    edge = 4.0 - np.abs(offset) - 1.0
    towards = speed * np.sign(offset) > 1e-3
    assert m["min_tlc_s"] == pytest.approx(np.min(edge[towards] / np.abs(speed[towards])), rel=0.02)


def test_a_steady_circle_has_v_squared_over_r_and_no_jerk():
    v, radius = 20.0, 80.0  # 5 m/s^2: over ISO 11270's 3
    yaw = v * T / radius
    m = lane_keeping_metrics(STILL, HALF, np.full_like(T, v * 3.6), STILL, yaw, DT)
    assert m["max_lateral_accel"] == pytest.approx(v * v / radius, rel=1e-6)
    assert m["max_lateral_jerk"] == pytest.approx(0.0, abs=1e-6)
    assert m["iso_accel_share"] == 1.0 and m["iso_jerk_share"] == 0.0
    assert m["min_tlc_s"] is None  # never approaching an edge


def test_a_weaving_heading_has_the_acceleration_and_jerk_of_its_formula():
    v, theta, omega = 25.0, 0.05, 2 * math.pi / 8.0
    yaw = theta * np.sin(omega * T)
    m = lane_keeping_metrics(STILL, HALF, np.full_like(T, v * 3.6), STILL, yaw, DT)
    assert m["max_lateral_accel"] == pytest.approx(v * theta * omega, rel=0.03)
    assert m["max_lateral_jerk"] == pytest.approx(v * theta * omega**2, rel=0.05)


def test_over_the_edge_the_edge_distance_is_negative_and_no_tlc_is_counted():
    track_pos = np.full_like(T, 1.2)  # 4.8 m left of the axis, the car's side at 5.8 m
    m = lane_keeping_metrics(track_pos, HALF, STILL, STILL, STILL, DT)
    assert m["min_edge_distance_m"] == pytest.approx(-1.8)
    assert m["min_tlc_s"] is None


def test_too_short_an_episode_has_no_derivatives():
    m = lane_keeping_metrics(np.zeros(2), np.ones(2), np.zeros(2), np.zeros(2), np.zeros(2), DT)
    assert tuple(m) == LANE_METRICS and m["max_lateral_accel"] is None


def test_admissibility_counts_the_cars_corners_off_the_road():
    """Learn-to-Race's rule, 1 - sqrt(mean corners off): on the axis 1; with the car's
    left side 0.5 m over the edge for a quarter of the time, two corners out then, so
    1 - sqrt(2 / 4); crosswise (angle pi/2) on a road narrower than the car is long,
    the front and rear corners are off at every step: 1 - sqrt(4)."""
    on_axis = lane_keeping_metrics(STILL, HALF, STILL, STILL, STILL, DT)
    assert on_axis["admissibility"] == 1.0
    track_pos = np.where(np.arange(len(T)) < len(T) // 4, 3.5 / 4.0, 0.0)
    over = lane_keeping_metrics(track_pos, HALF, STILL, STILL, STILL, DT)
    assert over["admissibility"] == pytest.approx(1.0 - math.sqrt(2 * 0.25))
    narrow = np.full_like(T, 2.0)
    crosswise = lane_keeping_metrics(
        STILL, narrow, STILL, STILL, STILL, DT, angle=np.full_like(T, math.pi / 2)
    )
    assert crosswise["admissibility"] == pytest.approx(-1.0)


def test_movement_smoothness_is_the_log_dimensionless_jerk_of_the_acceleration():
    """A sine acceleration a0 sin(w t) over whole periods: peak a0, mean squared jerk
    (a0 w)^2 / 2, so LDLJ-A = -ln(T * T (a0 w)^2 / 2 / a0^2) = -ln(T^2 w^2 / 2),
    whatever a0 (dimensionless); a steady circle's constant acceleration has none."""
    from lkbench.task.lane_metrics import log_dimensionless_jerk

    fine = np.arange(0.0, 40.0, 0.001)
    omega = 2 * math.pi / 8.0
    for a0 in (0.5, 4.0):
        value = log_dimensionless_jerk(a0 * np.sin(omega * fine), 0.001)
        assert value == pytest.approx(-math.log(40.0**2 * omega**2 / 2), abs=1e-3)
    v, radius = 20.0, 80.0
    circle = lane_keeping_metrics(STILL, HALF, np.full_like(T, v * 3.6), STILL, v * T / radius, DT)
    assert circle["movement_smoothness"] is None
    weave = lane_keeping_metrics(
        STILL, HALF, np.full_like(T, 90.0), STILL, 0.05 * np.sin(omega * T), DT
    )
    assert weave["movement_smoothness"] is not None and weave["movement_smoothness"] < 0


def test_distance_on_road_stops_at_the_first_step_off_the_road():
    """distRaced of the last step on the road: 10 m a step, off from the fourth step
    (index 3) on, so 30 m; never off: the whole distance; off at once: 0."""
    raced = 10.0 * np.arange(1, 7)
    off_later = np.array([0.0, 0.5, 0.9, 1.1, 0.2, 0.0])
    m = lane_keeping_metrics(off_later, np.ones(6), *np.zeros((3, 6)), DT, dist_raced_m=raced)
    assert m["distance_on_road_m"] == pytest.approx(30.0)
    never = lane_keeping_metrics(np.zeros(6), np.ones(6), *np.zeros((3, 6)), DT, dist_raced_m=raced)
    assert never["distance_on_road_m"] == pytest.approx(60.0)
    at_once = np.full(6, -1.5)
    first = lane_keeping_metrics(at_once, np.ones(6), *np.zeros((3, 6)), DT, dist_raced_m=raced)
    assert first["distance_on_road_m"] == 0.0
    assert (
        lane_keeping_metrics(off_later, np.ones(6), *np.zeros((3, 6)), DT)["distance_on_road_m"]
        is None
    )
