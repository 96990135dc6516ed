"""The grip-limited vehicle model."""

from __future__ import annotations

import math

import pytest

from lkbench.world.dynamics import G, VehicleModel, VehicleParams, VehicleState


def circle_radius(speed: float, radius_cmd: float, grip: float = 1.0) -> float:
    params = VehicleParams(grip=grip)
    model = VehicleModel(params)
    steer = math.atan(params.wheelbase / radius_cmd) / params.max_steer
    state = VehicleState(0.0, 0.0, 0.0, speed)
    xs, ys = [], []
    for _ in range(4000):
        model.step(state, steer, 0.0, 0.0, 0.01)
        state.speed = speed  # hold the speed: a steady circle
        xs.append(state.x)
        ys.append(state.y)
    return (max(ys) - min(ys)) / 2


def test_below_the_grip_limit_the_car_follows_the_kinematic_radius():
    assert circle_radius(speed=10.0, radius_cmd=20.0) == pytest.approx(20.0, rel=0.01)


def test_above_the_grip_limit_the_radius_grows():
    # 20 m/s on a 20 m radius needs 20 m/s^2: twice what mu = 1 gives.
    radius = circle_radius(speed=20.0, radius_cmd=20.0)
    assert radius == pytest.approx(20.0**2 / G, rel=0.01)
    assert radius > 39.0


def test_more_grip_turns_tighter():
    assert circle_radius(20.0, 20.0, grip=1.5) < circle_radius(20.0, 20.0, grip=1.0)


def test_top_speed_and_gearbox():
    model = VehicleModel(VehicleParams())
    state = VehicleState(0.0, 0.0, 0.0, 0.0)
    gears = set()
    for _ in range(6000):
        model.step(state, 0.0, 1.0, 0.0, 0.05)
        gears.add(state.gear)
    assert state.speed == pytest.approx(model.top_speed(), rel=0.01)
    assert gears == {1, 2, 3, 4, 5, 6}
    assert state.rpm > 1000.0


def test_brakes_stop_the_car_and_never_reverse():
    model = VehicleModel(VehicleParams())
    state = VehicleState(0.0, 0.0, 0.0, 30.0)
    for _ in range(200):
        model.step(state, 0.0, 0.0, 1.0, 0.05)
    assert state.speed == 0.0
    assert state.gear == 0


def test_off_the_road_the_car_crawls():
    model = VehicleModel(VehicleParams())
    state = VehicleState(0.0, 0.0, 0.0, 30.0)
    for _ in range(400):
        model.step(state, 0.0, 1.0, 0.0, 0.05, off_road=True)
    assert 6.0 < state.speed < 10.0  # about 8 m/s: grass drag against the engine
