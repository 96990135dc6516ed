"""The batched learners step for step against SB3's: given the same weights, the same
batch and the same random numbers, one agent of a batch acts and updates as SB3's
algorithm does (to float rounding), so the paths can differ only by their random
streams and their envs (which tests/fast/test_equivalence.py compares)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch
from stable_baselines3.common.logger import configure
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from lkbench.agents.builtin import BUILTINS
from lkbench.fast.dqn import BatchDQN
from lkbench.fast.env import FastEnv
from lkbench.fast.learners import batch_learner
from lkbench.fast.nets import BatchMLP
from lkbench.task.features import feature_set

NAMES = feature_set("lane").names


def _pair(algo: str, make: Any = batch_learner) -> tuple[Any, Any, FastEnv]:
    """A batch of one agent and the SB3 model it exports (the same weights)."""
    params = BUILTINS[algo].hyperparameters("racetrack", {})
    learner = make(algo, NAMES, params, [7])
    env = FastEnv("racetrack", max_steps=80)
    model = learner.agent(0, env).model
    model.set_logger(configure(None, []))
    return learner, model, env


def _linears(module: torch.nn.Module) -> list[torch.nn.Linear]:
    return [m for m in module.modules() if isinstance(m, torch.nn.Linear)]


def _gap(batch: BatchMLP, module: torch.nn.Module) -> float:
    """Largest difference between agent 0's weights and an SB3 network's."""
    pairs = zip(batch.weights, batch.biases, _linears(module), strict=True)
    return max(
        max((w[0].T - lin.weight).abs().max().item(), (b[0] - lin.bias).abs().max().item())
        for w, b, lin in pairs
    )


def _size(learner: Any) -> int:
    """The learner's batch size (DQN without replay: 1)."""
    return int(getattr(learner, "batch_size", None) or learner.params.batch_size)


def _feed(learner: Any, model: Any, rng: np.random.Generator, tiles: int = 0) -> None:
    """The same random batch for both memories' next draw (``tiles``: discrete actions,
    indices below it; else actions in SB3's [-1, 1] box)."""
    n, d = _size(learner), learner.memory.obs.shape[2]
    obs, nxt = (torch.tensor(rng.normal(size=(n, d)), dtype=torch.float32) for _ in range(2))
    if tiles:
        act = torch.tensor(rng.integers(0, tiles, size=(n, 1)), dtype=torch.float32)
    else:
        act = torch.tensor(rng.uniform(-1, 1, size=(n, 3)), dtype=torch.float32)
    rew = torch.tensor(rng.normal(size=n), dtype=torch.float32)
    done = torch.tensor(rng.integers(0, 2, size=n), dtype=torch.float32)
    batch = tuple(t[None] for t in (obs, act, rew, done, nxt))
    learner.memory.sample = lambda rngs, size: batch
    sb3_act = act.long() if tiles else act
    samples = ReplayBufferSamples(obs, sb3_act, nxt, done[:, None], rew[:, None])
    model.replay_buffer.sample = lambda size, env=None: samples


def test_a_sac_update_is_sb3s():
    """150 updates of the entropy coefficient, both critics, the actor and the targets,
    the policy's noise drawn from the same generator state. Not 200: the batched
    learner's fused Adam rounds otherwise than SB3's per-tensor Adam, and on this seed
    the two stay within 1e-7 for about 170 updates, then part (a discrete choice, which
    one not shown, turns a rounding difference into 1e-6 by update 179 and 1e-4 by 199);
    a wrong formula parts them within a few updates."""
    learner, model, _ = _pair("sac")
    rng = np.random.default_rng(0)
    for _ in range(150):
        _feed(learner, model, rng)
        state = learner._noise[0].get_state()
        learner._train()
        torch.set_rng_state(state)
        model.train(gradient_steps=1, batch_size=learner.params.batch_size)
    policy = model.policy
    heads = torch.nn.Sequential(*_linears(policy.actor.latent_pi), torch.nn.Linear(64, 6))
    with torch.no_grad():
        heads[-1].weight.copy_(torch.cat([policy.actor.mu.weight, policy.actor.log_std.weight]))
        heads[-1].bias.copy_(torch.cat([policy.actor.mu.bias, policy.actor.log_std.bias]))
    assert _gap(learner.actor, heads) < 1e-6
    for k in range(2):
        assert _gap(learner.critics[k], policy.critic.q_networks[k]) < 1e-6
        assert _gap(learner.critic_targets[k], policy.critic_target.q_networks[k]) < 1e-6
    assert learner.log_alpha[0].item() == pytest.approx(model.log_ent_coef.item(), abs=1e-6)
    assert learner.log_alpha[0].item() < -0.05  # the coefficient did move


