"""The gymnasium env over every registered id, and the four termination schemes."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lkbench
from lkbench.agents.scripted import LATERAL_MARGIN, CenterlineDriver, make_policy, scripted_policy
from lkbench.core.errors import InputError
from lkbench.run.evaluation import run_episode
from lkbench.scenario import bundled_names
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.rewards import reward_function
from lkbench.testing import assert_deterministic, run_scripted

IDS = lkbench.register_envs()


def test_registration_is_idempotent_and_covers_every_bundled_scenario():
    assert lkbench.register_envs() == IDS
    assert {lkbench.env_id(n) for n in bundled_names()} == set(IDS)
    assert "lkbench/Racetrack-v4" in IDS
    assert "lkbench/Racetrack-v3" in gym.registry  # the kinematic model's, kept


@pytest.mark.parametrize("env_id", IDS)
def test_env_checker(env_id):
    env = gym.make(env_id).unwrapped
    check_env(env, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("name", bundled_names())
def test_same_seed_same_actions_same_observations(name):
    assert_deterministic(name)


def test_make_takes_termination_features_and_reward():
    env = gym.make("lkbench/Racetrack-v4", termination="stuck", features="paper", reward="forward")
    obs, info = env.reset(seed=1)
    assert obs.shape == (2,)
    assert env.unwrapped.termination.name == "stuck"
    assert set(info) == {"scr", "termination"}
    for _ in range(5):
        _, reward, _, _, info = env.step(np.array([0.2, 1.0, 0.0], dtype=np.float32))
        st = info["scr"]  # forward: speedX cos(angle) / 100, not progress's charges
        assert reward == pytest.approx(st.speedX * np.cos(st.angle) / 100.0)
    assert reward != pytest.approx(reward_function("progress")(st, np.zeros(3)))
    env.close()


def test_gymnasium_time_limit_names_its_cause():
    env = gym.make("lkbench/Racetrack-v4", max_episode_steps=7)
    env.reset(seed=0)
    for step in range(1, 8):
        _, _, terminated, truncated, info = env.step(np.array([0.0, 0.5, 0.0], dtype=np.float32))
        assert not terminated
        assert (truncated, info["termination"]) == (
            (True, "time-limit") if step == 7 else (False, None)
        )
    env.close()


@pytest.mark.parametrize(
    "features,size", [("paper", 2), ("lane", 23), ("scr29", 29), ("scr65", 65)]
)
def test_feature_sets(features, size):
    env = LaneKeepingEnv("racetrack", features=features)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (size,) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)


def test_unknown_names_fail_at_construction():
    with pytest.raises(ValueError, match="unknown termination scheme 'bogus'"):
        LaneKeepingEnv("racetrack", termination="bogus")
    with pytest.raises(ValueError, match="unknown feature set"):
        LaneKeepingEnv("racetrack", features="pixels")


def test_nan_action_is_rejected_with_the_step():
    env = LaneKeepingEnv("racetrack")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN or infinity at step 0"):
        env.step(np.array([np.nan, 0.0, 0.0]))


def test_centerline_driver_laps_racetrack_and_stays_on_track():
    env = LaneKeepingEnv("racetrack", termination="none", max_steps=3000)
    result = run_scripted(env, "centerline")
    assert result.summary["laps"] >= 2
    assert result.max_abs_track_pos < 1.0
    assert result.summary["cause"] == "time-limit"


@pytest.mark.parametrize("name", bundled_names())
def test_centerline_driver_laps_every_bundled_scenario(name):
    env = LaneKeepingEnv(name, termination="out-of-track", max_steps=600)
    result = run_scripted(env, "centerline")
    assert result.summary["laps"] >= 1, result.summary
    assert result.summary["cause"] == "time-limit"


@pytest.mark.parametrize("name", bundled_names())
def test_scr_example_driver_laps_every_bundled_scenario_on_the_road(name):
    """SCR's SimpleDriver reads SCR sensors only: mirrored beams would steer it off."""
    beams = scripted_policy("scr-simple").beams_deg
    env = LaneKeepingEnv(name, termination="out-of-track", max_steps=1200, beams_deg=beams)
    result = run_scripted(env, "scr-simple")
    env.close()
    assert result.summary["laps"] >= 1, result.summary
    assert result.max_abs_track_pos < 1.0
    assert result.summary["cause"] == "time-limit"


