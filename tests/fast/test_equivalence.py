"""The fast path against the reference path (real highway-env, real libsumo).

Without opponents the two compute the same numbers operation for operation: every
SCR state, observation, reward and end of an episode is equal, bit for bit. With
opponents they differ by design (IDM followers on the Track's lanes against SUMO's
Krauss; on highway-env's roads highway-env's controlled bicycles and collision
response in the Track's frame, without its lane changes): docs/fast-path.md. An agent
that does not sense the opponents meets the difference only where a contact moves
its car, which only highway-env's collision response does, on both paths.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lkbench import scenario as scenario_io
from lkbench.agents.scripted import LaneOnlyDriver, make_policy
from lkbench.core.errors import InputError
from lkbench.fast.env import FastEnv, FastVecEnv
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.features import FEATURE_SETS
from lkbench.task.rewards import REWARDS
from lkbench.task.termination import TERMINATIONS

STEPS = 400


def _alone(name: str):
    """The bundled scenario without its opponents."""
    sc = scenario_io.load(name)
    return dataclasses.replace(sc, opponents=dataclasses.replace(sc.opponents, count=0))


def _drive(env, policy, seed: int, steps: int, actions=None):
    """(obs, reward, terminated, truncated, info) of every step of one episode."""
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, False, False, info)]
    for k in range(steps):
        action = policy.act(obs, info["scr"]) if actions is None else actions[k]
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return out


def _assert_same(reference, fast):
    assert len(reference) == len(fast)
    for k, (a, b) in enumerate(zip(reference, fast, strict=True)):
        assert np.array_equal(a[0], b[0]), f"observation of step {k}"
        assert a[1:4] == b[1:4], f"reward or end of step {k}"
        assert a[4]["scr"] == b[4]["scr"], f"SCR state of step {k}"
        assert a[4]["termination"] == b[4]["termination"], f"cause of step {k}"


@pytest.mark.parametrize("name", scenario_io.bundled_names())
def test_the_centerline_driver_drives_the_same_trajectory_on_both_paths(name):
    sc = _alone(name)
    runs = []
    for env in (LaneKeepingEnv(sc), FastEnv(sc)):
        policy = make_policy("centerline", env.track, env.scenario.vehicle, 0)
        runs.append(_drive(env, policy, 1_000_000, STEPS))
    _assert_same(*runs)


@pytest.mark.parametrize("scheme", sorted(TERMINATIONS))
@pytest.mark.parametrize("reward", sorted(REWARDS))
def test_rewards_and_schemes_end_and_pay_the_same(scheme, reward):
    """Random actions (they leave the road, spin and stop): every scheme's ends and
    every reward's values, step for step."""
    actions = np.random.default_rng(7).uniform([-1, 0, 0], [1, 1, 0.3], size=(STEPS, 3))
    runs = [
        _drive(cls(_alone("racetrack"), termination=scheme, reward=reward), None, 3, STEPS, actions)
        for cls in (LaneKeepingEnv, FastEnv)
    ]
    _assert_same(*runs)


@pytest.mark.parametrize("features", sorted(FEATURE_SETS))
def test_every_feature_set_observes_the_same(features):
    actions = np.random.default_rng(1).uniform([-0.3, 0.3, 0], [0.3, 1, 0], size=(200, 3))
    runs = [
        _drive(cls(_alone("sumo-oval"), features=features), None, 5, 200, actions)
        for cls in (LaneKeepingEnv, FastEnv)
    ]
    _assert_same(*runs)


def test_envs_of_a_batch_are_independent():
    """Env e of a batch of three steps as a batch of one with the same seed and actions."""
    rng = np.random.default_rng(0)
    actions = rng.uniform([-1, 0, 0], [1, 1, 1], size=(150, 3, 3))
    batch = FastVecEnv("racetrack", 3)
    batch.reset([10, 11, 12])
    singles = [FastVecEnv("racetrack", 1) for _ in range(3)]
    for e, single in enumerate(singles):
        single.reset([10 + e])
    for step in actions:
        obs, reward, *_ = batch.step(step)
        for e, single in enumerate(singles):
            one_obs, one_reward, *_ = single.step(step[e : e + 1])
            assert np.array_equal(obs[e], one_obs[0]) and reward[e] == one_reward[0]


def test_opponents_start_where_the_reference_backend_puts_them():
    """Seeded placement draws from the env's generator in the backend's order (on a
    curve, SUMO's lane shapes lie up to 0.2 m from the Track's offset lines)."""
    for name, tolerance in (("racetrack", 0.05), ("sumo-oval", 0.3)):
        reference, fast = LaneKeepingEnv(name), FastEnv(name)
        reference.reset(seed=42)
        fast.reset(seed=42)
        expected = np.array(reference.backend.opponents())
        assert np.allclose(np.array(fast.batch.opponents(0)), expected, atol=tolerance), name
        reference.close()


