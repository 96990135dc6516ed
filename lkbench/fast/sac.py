"""SAC for a batch of agents: SB3's SAC (``stable_baselines3/sac``) batched.

Each agent follows SB3's off-policy loop and SAC's update with SB3's defaults: actions
uniform in the action box until ``learning_starts``, then sampled from the agent's
squashed Gaussian policy (``tanh(mu + std * eps)``, log std clamped to [-20, 2]);
every ``train_freq`` steps past ``learning_starts``, ``gradient_steps`` updates on a
batch of the agent's own memory, in SB3's order: the entropy coefficient (``auto``:
``log alpha`` from 0, target entropy -3, the action's dimension) steps on
``-log alpha (log pi + target)``; the two critics regress ``r + gamma (1 -
terminated) (min_k Q_k'(s', a') - alpha log pi(a'|s'))`` with alpha as it was before
that step; the actor descends ``alpha log pi - min_k Q_k``; the targets move by
``tau`` every update. Adam for all three, no gradient clipping.

As for the other batched learners, each agent's random streams are its own (numpy's
for the warm-up and the batches, a torch generator for the policy's noise), so a run
is another sample of SAC, not a replay of SB3's; agents share no number.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple, cast

import gymnasium as gym
import numpy as np
import torch

from lkbench.agents.params import SACParams
from lkbench.fast.ddpg import (
    HIGH,
    LOW,
    copied,
    copy_critics,
    predicted,
    scale,
    set_critic_gradients,
    unscale,
)
from lkbench.fast.memory import BatchMemory
from lkbench.fast.nets import CPU, BatchMLP, adam, copy_into, train_if_due

#: SB3's clamp of the policy's log standard deviation, and the squashing's epsilon.
LOG_STD_MIN, LOG_STD_MAX, SQUASH_EPS = -20.0, 2.0, 1e-6
ACTION_DIM = 3


class PolicySample(NamedTuple):
    """A pass of the squashed Gaussian policy: its actions and log-probabilities, and
    the actor's kept pass and the terms its backward pass reads."""

    kept: list[torch.Tensor]
    log_std: torch.Tensor
    std: torch.Tensor
    eps: torch.Tensor
    action: torch.Tensor
    squash: torch.Tensor
    log_prob: torch.Tensor