@pytest.mark.parametrize(
    ("beams", "message"),
    [
        (list(range(18)), "SCR has 19 rangefinders, got 18 angles"),
        ([0.0] * 18 + [190.0], "angle 18 is 190 degrees, outside SCR's \\[-180, 180\\]"),
        ([0.0] * 18 + [float("nan")], "angle 18 is nan: rangefinder angles must be finite"),
        (["left"] * 19, "rangefinder angles must be numbers"),
    ],
)
def test_bad_beam_angles_fail_at_construction(beams, message):
    with pytest.raises(ValueError, match=f"beams_deg: {message}"):
        LaneKeepingEnv("racetrack", beams_deg=beams)


@pytest.mark.slow
def test_beam_angles_need_no_order():
    """SCR requires nothing of the order of a client's angles; neither does lkbench."""
    env = LaneKeepingEnv("racetrack", beams_deg=[90.0 - 10.0 * k for k in range(19)])
    _, info = env.reset(seed=0)
    reference = LaneKeepingEnv("racetrack")
    _, ref = reference.reset(seed=0)
    np.testing.assert_allclose(info["scr"].track, ref["scr"].track[::-1])


def test_full_throttle_slides_off_the_track():
    env = LaneKeepingEnv("racetrack", termination="none", max_steps=600)
    result = run_scripted(env, "full-throttle")
    assert result.max_abs_track_pos > 1.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_policy_ends_out_of_track(seed):
    env = LaneKeepingEnv("racetrack", termination="out-of-track")
    result = run_scripted(env, "random", seed=seed)
    assert result.summary["cause"] == "out-of-track"
    assert result.summary["return"] < 0


def _drive(env: LaneKeepingEnv, policy_name: str, seed: int = 0):
    """(reward, info) of every step of one episode of a scripted policy."""
    policy = make_policy(policy_name, env.track, env.scenario.vehicle, seed)
    obs, info = env.reset(seed=seed)
    steps = []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs, info["scr"]))
        steps.append((reward, info))
        if terminated or truncated:
            return steps


def test_out_of_track_costs_only_reward_under_none():
    env = LaneKeepingEnv("racetrack", termination="none", reward="penalised", max_steps=300)
    steps = _drive(env, "full-throttle")
    off = [(r, i["scr"]) for r, i in steps if abs(i["scr"].trackPos) > 1.0]
    assert len(off) > 5, "full throttle must leave the road"
    for reward, st in off[:-1]:  # off the road, the episode goes on at the formula's price
        expected = reward_function("progress")(st, np.zeros(3)) - 1.0 - (st.speedX < 5.0)
        assert reward == pytest.approx(expected)
    assert steps[-1][1]["termination"] in ("time-limit", "horizontal")


@pytest.mark.parametrize("scheme", ["none", "stuck"])
def test_turning_horizontal_ends_an_episode_only_on_the_track(scheme):
    """SCR.md's scheme none: "the only end is the car turning horizontal/backwards on
    the track". Steering 0.3 at full throttle spins the car off racetrack's road."""
    env = LaneKeepingEnv("racetrack", termination=scheme, reward="penalised", max_steps=400)
    env.reset(seed=0)
    spun_off_road = 0
    for _ in range(400):
        _, _, terminated, truncated, info = env.step(np.array([0.3, 1.0, 0.0], dtype=np.float32))
        st = info["scr"]
        if terminated:
            assert info["termination"] != "horizontal" or abs(st.trackPos) <= 1.0
            break
        spun_off_road += abs(st.angle) >= math.pi / 2 and abs(st.trackPos) > 1.0
        if truncated:
            break
    assert spun_off_road > 10, "the car must spin off the road and drive on"


@pytest.mark.parametrize("reward,ending", [("progress", -10.0), ("penalised-end", -100.0)])
def test_leaving_the_track_ends_the_out_of_track_scheme_at_its_price(reward, ending):
    env = LaneKeepingEnv("racetrack", termination="out-of-track", reward=reward)
    steps = _drive(env, "full-throttle")
    last_reward, info = steps[-1]
    assert info["termination"] == "out-of-track" and abs(info["scr"].trackPos) > 1.0
    assert last_reward == ending
    assert all(abs(i["scr"].trackPos) <= 1.0 for _, i in steps[:-1])


