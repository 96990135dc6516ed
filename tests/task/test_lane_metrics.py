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