def test_the_kinematic_model_stays_on_the_reference_path():
    sc = scenario_io.load("racetrack")
    kinematic = dataclasses.replace(sc, vehicle=dataclasses.replace(sc.vehicle, model="kinematic"))
    with pytest.raises(InputError, match="dynamic vehicle model only"):
        FastEnv(kinematic)


@pytest.mark.parametrize("name", ["racetrack", "sumo-oval"])
def test_a_grip_band_draws_the_same_grips_and_drives_the_same(name):
    """Each episode's grip is the episode generator's first draw on both paths (SUMO's
    seed draw after it): three episodes of one env, the same grips and the same steps."""
    sc = _alone(name)
    runs, grips = [], []
    for env in (LaneKeepingEnv(sc, grip_band=(0.6, 0.8)), FastEnv(sc, grip_band=(0.6, 0.8))):
        policy = make_policy("centerline", env.track, env.scenario.vehicle, 0)
        episodes = [_drive(env, policy, seed, 150) for seed in (7, None, None)]
        runs.append([step for episode in episodes for step in episode])
        grips.append([episode[0][4]["grip"] for episode in episodes])
    assert grips[0] == grips[1] and len(set(grips[0])) == 3
    assert all(0.6 <= g <= 0.8 for g in grips[0])
    _assert_same(*runs)


def _first_contact(run) -> int:
    return next(k for k, step in enumerate(run) if step[4]["scr"].damage > 0)


def _first_apart(a, b) -> int | None:
    return next(
        (k for k, (x, y) in enumerate(zip(a, b, strict=False)) if not np.array_equal(x[0], y[0])),
        None,
    )


def test_traffic_moves_the_ego_on_highway_env_roads_only():
    """No reward or scheme reads contacts, so traffic changes a lane-only agent's
    episode only by moving its car. SUMO moves no car at a contact and neither does the
    fast path on SUMO's scenarios: with the opponents, the two paths' episodes are one
    episode. highway-env's collision response pushes the ego, on both paths: each
    episode parts from the same episode without opponents at its first contact, the
    two contacts come within two steps of each other (the opponents drive within
    centimetres of each other), and the push spins the car on both."""
    seed, steps = 1_000_001, 1500
    sumo = scenario_io.load("sumo-oval")
    on_sumo, fast = (
        _drive(env, LaneOnlyDriver(), seed, steps) for env in (LaneKeepingEnv(sumo), FastEnv(sumo))
    )
    _first_contact(on_sumo)  # there is one
    assert len(on_sumo) == len(fast) and _first_apart(on_sumo, fast) is None
    assert [s[1:4] for s in on_sumo] == [s[1:4] for s in fast]
    racetrack = scenario_io.load("racetrack")
    pushed, alone, fast = (
        _drive(env, LaneOnlyDriver(), seed, steps)
        for env in (
            LaneKeepingEnv(racetrack),
            LaneKeepingEnv(_alone("racetrack")),
            FastEnv(racetrack),
        )
    )
    on_reference, on_fast = _first_contact(pushed), _first_contact(fast)
    assert abs(on_reference - on_fast) <= 2
    assert _first_apart(pushed, alone) in (on_reference, on_reference + 1)
    assert _first_apart(fast, alone) in (on_fast, on_fast + 1)
    assert pushed[-1][4]["termination"] == fast[-1][4]["termination"] == "horizontal"
    assert len(alone) > 1.5 * max(len(pushed), len(fast))
    assert abs(len(pushed) - len(fast)) < 0.05 * len(pushed)


def test_opponents_on_highway_env_roads_drive_as_highway_env_drives_them():
    """highway-env's IDM vehicles are bicycles steered by its lateral controller, which
    cuts curves by a few decimetres; the fast path's opponents on highway-env's roads
    are the same vehicle, measured on the Track instead of highway-env's lanes. With
    the ego parked, over 40 s (three of racetrack's curves), the two opponents stay
    within 0.3 m of each other (0.26 m where the Track's polyline has a kink between
    two road edges) and end within 0.1 m."""
    reference, fast = LaneKeepingEnv("racetrack"), FastEnv("racetrack")
    reference.reset(seed=1_000_001)
    fast.reset(seed=1_000_001)
    parked = np.array([0.0, 0.0, 1.0], dtype=np.float32)
    apart = []
    for _ in range(200):
        reference.step(parked)
        fast.step(parked)
        (rx, ry), (fx, fy, _) = reference.backend.opponents()[0], fast.batch.opp_xy[0, 0]
        apart.append(math.hypot(rx - fx, ry - fy))
    assert max(apart) < 0.3 and apart[-1] < 0.1
    reference.close()
