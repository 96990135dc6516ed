"""The vehicle models: the kinematic one's grip limit (env -v3), and what both share
(top speed, gearbox, brakes, grass). The dynamic model's validation manoeuvres are in
test_single_track.py."""

from __future__ import annotations

import math

import pytest

from lkbench.world.dynamics import G, VehicleModel, VehicleParams, VehicleState


def circle_radius(speed: float, radius_cmd: float, grip: float = 1.0) -> float:
    """The kinematic model's circle at a held speed (the dynamic car's speed cannot be
    held by assignment: its skidpad is in test_single_track.py)."""
    params = VehicleParams(grip=grip, model="kinematic")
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


@pytest.mark.parametrize("model_name", ["kinematic", "dynamic"])
def test_top_speed_and_gearbox(model_name):
    model = VehicleModel(VehicleParams(model=model_name))
    state = VehicleState(0.0, 0.0, 0.0, 0.0)
    gears = set()
    for _ in range(6000):
        model.step(state, 0.0, 1.0, 0.0, 0.05)
        gears.add(state.gear)
    # the dynamic car's rear wheels slip a little under power: 2% below the top speed
    assert state.speed == pytest.approx(
        model.top_speed(), rel=0.01 if model_name == "kinematic" else 0.03
    )
    assert gears == {1, 2, 3, 4, 5, 6}
    assert state.rpm > 1000.0


@pytest.mark.parametrize("model_name", ["kinematic", "dynamic"])
def test_brakes_stop_the_car_and_never_reverse(model_name):
    model = VehicleModel(VehicleParams(model=model_name))
    state = VehicleState(0.0, 0.0, 0.0, 30.0)
    for _ in range(200):
        model.step(state, 0.0, 0.0, 1.0, 0.05)
    assert abs(state.speed) < 1e-6
    assert state.gear == 0


@pytest.mark.parametrize(
    ("model_name", "low", "high"),
    # Kinematic: about 8 m/s, grass drag against the engine. Dynamic: the rear tyres
    # alone push (rear-wheel drive, 60% of the grip), about 5 m/s.
    [("kinematic", 6.0, 10.0), ("dynamic", 3.0, 7.0)],
)
def test_off_the_road_the_car_crawls(model_name, low, high):
    model = VehicleModel(VehicleParams(model=model_name))
    state = VehicleState(0.0, 0.0, 0.0, 30.0)
    for _ in range(400):
        model.step(state, 0.0, 1.0, 0.0, 0.05, off_road=True)
    assert low < state.speed < high
    if state.wheel_rear is not None:
        # Full throttle on grass spins the driven wheels (about 40 m/s at the rim: the
        # engine's power over what the grass transmits), never without bound.
        rim = state.wheel_rear * model.params.wheel_radius
        assert 2.0 * state.speed < rim < 60.0