def test_sac_explores_as_sb3_samples():
    """Past the warm-up, the batch's stochastic action is SB3's ``predict`` with
    ``deterministic=False`` from the same noise, step after step of an episode."""
    learner, model, env = _pair("sac")
    obs, _ = env.reset(seed=0)
    learner.begin(obs[None])
    for _ in range(50):
        state = learner._noise[0].get_state()
        action = learner.act(5_000, 80_000)[0]
        torch.set_rng_state(state)
        expected, _ = model.predict(obs.astype(np.float32), deterministic=False)
        np.testing.assert_allclose(action, expected, atol=1e-6)
        obs, *_ = env.step(action)
        learner.restart(0, obs)


@pytest.mark.parametrize("algo", ["ddac", "td3"])
def test_ddac_and_td3_updates_are_sb3s(algo):
    """200 updates (TD3: two critics, the policy delay, the targets every second one).
    TD3's target smoothing is turned off on both sides: each path draws its noise from
    its own stream (numpy's per agent, torch's global), the only part not compared."""
    learner, model, _ = _pair(algo)
    if algo == "td3":
        learner.target_noise = model.target_policy_noise = 0.0
    rng = np.random.default_rng(1)
    for _ in range(200):
        _feed(learner, model, rng)
        learner._train()
        model.train(gradient_steps=1, batch_size=learner.params.batch_size)
    policy = model.policy
    assert _gap(learner.actor, policy.actor.mu) < 1e-6
    assert _gap(learner.actor_target, policy.actor_target.mu) < 1e-6
    for k, critic in enumerate(learner.critics):
        assert _gap(critic, policy.critic.q_networks[k]) < 1e-6
        assert _gap(learner.critic_targets[k], policy.critic_target.q_networks[k]) < 1e-6


@pytest.mark.parametrize("algo", ["dqn", "dqn-noreplay"])
def test_dqn_updates_are_sb3s(algo):
    """200 Huber updates over the tiles' binary inputs, each agent's gradients clipped
    to norm 10 as SB3 clips one model's (with replay: batches of 64; without: of 1, the
    dense learner, which trains DQN without replay on features or deeper networks;
    tests/fast/test_online_dqn.py tests the sparse one the benchmark's settings take)."""
    learner, model, _ = _pair(algo, lambda _algo, *args: BatchDQN(*args))
    rng = np.random.default_rng(2)
    for _ in range(200):
        _feed(learner, model, rng, tiles=learner.actions.n)
        learner._train()
        model.train(gradient_steps=1, batch_size=_size(learner))
    assert _gap(learner.q_net, model.q_net.q_net) < 1e-6