class BatchSAC:
    """B SAC agents (one seed each) on B envs, as a ``BatchLearner``; their networks
    and memories on ``device``."""

    def __init__(
        self,
        feature_names: tuple[str, ...],
        params: SACParams,
        seeds: Sequence[int],
        device: torch.device = CPU,
    ) -> None:
        self.params = params
        self.seeds = list(seeds)
        self.device = device
        self.feature_names = feature_names
        inputs, arch = len(feature_names), list(params.net_arch)
        # one network for mu and log std (SB3: a shared latent, two heads)
        self.actor = BatchMLP([inputs, *arch, 2 * ACTION_DIM], self.seeds, device=device)
        critic_seeds = [[s * 7919 + 1 + k for s in self.seeds] for k in range(2)]
        critic_sizes = [inputs + ACTION_DIM, *arch, 1]
        self.critics = [BatchMLP(critic_sizes, s, device=device) for s in critic_seeds]
        self.critic_targets = [BatchMLP(critic_sizes, s, device=device) for s in critic_seeds]
        for copy, critic in zip(self.critic_targets, self.critics, strict=True):
            copy.copy_from(critic)
        batch = len(self.seeds)
        self.log_alpha = torch.nn.Parameter(torch.zeros(batch, device=device))
        self.target_entropy = -float(ACTION_DIM)
        lr = params.learning_rate
        self.actor_opt = adam(self.actor.parameters(), lr)
        critic_params = [q for c in self.critics for q in c.parameters()]
        self.critic_opt = adam(critic_params, lr)
        self.alpha_opt = adam([self.log_alpha], lr)
        self._rngs = [np.random.default_rng(seed) for seed in self.seeds]
        self._noise = [torch.Generator().manual_seed(int(s) * 104729 + 7) for s in self.seeds]
        size = params.buffer_size
        self.memory = BatchMemory(batch, size, inputs, ACTION_DIM, device)
        self._step = 0
        self._current = torch.zeros(batch, inputs, device=device)
        self._scaled = np.zeros((batch, ACTION_DIM))

    def begin(self, obs: np.ndarray) -> None:
        self._current = copied(obs, self.device)

    def _policy(self, obs: torch.Tensor) -> PolicySample:
        """Sampled squashed actions (B x N x 3, in [-1, 1]), their log-probabilities and
        what the actor's backward pass needs (no autograd: see :meth:`_update_actor`)."""
        kept = self.actor.forward_kept(obs)
        mu, log_std = kept[-1][..., :ACTION_DIM], kept[-1][..., ACTION_DIM:]
        std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX).exp()
        # each agent's own CPU generator: the same draws on every device
        draws = [torch.randn(mu.shape[1:], generator=g, device=CPU) for g in self._noise]
        eps = torch.stack(draws).to(self.device)
        u = mu + std * eps
        gaussian = -0.5 * (eps**2) - torch.log(std) - 0.5 * math.log(2 * math.pi)
        action = torch.tanh(u)
        squash = 1.0 - action**2 + SQUASH_EPS
        log_prob = (gaussian - torch.log(squash)).sum(-1)
        return PolicySample(kept, log_std, std, eps, action, squash, log_prob)

    def act(self, step: int, total_steps: int) -> np.ndarray:
        self._step = step
        if step - 1 < self.params.learning_starts:
            raw = np.stack([rng.uniform(LOW, HIGH) for rng in self._rngs])
            self._scaled = scale(raw)
        else:
            with torch.no_grad():
                action = self._policy(self._current.unsqueeze(1)).action
            self._scaled = action.squeeze(1).cpu().numpy().astype(np.float64)
        return unscale(self._scaled)

    def learn(
        self, obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray
    ) -> None:
        next_input = copied(obs, self.device)
        self.memory.add(self._current, self._scaled, reward, terminated, next_input)
        self._current = next_input
        p = self.params
        train_if_due(self._step, p.learning_starts, p.train_freq, p.gradient_steps, self._train)

    def _train(self) -> None:
        p = self.params
        obs, act, rew, done, nxt = self.memory.sample(self._rngs, p.batch_size)
        with torch.no_grad():
            pi = self._policy(obs)
        alpha = self.log_alpha.detach().exp().unsqueeze(1)  # before its own step, as SB3
        alpha_loss = -(self.log_alpha.unsqueeze(1) * (pi.log_prob + self.target_entropy))
        self.alpha_opt.zero_grad()
        alpha_loss.mean(1).sum().backward()
        self.alpha_opt.step()
        with torch.no_grad():
            following = self._policy(nxt)
            next_in = torch.cat([nxt, following.action], dim=2)
            next_q = functools.reduce(torch.minimum, [t(next_in) for t in self.critic_targets])
            target = rew + (1.0 - done) * p.gamma * (
                next_q.squeeze(-1) - alpha * following.log_prob
            )
            set_critic_gradients(self.critics, torch.cat([obs, act], dim=2), target, weight=0.5)
            self.critic_opt.step()
            self._update_actor(obs, pi, alpha)
            for copy, net in zip(self.critic_targets, self.critics, strict=True):
                copy.copy_from(net, p.tau)

    def _update_actor(self, obs: torch.Tensor, pi: PolicySample, alpha: torch.Tensor) -> None:
        """The actor descends ``alpha log pi - min_k Q_k`` (each agent's mean), its
        gradients by hand: autograd's backward operations for this loss in its order
        (the minimum's gradient to the critic it chose, the squash's and the
        Gaussian's terms, the clamp's mask, the two heads' gradients summed into
        zeros as its slices' are), so that they are its to the bit
        (tests/fast/test_updates.py)."""
        rows = obs.shape[1]
        pi_in = torch.cat([obs, pi.action], dim=2)
        kept = [c.forward_kept(pi_in) for c in self.critics]
        q_pi, chosen = torch.stack([k[-1].squeeze(-1) for k in kept]).min(0)
        if not torch.isfinite((alpha * pi.log_prob - q_pi).mean(1).sum()):
            raise FloatingPointError("a SAC loss is not finite")
        per_row = torch.full_like(q_pi, 1.0 / rows)  # the loss's gradient at each row
        at_q = torch.zeros(len(kept), *q_pi.shape, device=self.device)
        at_q.scatter_(0, chosen[None], -per_row[None])
        at_input = functools.reduce(
            torch.add,
            [
                c.input_gradient(k, at_q[i].unsqueeze(-1))
                for i, (c, k) in enumerate(zip(self.critics, kept, strict=True))
            ],
        )
        at_log_prob = (per_row * alpha).unsqueeze(-1).expand_as(pi.action)
        at_squash = -at_log_prob / pi.squash
        at_action = -at_squash * (2.0 * pi.action) + at_input[..., obs.shape[2] :]
        at_u = torch.ops.aten.tanh_backward(at_action, pi.action)
        at_std = at_u * pi.eps + (-at_log_prob) / pi.std
        in_range = (pi.log_std >= LOG_STD_MIN).logical_and_(pi.log_std <= LOG_STD_MAX)
        at_log_std = torch.where(in_range, at_std * pi.std, torch.zeros((), device=self.device))
        # mu's gradient is u's; + 0.0 as autograd's sum of the heads into zeros (-0.0 -> 0.0)
        at_out = torch.cat([at_u, at_log_std], dim=-1) + 0.0
        self.actor.set_gradients(pi.kept, at_out)
        self.actor_opt.step()

    def restart(self, b: int, obs: np.ndarray) -> None:
        self._current[b] = copied(obs, self.device)

    def policy(self, b: int) -> Callable[[np.ndarray], np.ndarray]:
        """tanh of the mean, SB3 SAC's deterministic action."""
        mean = self.actor.agent_network(b, outputs=slice(0, ACTION_DIM))
        return lambda obs: predicted(torch.tanh(mean(copied(obs))))

    def agent(self, b: int, env: gym.Env) -> Any:
        """Agent b as an SB3 SAC on ``env`` (saved as model.zip, loaded and evaluated
        by the reference path as any; deterministic actions are ``tanh(mu)``)."""
        from stable_baselines3 import SAC

        from lkbench.agents.sb3 import SB3Agent

        p = self.params
        model = SAC(
            "MlpPolicy", env, buffer_size=1, learning_rate=p.learning_rate, gamma=p.gamma,
            tau=p.tau, seed=self.seeds[b], device="cpu",
            policy_kwargs={"net_arch": list(p.net_arch)},
        )  # fmt: skip
        policy: Any = model.policy
        copy_into(policy.actor.latent_pi, self.actor, b, layers=len(self.actor.weights) - 1)
        last_w, last_b = self.actor.weights[-1][b].T, self.actor.biases[-1][b]
        with torch.no_grad():  # the last layer holds both heads: mu, then log std
            for head, rows in ((policy.actor.mu, slice(0, ACTION_DIM)),
                               (policy.actor.log_std, slice(ACTION_DIM, None))):  # fmt: skip
                head.weight.copy_(last_w[rows])
                head.bias.copy_(last_b[rows])
            cast(torch.Tensor, model.log_ent_coef).copy_(self.log_alpha[b].detach().reshape(1))
        copy_critics(policy, self.critics, self.critic_targets, b)
        return SB3Agent(model, env, None)
