"""The sparse learner of DQN without replay (lkbench.fast.online_dqn) against the
arithmetic it replaces: a row brought up late against one stepped at every update,
and whole runs against the dense learner (tests/fast/test_updates.py: against SB3)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from stable_baselines3.common.logger import configure
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from lkbench.agents.builtin import BUILTINS
from lkbench.fast import online_dqn
from lkbench.fast.dqn import BatchDQN
from lkbench.fast.env import FastEnv, FastVecEnv
from lkbench.fast.learners import batch_learner
from lkbench.fast.online_dqn import BatchOnlineDQN, bring_up_all
from lkbench.task.features import feature_set

NAMES = feature_set("lane").names


def _params(**hp):
    return BUILTINS["dqn-noreplay"].hyperparameters("racetrack", hp)


def _update(learner, step, tiles, next_tiles, action, reward, terminated=None) -> None:
    """One training step of ``learner`` on the transition given by its tiles."""
    batch = tiles.shape[0]
    learner._tiles = tiles.copy()
    learner._step = step
    learner.explore.chosen[:] = action
    learner._code = lambda obs: next_tiles.copy()
    done = np.zeros(batch, bool) if terminated is None else terminated
    learner.learn(np.zeros((batch, 1)), reward, done, np.zeros(batch, bool))


@pytest.mark.parametrize("gap", [5, 50, 500, 5_000])
def test_a_row_brought_up_late_equals_a_row_stepped_at_every_update(gap):
    """Row 7 learns, then idles ``gap`` updates while the others learn, then learns
    again: brought up lazily its weights are those of a row that took every
    zero-gradient Adam step. Not to the bit: step by step, the second moment's decay
    rounds once per step (5,000 float32 roundings: about 1e-4 of it), in closed form
    once, which moves a weight by less than 1e-7 when the row learns again."""
    lazy, eager = (BatchOnlineDQN(NAMES, _params(), [3, 4]) for _ in range(2))
    rng = np.random.default_rng(gap)
    tilings = lazy.params.tilings
    busy = np.arange(100, 100 + 4 * tilings).reshape(4, tilings)
    row7 = np.array([7, *range(1000, 1000 + tilings - 1)])

    def tiles_at(step: int) -> np.ndarray:
        row = row7 if step in (2, 3, gap + 3) else busy[rng.integers(4)]
        return np.stack([row, busy[rng.integers(4)]])

    for step in range(2, gap + 5):
        tiles, nxt = tiles_at(step), busy[rng.integers(4, size=2)]
        action, reward = rng.integers(lazy.actions.n, size=2), rng.normal(size=2) * 3
        for learner in (lazy, eager):
            _update(learner, step, tiles, nxt, action, reward)
        bring_up_all(eager.net, eager.row_step, eager.updates, eager.params.learning_rate)
    assert lazy.row_step[0, 7] == gap + 2 < lazy.updates  # row 7 idled, and lagged
    assert lazy.row_step[0, 5] < lazy.updates  # so did an untouched row
    for late, stepped in zip(lazy.current_weights(), eager.current_weights(), strict=True):
        np.testing.assert_allclose(late, stepped, rtol=0, atol=1e-7)
    assert np.abs(lazy.net[0][0, 7] - _params_untrained(lazy)[0, 7]).max() > 1e-4  # it moved


def _params_untrained(learner: BatchOnlineDQN) -> np.ndarray:
    return BatchOnlineDQN(NAMES, learner.params, learner.seeds).net[0]


def test_the_benchmark_settings_take_the_sparse_learner_and_others_the_dense_one():
    assert isinstance(batch_learner("dqn-noreplay", NAMES, _params(), [0]), BatchOnlineDQN)
    for hp in ({"net_arch": [64, 64]}, {"observation": "features"}):
        assert isinstance(batch_learner("dqn-noreplay", NAMES, _params(**hp), [0]), BatchDQN)


@pytest.mark.parametrize("interval", [1, 50])
def test_the_sparse_learner_runs_as_the_dense_one(interval):
    """Four agents on the fast env of racetrack (episodes of 150 steps, so they end and
    restart), 500 steps, the target network the online one and a copy: at every step
    the two learners take the same actions, and nearly all weights stay within 1e-6.
    Not all: the two round in another order (float64 sums over the active rows against
    float32 products over all of them), and where a weight's gradients have been tiny,
    Adam's normalisation magnifies a last-bit difference (measured: up to 4e-5 by
    step 500 in about a hundred of the 530,000 weights, a seventieth of one Adam step of
    the learning rate, 3e-3), as it does between two dense runs."""
    params = _params(total_steps=500, target_update_interval=interval)
    seeds = [0, 1, 2, 3]
    dense, sparse = BatchDQN(NAMES, params, seeds), BatchOnlineDQN(NAMES, params, seeds)
    envs = [FastVecEnv("racetrack", 4, max_steps=150) for _ in range(2)]
    for env, learner in zip(envs, (dense, sparse), strict=True):
        learner.begin(env.reset(seeds).copy())
    for step in range(1, 501):
        actions = [learner.act(step, 500) for learner in (dense, sparse)]
        np.testing.assert_array_equal(actions[0], actions[1], err_msg=f"step {step}")
        for env, learner, action in zip(envs, (dense, sparse), actions, strict=True):
            obs, reward, terminated, truncated, _ = env.step(action)
            learner.learn(obs, reward, terminated, truncated)
            for b in np.flatnonzero(terminated | truncated).tolist():
                learner.restart(b, env.reset_env(b))
    layers = [p.detach().numpy() for p in (*dense.q_net.weights, *dense.q_net.biases)]
    w1, b1, w2, b2 = sparse.current_weights()
    gaps = np.concatenate(
        [np.abs(a - b).ravel() for a, b in zip((w1, w2, b1, b2), layers, strict=True)]
    )
    assert gaps.max() < 1e-4 and (gaps > 1e-6).mean() < 1e-3
    assert np.abs(w1 - _params_untrained(sparse)).max() > 1e-3  # it learned


def _one_hot(tiles: np.ndarray, size: int) -> torch.Tensor:
    out = torch.zeros(tiles.shape[0], size)
    out.scatter_(1, torch.as_tensor(tiles), 1.0)
    return out


@pytest.mark.parametrize(("interval", "max_norm"), [(1, 10.0), (7, 10.0), (1, 0.01)])
def test_the_sparse_update_is_sb3s(monkeypatch, interval, max_norm):
    """300 updates on binary tile codes (rows drawn from 40, so that rows idle and come
    back; some transitions terminal) equal SB3's DQN on the same transitions within
    1e-5: the target network the online one, a copy every 7 steps, and (a clip norm
    of 0.01) every update's gradients clipped."""
    monkeypatch.setattr(online_dqn, "MAX_GRAD_NORM", max_norm)
    params = _params(target_update_interval=interval)
    learner = BatchOnlineDQN(NAMES, params, [7])
    model = learner.agent(0, FastEnv("racetrack", max_steps=80)).model
    model.set_logger(configure(None, []))
    model.max_grad_norm = max_norm
    rng = np.random.default_rng(interval)
    pool = rng.choice(params.table_size, size=40, replace=False)
    for step in range(2, 302):
        tiles, nxt = (rng.choice(pool, size=(1, params.tilings)) for _ in range(2))
        action, reward = rng.integers(learner.actions.n, size=1), rng.normal(size=1) * 5
        terminated = rng.random(1) < 0.2
        _update(learner, step, tiles, nxt, action, reward, terminated)
        if step % interval == 0:  # SB3's _on_step, before the step's training
            model.q_net_target.load_state_dict(model.q_net.state_dict())
        done, rew = (torch.tensor(x, dtype=torch.float32)[:, None] for x in (terminated, reward))
        samples = ReplayBufferSamples(
            _one_hot(tiles, params.table_size), torch.as_tensor(action)[:, None],
            _one_hot(nxt, params.table_size), done, rew,
        )  # fmt: skip
        model.replay_buffer.sample = lambda size, env=None, s=samples: s
        model.train(gradient_steps=1, batch_size=1)
    linears = [m for m in model.q_net.q_net if isinstance(m, torch.nn.Linear)]
    w1, b1, w2, b2 = learner.current_weights()
    for (w, b), linear in zip(((w1, b1), (w2, b2)), linears, strict=True):
        np.testing.assert_allclose(w[0], linear.weight.detach().numpy().T, atol=1e-5, rtol=0)
        np.testing.assert_allclose(b[0], linear.bias.detach().numpy(), atol=1e-5, rtol=0)
    assert np.abs(w1 - _params_untrained(learner)).max() > 1e-3  # it learned
