"""The learning curve's batched evaluation against the evaluation protocol: an agent's
policy (``BatchLearner.policy``) on the episodes of one FastVecEnv gives what
``evaluate`` gives for the agent the learner exports (an SB3 model or a
QLearningAgent) on a FastEnv, number for number."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from lkbench.agents.builtin import BUILTINS
from lkbench.fast.env import FastEnv, FastVecEnv
from lkbench.fast.learners import BATCH_LEARNERS, batch_learner
from lkbench.run.batch_evaluation import evaluate_batched
from lkbench.run.evaluation import evaluate

STEPS = 400
"""Training steps before the evaluation: past every learner's warm-up, so that the
policies evaluated are learned ones, not their initial networks."""


def _trained(algo: str, scenario: str, seeds: list[int]) -> Any:
    """A batch learner of ``seeds`` after STEPS steps on the fast env of ``scenario``."""
    params = BUILTINS[algo].hyperparameters(scenario, {})
    warm = {"learning_starts": 100} if hasattr(params, "learning_starts") else {}
    params = dataclasses.replace(params, total_steps=STEPS, **warm)
    vec = FastVecEnv(scenario, len(seeds), max_steps=150)
    learner = batch_learner(algo, vec.features.names, params, seeds)
    learner.begin(vec.reset(list(seeds)).copy())
    for step in range(1, STEPS + 1):
        obs, reward, terminated, truncated, _ = vec.step(learner.act(step, STEPS))
        learner.learn(obs, reward, terminated, truncated)
        for b in np.flatnonzero(terminated | truncated):
            learner.restart(int(b), vec.reset_env(int(b)))
    return learner


def _same(a: Any, b: Any) -> bool:
    """Equal results, nan equal to nan (a car that did not move has no collision rate)."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return a == b


@pytest.mark.parametrize("algo", sorted(BATCH_LEARNERS))
def test_batched_evaluation_is_the_exported_agents(algo):
    """Every learner: three episodes side by side equal ``evaluate`` of the exported
    agent, every number of every episode (the actions are the same to the bit)."""
    learner = _trained(algo, "racetrack", [7, 8])
    vec = FastVecEnv("racetrack", 3, max_steps=250)
    env = FastEnv("racetrack", max_steps=250)
    for b in range(2):
        batched = evaluate_batched(vec, learner.policy(b))
        reference = evaluate(env, learner.agent(b, env), episodes=3)
        assert _same(batched, reference), (algo, b, batched["mean"], reference["mean"])


class _Constant:
    """A policy of one action, whatever it sees."""

    def __init__(self, action: list[float]) -> None:
        self.action = np.asarray(action, dtype=np.float32)

    def act(self, obs: np.ndarray, state: Any = None) -> np.ndarray:
        return self.action


def test_episodes_that_end_apart_are_each_their_own():
    """Under out-of-track, episode 0 steers off the road at once while the others
    drive straight on: each episode is the one ``evaluate`` drives from its seed (an
    ended episode is parked, neither stepped nor summed, while the others go on)."""
    hard, straight = _Constant([1.0, 0.3, 0.0]), _Constant([0.0, 0.3, 0.0])

    def act(obs: np.ndarray) -> np.ndarray:
        actions = np.tile(straight.action, (obs.shape[0], 1))
        actions[0] = hard.action
        return actions

    vec = FastVecEnv("racetrack", 3, termination="out-of-track", max_steps=600)
    env = FastEnv("racetrack", termination="out-of-track", max_steps=600)
    rows = evaluate_batched(vec, act)["per_episode"]
    assert _same(rows[0], evaluate(env, hard, episodes=1)["per_episode"][0])
    assert _same(rows[1:], evaluate(env, straight, episodes=3)["per_episode"][1:])
    assert rows[0]["steps"] < rows[1]["steps"] < 600, [r["steps"] for r in rows]


def test_batched_evaluation_on_sumo_geometry():
    """A SUMO track (its network built by netconvert) evaluates as the reference does."""
    learner = _trained("dqn-noreplay", "sumo-oval", [5])
    vec = FastVecEnv("sumo-oval", 2, max_steps=200)
    env = FastEnv("sumo-oval", max_steps=200)
    assert _same(
        evaluate_batched(vec, learner.policy(0)),
        evaluate(env, learner.agent(0, env), episodes=2),
    )


@pytest.mark.parametrize("algo", ["dqn", "ddac", "sac"])
def test_a_network_policy_keeps_the_weights_it_was_taken_with(algo):
    """A torch learner's policy holds copies of the agent's layers: learning on does
    not change the actions of a policy already taken (the evaluation's agent is the
    one of its curve point)."""
    learner = _trained(algo, "racetrack", [11])
    obs = np.random.default_rng(0).uniform(-1, 1, size=(5, len(FastEnv().feature_names)))
    obs = obs.astype(np.float32)
    policy = learner.policy(0)
    before = policy(obs).copy()
    for net in (getattr(learner, "q_net", None), getattr(learner, "actor", None)):
        if net is not None:
            for w in net.weights:
                w.data.add_(1.0)
    assert np.array_equal(policy(obs), before)
    assert not np.array_equal(learner.policy(0)(obs), before)