@pytest.mark.parametrize("algo", ["dqn", "dqn-noreplay"])
def test_dqn_gradients_by_hand_are_autograd_s_to_the_bit(algo, monkeypatch):
    """The summed mean Huber loss written out for autograd, as SB3 writes it, against
    ``_train``'s gradients by hand: two agents, binary tile inputs, a batch of 64 rows
    (of 1 without replay), the targets' network apart from the online one."""
    from lkbench.fast import dqn

    params = BUILTINS[algo].hyperparameters("racetrack", {})
    learner = BatchDQN(NAMES, params, [3, 4])
    gen = torch.Generator().manual_seed(6)
    rows, inputs = learner.batch_size, learner.memory.obs.shape[2]
    obs, nxt = ((torch.rand(2, rows, inputs, generator=gen) < 0.01).float() for _ in range(2))
    act = torch.randint(0, learner.actions.n, (2, rows, 1), generator=gen).float()
    rew = 10.0 * torch.randn(2, rows, generator=gen)  # errors on both sides of the Huber's 1
    done = torch.randint(0, 2, (2, rows), generator=gen).float()
    monkeypatch.setattr(learner.memory, "sample", lambda rngs, size: (obs, act, rew, done, nxt))
    monkeypatch.setattr(dqn, "clip_per_agent", lambda parameters, norm: None)
    monkeypatch.setattr(learner.optimizer, "step", lambda: None)
    learner._train()
    by_hand = [p.grad for p in learner.q_net.parameters()]
    learner.q_net.zero_grad()

    with torch.no_grad():
        target = rew + (1.0 - done) * params.gamma * learner.q_target(nxt).max(dim=2).values
    current = learner.q_net(obs).gather(2, act.long()).squeeze(-1)
    huber = torch.nn.functional.smooth_l1_loss(current, target, reduction="none")
    error = (current - target).abs()
    if rows > 1:  # both branches of the Huber loss are in the batch
        assert bool((error > 1.0).any()) and bool((error < 1.0).any())
    huber.mean(1).sum().backward()
    for p, want in zip(learner.q_net.parameters(), by_hand, strict=True):
        assert torch.equal(p.grad, want)
    assert not torch.equal(by_hand[-1], torch.zeros_like(by_hand[-1]))


def test_sac_actor_gradients_by_hand_are_autograd_s_to_the_bit(monkeypatch):
    """The actor's loss ``alpha log pi - min_k Q_k`` written out for autograd, as SB3
    writes it, against ``_update_actor``'s gradients by hand (the same noise draws)."""
    from lkbench.fast import sac

    params = BUILTINS["sac"].hyperparameters("racetrack", {})
    learner = batch_learner("sac", NAMES, params, [3, 4])
    gen = torch.Generator().manual_seed(5)
    obs = torch.randn(2, 64, len(NAMES), generator=gen)
    alpha = torch.rand(2, 1, generator=gen)
    states = [g.get_state() for g in learner._noise]
    with torch.no_grad():
        pi = learner._policy(obs)
    monkeypatch.setattr(learner.actor_opt, "step", lambda: None)
    learner._update_actor(obs, pi, alpha)
    by_hand = [p.grad for p in learner.actor.parameters()]
    learner.actor.zero_grad()

    for g, state in zip(learner._noise, states, strict=True):
        g.set_state(state)
    out = learner.actor(obs)
    mu, log_std = out[..., : sac.ACTION_DIM], out[..., sac.ACTION_DIM :]
    std = log_std.clamp(sac.LOG_STD_MIN, sac.LOG_STD_MAX).exp()
    eps = torch.stack([torch.randn(mu.shape[1:], generator=g) for g in learner._noise])
    gaussian = -0.5 * (eps**2) - torch.log(std) - 0.5 * np.log(2 * np.pi)
    action = torch.tanh(mu + std * eps)
    log_prob = (gaussian - torch.log(1.0 - action**2 + sac.SQUASH_EPS)).sum(-1)
    pi_in = torch.cat([obs, action], dim=2)
    q_pi = torch.stack([c(pi_in).squeeze(-1) for c in learner.critics]).min(0).values
    parameters = list(learner.actor.parameters())
    (alpha * log_prob - q_pi).mean(1).sum().backward(inputs=parameters)
    for p, want in zip(parameters, by_hand, strict=True):
        assert torch.equal(p.grad, want)
