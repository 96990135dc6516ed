"""RaceEnv: several cars on one track, on real highway-env roads."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lkbench.agents.scripted import make_policy
from lkbench.backends.base import GRID_GAP_M
from lkbench.core.errors import InputError
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.race import RaceEnv
from lkbench.world.track import wrap_angle

STOP = np.array([0.0, 0.0, 1.0], dtype=np.float32)


def _states(infos, cars):
    return [infos[f"car_{k}"]["scr"] for k in range(cars)]


def test_a_race_of_one_is_the_single_car_envs_episode():
    """Car 0 starts where the ego does and the generator is drawn in the same order:
    state for state, reward for reward, the same episode."""
    single, race = LaneKeepingEnv("racetrack"), RaceEnv("racetrack", cars=1)
    obs, info = single.reset(seed=3)
    _, infos = race.reset(seed=3)
    pilot = make_policy("centerline", single.track, single.scenario.vehicle, 0)
    for _ in range(200):
        action = pilot.act(obs, info["scr"])
        obs, reward, _, _, info = single.step(action)
        _, rewards, _, _, infos = race.step({"car_0": action})
        assert infos["car_0"]["scr"] == info["scr"] and rewards["car_0"] == reward
    assert info["scr"].racePos == 1


def test_pettingzoos_parallel_api_test_passes():
    from pettingzoo.test import parallel_api_test

    parallel_api_test(RaceEnv("racetrack", cars=3, max_steps=40), num_cycles=60)


def test_the_grid_is_staggered_and_every_car_sees_the_others_at_their_bearings():
    """Car k starts GRID_GAP_M behind car k - 1, one lane to its left; each car's
    opponent sectors hold the others (and the traffic) at SCR's clockwise bearings."""
    env = RaceEnv("hairpin", cars=3)  # no traffic: the sectors hold the cars only
    _, infos = env.reset(seed=0)
    states = _states(infos, 3)
    assert [s.racePos for s in states] == [1, 2, 3]
    assert [s.trackPos > 0 for s in states] == [False, True, False]  # lanes alternate
    for k, me in enumerate(states):
        expected = np.full(36, 200.0)
        for j, other in enumerate(states):
            if j == k:
                continue
            dx, dy = other.x - me.x, other.y - me.y
            bearing = wrap_angle(me.yaw - math.atan2(dy, dx))  # clockwise, SCR's
            sector = int((math.degrees(bearing) + 180.0) // 10.0) % 36
            expected[sector] = min(expected[sector], math.hypot(dx, dy))
        np.testing.assert_allclose(me.opponents, expected)
    # car 1 is behind car 0 and to its left: a rear-left sector (clockwise -180..-90)
    assert int(np.argmin(states[0].opponents)) < 9
    assert math.hypot(states[1].x - states[0].x, states[1].y - states[0].y) == pytest.approx(
        math.hypot(GRID_GAP_M, env.backend.lane_offset(0.0, 1) - env.backend.lane_offset(0.0, 0)),
        rel=0.05,
    )


def _chase(me, target) -> np.ndarray:
    """Steer at the target's centre (SCR: +1 full left), at 60% throttle."""
    bearing = wrap_angle(math.atan2(target.y - me.y, target.x - me.x) - me.yaw)
    return np.array([np.clip(bearing / 0.3, -1.0, 1.0), 0.6, 0.0], dtype=np.float32)


def test_a_contact_between_two_cars_is_one_point_of_damage_each_and_racepos_follows():
    """Car 2 (two grid places back, in car 0's lane) runs into car 0, which stands:
    one contact of the pair, one point of damage for each of the two and none for car
    1; car 2, now ahead of car 1 in the race, is second."""
    env = RaceEnv("hairpin", cars=3)
    _, infos = env.reset(seed=0)
    for _ in range(60):
        states = _states(infos, 3)
        hit = env.backend.pair_contacts.get((0, 2), 0) > 0
        chaser = STOP if hit else _chase(states[2], states[0])
        _, _, _, _, infos = env.step({"car_0": STOP, "car_1": STOP, "car_2": chaser})
    states = _states(infos, 3)
    assert env.backend.pair_contacts == {(0, 2): 1}
    assert [s.damage for s in states] == [1.0, 0.0, 1.0]
    distances = [env.race_distance(k) for k in range(3)]
    assert distances[0] > distances[2] > distances[1]
    assert [s.racePos for s in states] == [1, 3, 2]


def test_a_car_whose_scheme_ends_its_episode_leaves_the_race():
    """Under out-of-track, a car driven off the road is terminated and taken off the
    track (gone from agents and from the others' sensors); the others race on."""
    env = RaceEnv("hairpin", cars=2, termination="out-of-track")
    _, infos = env.reset(seed=0)
    off = np.array([1.0, 1.0, 0.0], dtype=np.float32)  # full left, full throttle
    for _ in range(100):
        _, _, terminations, _, infos = env.step(
            {a: off if a == "car_0" else STOP for a in env.agents}
        )
        if terminations.get("car_0"):
            break
    assert infos["car_0"]["termination"] == "out-of-track"
    assert env.agents == ["car_1"]
    _, _, _, _, infos = env.step({"car_1": STOP})
    assert np.all(infos["car_1"]["scr"].opponents == 200.0)


def test_a_race_on_sumo_and_too_many_cars_are_refused():
    with pytest.raises(InputError, match="highway backend only"):
        RaceEnv("sumo-oval", cars=2)
    with pytest.raises(InputError, match="1 to 10"):
        RaceEnv("racetrack", cars=11)
