"""The dynamic single-track model, validated as vehicle engineers validate a car model:
skidpad, step steer against the linear model, brake in a turn, straight line."""

from __future__ import annotations

import math

import pytest

from lkbench.world import manoeuvres as mv
from lkbench.world import single_track as st
from lkbench.world.dynamics import G, VehicleModel, VehicleParams, VehicleState


def test_magic_formula_peaks_at_one_near_torcs_slip():
    b = 30.0 / VehicleParams().tyre_shape
    c, e = VehicleParams().tyre_shape, 0.7
    values = [st.magic_formula(k / 1000.0, b, c, e) for k in range(1, 1500)]
    peak = max(values)
    assert peak == pytest.approx(1.0, abs=1e-3)
    assert 0.15 < (values.index(peak) + 1) / 1000.0 < 0.2  # about 10 degrees of slip
    assert st.magic_formula(1.5, b, c, e) < 0.95  # past the peak, a sliding tyre grips less


def test_load_sensitivity_is_one_at_the_static_load_and_falls_with_load():
    assert st.load_factor(3000.0, 3000.0, 0.8, 1.6) == pytest.approx(1.0)
    assert st.load_factor(4000.0, 3000.0, 0.8, 1.6) < 1.0 < st.load_factor(2000.0, 3000.0, 0.8, 1.6)


def test_an_axle_without_static_load_has_no_load_sensitivity():
    assert st.load_factor(2500.0, 0.0, 0.8, 1.6) == 1.0


@pytest.mark.parametrize(("grip", "radius"), [(1.0, 50.0), (1.0, 30.0), (0.7, 50.0)])
def test_skidpad_lateral_limit_is_within_five_percent_of_mu_g(grip, radius):
    result = mv.skidpad(VehicleParams(grip=grip), radius=radius)
    assert result.max_lateral_accel == pytest.approx(grip * G, rel=0.05)


def test_the_kinematic_model_s_skidpad_is_mu_g_too():
    result = mv.skidpad(VehicleParams(model="kinematic"))
    assert result.max_lateral_accel == pytest.approx(G, rel=0.02)


@pytest.mark.parametrize("speed", [20.0, 30.0])
def test_step_steer_follows_the_linear_single_track_model(speed):
    params = VehicleParams()
    dynamic = mv.step_steer(params, speed=speed, steer=0.01)
    linear = mv.linear_step_steer(params, speed=speed, steer=0.01)
    assert dynamic.steady == pytest.approx(linear.steady, rel=0.02)
    assert dynamic.settling_s == pytest.approx(linear.settling_s, abs=0.05)
    assert abs(dynamic.overshoot - linear.overshoot) < 0.02
    # a neutral-steer car: yaw rate = speed x wheel angle / wheelbase
    assert linear.steady == pytest.approx(speed * 0.01 * params.max_steer / params.wheelbase)


def test_braking_in_a_turn_rotates_the_car_and_harder_spins_it():
    params = VehicleParams()
    gentle = mv.brake_in_turn(params, 0.1, lateral_g=0.8)
    rotates = mv.brake_in_turn(params, 0.4, lateral_g=0.8)
    spins = mv.brake_in_turn(params, 0.3, lateral_g=0.9)
    locked = mv.brake_in_turn(params, 1.0, lateral_g=0.8)
    assert gentle.max_body_slip_deg < 3.0 and not gentle.spun
    assert 5.0 < rotates.max_body_slip_deg < 90.0 and not rotates.spun  # oversteer
    assert spins.spun  # at the limit, the rear lets go
    # full brakes lock the front first (70% of the torque): the car ploughs on
    assert locked.max_body_slip_deg < 10.0 and locked.yaw_gain < 1.2


def test_straight_line_matches_the_kinematic_model_s_limits():
    dynamic = mv.straight_line(VehicleParams())
    kinematic = mv.straight_line(VehicleParams(model="kinematic"))
    assert dynamic.braking_100_to_0_m == pytest.approx(kinematic.braking_100_to_0_m, rel=0.05)
    # the rear tyres slip a little under power: a bit slower off the line
    assert dynamic.zero_to_100_s == pytest.approx(kinematic.zero_to_100_s, rel=0.15)


def test_wheels_spin_under_power_and_lock_under_braking():
    model = VehicleModel(VehicleParams())
    state = VehicleState(0.0, 0.0, 0.0, 10.0)
    for _ in range(20):
        model.step(state, 0.0, 1.0, 0.0, 0.05)
    assert state.wheel_rear > state.wheel_front  # rear-wheel drive: the rear slips ahead
    for _ in range(3):
        model.step(state, 0.0, 0.0, 1.0, 0.05)
    rim = model.params.wheel_radius
    assert state.wheel_front * rim < state.speed  # braking: the wheels turn slower than the car
    assert state.wheel_front != state.wheel_rear


def test_a_car_sliding_sideways_keeps_its_dynamics():
    """The kinematic blend is for slow cars, not for fast ones sliding sideways."""
    model = VehicleModel(VehicleParams())
    state = VehicleState(0.0, 0.0, 0.0, 1.0, lateral_speed=8.0)
    model.step(state, 0.0, 0.0, 0.0, 0.01)
    assert abs(state.lateral_speed) > 6.0


def test_substeps_converge():
    """Halving the physics step changes a cornering trajectory by centimetres."""
    finish = []
    for dt in (0.002, 0.001):
        model = VehicleModel(VehicleParams(physics_dt=dt))
        state = VehicleState(0.0, 0.0, 0.0, 20.0)
        for _ in range(30):
            model.step(state, 0.2, 0.3, 0.0, 1 / 15)
        finish.append((state.x, state.y))
    assert math.dist(*finish) < 0.05