def test_penalised_end_charges_every_end_but_the_time_limit():
    # the kinematic car at full lock and throttle turns horizontal on the track within
    # 200 steps (the dynamic one slides off the road first); the reward is the same
    spin = LaneKeepingEnv(
        "racetrack", termination="none", reward="penalised-end", vehicle_model="kinematic"
    )
    spin.reset(seed=0)
    for _ in range(200):
        _, reward, terminated, _, info = spin.step(np.array([1.0, 1.0, 0.0], dtype=np.float32))
        if terminated:
            break
    assert info["termination"] == "horizontal" and reward == -100.0
    stuck = LaneKeepingEnv("racetrack", termination="stuck", reward="penalised-end")
    last_reward, info = _drive(stuck, "standing")[-1]
    assert info["termination"] == "stuck" and last_reward == -100.0
    timed = LaneKeepingEnv("racetrack", termination="none", reward="penalised-end", max_steps=50)
    last_reward, info = _drive(timed, "centerline")[-1]
    assert info["termination"] == "time-limit"
    assert last_reward == pytest.approx(reward_function("penalised")(info["scr"], np.zeros(3)))


def test_noisy_sensors_have_the_scr_noise():
    """Rangefinders with 10% and opponents with 2% relative Gaussian noise; the car's
    motion is the same as without noise."""
    clean, noisy = LaneKeepingEnv("racetrack"), LaneKeepingEnv("racetrack", noisy=True)
    ratios, opponent_ratios = [], []
    for seed in range(8):
        _, a = clean.reset(seed=seed)
        _, b = noisy.reset(seed=seed)
        for _ in range(10):
            action = np.array([0.0, 0.5, 0.0], dtype=np.float32)
            _, _, _, _, a = clean.step(action)
            _, _, _, _, b = noisy.step(action)
            sa, sb = a["scr"], b["scr"]
            assert (sa.x, sa.y, sa.speedX) == (sb.x, sb.y, sb.speedX)
            seen = sa.track < 150.0  # far from the 200 m cap that clips the noise
            ratios.extend(sb.track[seen] / sa.track[seen] - 1.0)
            near = sa.opponents < 200.0
            if near.sum() == (sb.opponents < 200.0).sum():
                opponent_ratios.extend(
                    np.sort(sb.opponents[near]) / np.sort(sa.opponents[near]) - 1
                )
    assert 0.08 < np.std(ratios) < 0.12 and abs(np.mean(ratios)) < 0.02
    assert len(opponent_ratios) > 20 and 0.01 < np.std(opponent_ratios) < 0.03


@pytest.mark.parametrize("scheme", ["stuck", "out-of-track+stuck"])
def test_a_standing_car_ends_stuck_after_the_grace_period(scheme):
    env = LaneKeepingEnv("racetrack", termination=scheme)
    result = run_scripted(env, "standing")
    assert result.summary["cause"] == "stuck"
    assert result.summary["steps"] == 100


def test_stuck_numbers_are_configurable():
    env = LaneKeepingEnv("racetrack", termination="stuck", stuck_grace_steps=20)
    assert run_scripted(env, "standing").summary["steps"] == 20


def test_standing_car_is_not_stuck_under_none():
    env = LaneKeepingEnv("racetrack", termination="none", max_steps=150)
    assert run_scripted(env, "standing").summary["cause"] == "time-limit"


def test_info_carries_scr_state_every_step():
    env = LaneKeepingEnv("racetrack")
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.0, 1.0, 0.0]))
    st = info["scr"]
    assert st.track.shape == (19,) and st.opponents.shape == (36,)
    assert st.speedX > 0
    assert info["termination"] is None
    assert "trackPos" in st.as_dict()


@pytest.mark.slow
def test_an_action_outside_the_space_is_clipped_with_one_warning():
    clipped_env, reference = LaneKeepingEnv("racetrack"), LaneKeepingEnv("racetrack")
    clipped_env.reset(seed=0)
    reference.reset(seed=0)
    with pytest.warns(UserWarning, match="outside the action space") as caught:
        for _ in range(3):
            got = clipped_env.step(np.array([5.0, 3.0, -1.0]))[0]
    assert len(caught) == 1  # once per env, not every step
    for _ in range(3):
        want = reference.step(np.array([1.0, 1.0, 0.0], dtype=np.float32))[0]
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("name", ["racetrack", "sumo-oval"])
def test_contacts_with_opponents_count_once_each_as_damage(name):
    """The SCR example driver has no eye for opponents and drives into slower cars:
    each contact adds 1 to damage once, however many steps the cars stay together.
    (On the kinematic car, with which this driver is faster through racetrack's curves
    and catches the opponents; counting contacts is the backends', not the model's.)"""
    env = LaneKeepingEnv(
        name,
        max_steps=3000,
        beams_deg=scripted_policy("scr-simple").beams_deg,
        vehicle_model="kinematic",
    )
    damage, close = [], 0
    for _, info in _drive(env, "scr-simple"):
        damage.append(info["scr"].damage)
        close += info["scr"].opponents.min() < 5.0  # centres closer than a car length
    env.close()
    increments = np.diff([0.0, *damage])
    assert damage[-1] >= 2 and set(increments) <= {0.0, 1.0}
    assert damage[-1] < close / 2, "a contact lasting several steps counts once"


@pytest.mark.slow
def test_thirty_percent_above_the_grip_limit_the_car_leaves_the_road_or_spins():
    """The dynamic car entering every curve 30% faster than sqrt(mu g R): off the road
    or round; under scheme none a spin on the track ends the episode as the paper says
    (the car turned horizontal)."""
    ends = {}
    for name in bundled_names():
        env = LaneKeepingEnv(name, termination="none", max_steps=1500)
        driver = CenterlineDriver(
            env.track, env.scenario.vehicle, speed_factor=1.3 / math.sqrt(LATERAL_MARGIN)
        )
        record = run_episode(env, driver, 0)
        env.close()
        assert record.max_abs_track_pos > 1.0 or record.summary["cause"] == "horizontal", name
        ends[name] = record.summary["cause"]
    assert set(ends.values()) <= {"horizontal", "time-limit"}
    assert "horizontal" in ends.values()


def test_a_grip_band_draws_each_episodes_grip_and_the_car_feels_it():
    """Each reset draws mu uniformly from the band (the episode generator's first draw:
    the same seed, the same grip); at full throttle from standstill a car on 0.3 gets
    less far in 3 s than on 1.0 (traction-limited); bad bands are one-line errors."""
    env = LaneKeepingEnv("racetrack", grip_band=(0.8, 1.0))
    grips = [env.reset(seed=s)[1]["grip"] for s in range(20)]
    assert all(0.8 <= g <= 1.0 for g in grips) and len(set(grips)) == 20
    assert env.reset(seed=3)[1]["grip"] == grips[3]
    assert "grip" not in LaneKeepingEnv("racetrack").reset(seed=0)[1]
    raced = {}
    for mu in (0.3, 1.0):
        fixed = LaneKeepingEnv("racetrack", grip_band=(mu, mu))
        fixed.reset(seed=0)
        for _ in range(15):
            _, _, _, _, info = fixed.step(np.array([0.0, 1.0, 0.0], dtype=np.float32))
        raced[mu] = info["scr"].distRaced
    assert raced[0.3] < raced[1.0]
    for bad in ((1.0, 0.8), (0.0, 0.5), (0.5, 3.0)):
        with pytest.raises(InputError, match="grip band"):
            LaneKeepingEnv("racetrack", grip_band=bad)


def test_a_noise_band_scales_scrs_noise_per_episode():
    """A noise band turns SCR's noise on, its deviations times a factor drawn each
    episode after the grip (info["noise_scale"]); factor 0 reads as the noiseless
    sensors, and a larger factor spreads the rangefinders further from them."""
    clean = LaneKeepingEnv("racetrack")
    truth = clean.reset(seed=5)[1]["scr"].track
    spread = {}
    for factor in (0.0, 1.0, 3.0):
        env = LaneKeepingEnv("racetrack", noise_band=(factor, factor))
        _obs, info = env.reset(seed=5)
        assert info["noise_scale"] == factor
        spread[factor] = float(np.std(info["scr"].track / np.maximum(truth, 1e-9) - 1.0))
    assert spread[0.0] == 0.0 and 0.0 < spread[1.0] < spread[3.0]
    band = LaneKeepingEnv("racetrack", noise_band=(0.5, 2.0), grip_band=(0.8, 1.0))
    scales = [band.reset(seed=s)[1]["noise_scale"] for s in range(10)]
    assert all(0.5 <= f <= 2.0 for f in scales) and len(set(scales)) == 10
    with pytest.raises(InputError, match="noise band"):
        LaneKeepingEnv("racetrack", noise_band=(2.0, 1.0))
