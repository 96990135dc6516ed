"""DDAC (SB3's DDPG) and TD3 for a batch of agents, SB3's TD3 family batched.

Each agent follows SB3's off-policy loop and TD3's update (``stable_baselines3/td3``,
of which DDPG is the case of one critic, no target smoothing and no policy delay):
actions uniform in the action box until ``learning_starts``, then the actor's; in the
actor's [-1, 1] space the agent's Ornstein-Uhlenbeck noise is added (also during the
warm-up, as SB3 does) and the sum clipped; the noise restarts at every episode end.
Every ``train_freq`` steps past ``learning_starts``, ``gradient_steps`` updates on a
batch of the agent's own memory: the critics regress ``r + gamma (1 - terminated)
min_k Q_k'(s', pi'(s') + clipped noise)``; every ``policy_delay`` updates the actor
ascends Q_1 and the targets move by ``tau``. Adam for both, no gradient clipping.

As for DQN (:mod:`lkbench.fast.dqn`), the random streams are each agent's own, so a
run is another sample of the algorithm, not a replay of SB3's.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from lkbench.agents.params import DDACParams, TD3Params
from lkbench.fast.memory import BatchMemory
from lkbench.fast.nets import CPU, BatchMLP, adam, copy_into, train_if_due
from lkbench.task.env import ACTION_HIGH, ACTION_LOW

LOW = ACTION_LOW.astype(np.float64)
HIGH = ACTION_HIGH.astype(np.float64)


def copied(obs: np.ndarray, device: torch.device = CPU) -> torch.Tensor:
    """Observations as a tensor of their own on ``device``: the env's buffer is
    overwritten by the next step (``torch.as_tensor`` would share it, and every stored
    transition would then hold the next state twice)."""
    return torch.tensor(np.asarray(obs, dtype=np.float32), device=device)


def scale(action: np.ndarray) -> np.ndarray:
    """SB3's ``scale_action``: the action box -> [-1, 1]."""
    return 2.0 * (action - LOW) / (HIGH - LOW) - 1.0


def unscale(scaled: np.ndarray, low: np.ndarray = LOW, high: np.ndarray = HIGH) -> np.ndarray:
    """SB3's ``unscale_action``: [-1, 1] -> the action box (float64 bounds: the
    learner's exploring actions)."""
    return low + 0.5 * (scaled + 1.0) * (high - low)


def predicted(scaled: torch.Tensor) -> np.ndarray:
    """A deterministic actor's output as SB3's ``predict`` returns it: unscaled in
    float32, with the float32 bounds of the action space."""
    return unscale(scaled.cpu().numpy(), ACTION_LOW, ACTION_HIGH)


class BatchTD3:
    """B DDAC or TD3 agents (one seed each) on B envs, as a ``BatchLearner``; their
    networks and memories on ``device``."""

    def __init__(
        self,
        feature_names: tuple[str, ...],
        params: DDACParams,
        seeds: Sequence[int],
        device: torch.device = CPU,
    ) -> None:
        self.params = params
        self.seeds = list(seeds)
        self.device = device
        td3 = isinstance(params, TD3Params)
        self.policy_delay = 2 if td3 else 1
        self.target_noise, self.noise_clip = (0.2, 0.5) if td3 else (0.0, 0.0)
        self.algo = "td3" if td3 else "ddac"
        inputs, arch = len(feature_names), list(params.net_arch)
        self.feature_names = feature_names
        actor = [inputs, *arch, 3]
        self.actor = BatchMLP(actor, self.seeds, out_activation="tanh", device=device)
        self.actor_target = BatchMLP(actor, self.seeds, out_activation="tanh", device=device)
        self.actor_target.copy_from(self.actor)
        critic_seeds = [[s * 7919 + 1 + k for s in self.seeds] for k in range(2 if td3 else 1)]
        critic_sizes = [inputs + 3, *arch, 1]
        self.critics = [BatchMLP(critic_sizes, seeds, device=device) for seeds in critic_seeds]
        self.critic_targets = [
            BatchMLP(critic_sizes, seeds, device=device) for seeds in critic_seeds
        ]
        for copy, critic in zip(self.critic_targets, self.critics, strict=True):
            copy.copy_from(critic)
        lr = params.learning_rate
        self.actor_opt = adam(self.actor.parameters(), lr)
        critic_params = [p for c in self.critics for p in c.parameters()]
        self.critic_opt = adam(critic_params, lr)
        self._rngs = [np.random.default_rng(seed) for seed in self.seeds]
        batch, size = len(self.seeds), params.buffer_size
        self.memory = BatchMemory(batch, size, inputs, 3, device)
        self._updates = 0
        self._current = torch.zeros(batch, inputs, device=device)
        self._noise = np.zeros((batch, 3))
        self._sigma = np.asarray(params.noise_sigma, dtype=np.float64)
        self._scaled = np.zeros((batch, 3))
        self._step = 0

    def begin(self, obs: np.ndarray) -> None:
        self._current = copied(obs, self.device)

    def _ou(self) -> np.ndarray:
        """Every agent's next Ornstein-Uhlenbeck noise (SB3's, dt = 1)."""
        draws = np.stack([rng.normal(size=3) for rng in self._rngs])
        self._noise += -self.params.noise_theta * self._noise + self._sigma * draws
        return self._noise

    def act(self, step: int, total_steps: int) -> np.ndarray:
        self._step = step
        if step - 1 < self.params.learning_starts:
            raw = np.stack([rng.uniform(LOW, HIGH) for rng in self._rngs])
        else:
            with torch.no_grad():
                out = self.actor(self._current.unsqueeze(1)).squeeze(1).cpu().numpy()
            raw = unscale(out.astype(np.float64))
        self._scaled = np.clip(scale(raw) + self._ou(), -1.0, 1.0)
        return unscale(self._scaled)

    def learn(
        self, obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray
    ) -> None:
        next_input = copied(obs, self.device)
        self.memory.add(self._current, self._scaled, reward, terminated, next_input)
        self._current = next_input
        for b in np.flatnonzero(terminated | truncated):
            self._noise[b] = 0.0  # SB3 resets the noise of an env whose episode ended
        p = self.params
        train_if_due(self._step, p.learning_starts, p.train_freq, p.gradient_steps, self._train)

    def _train(self) -> None:
        """One update of every agent, its gradients by :class:`BatchMLP`'s own
        backward passes (autograd's operations, without its graph)."""
        p = self.params
        obs, act, rew, done, nxt = self.memory.sample(self._rngs, p.batch_size)
        with torch.no_grad():
            noise = torch.zeros_like(act)
            if self.target_noise > 0:  # TD3's target smoothing, each agent's own draws
                draws = np.stack([rng.normal(size=act.shape[1:]) for rng in self._rngs])
                noise = torch.as_tensor(
                    draws * self.target_noise, dtype=torch.float32, device=self.device
                )
                noise = noise.clamp(-self.noise_clip, self.noise_clip)
            next_act = (self.actor_target(nxt) + noise).clamp(-1.0, 1.0)
            next_in = torch.cat([nxt, next_act], dim=2)
            next_q = functools.reduce(torch.minimum, [t(next_in) for t in self.critic_targets])
            target = rew + (1.0 - done) * p.gamma * next_q.squeeze(-1)
            set_critic_gradients(self.critics, torch.cat([obs, act], dim=2), target)
            self.critic_opt.step()
            self._updates += 1
            if self._updates % self.policy_delay == 0:
                self._update_actor(obs)

    def _update_actor(self, obs: torch.Tensor) -> None:
        """The actor ascends its first critic's value (loss: minus its mean); the
        targets follow by ``tau``."""
        actor_kept = self.actor.forward_kept(obs)
        critic_kept = self.critics[0].forward_kept(torch.cat([obs, actor_kept[-1]], dim=2))
        q = critic_kept[-1]
        if not torch.isfinite(q.mean(1).sum()):
            raise FloatingPointError(f"a {self.algo} loss is not finite")
        at_input = self.critics[0].input_gradient(
            critic_kept, torch.full_like(q, -1.0 / q.shape[1])
        )
        self.actor.set_gradients(actor_kept, at_input[..., obs.shape[2] :])
        self.actor_opt.step()
        for copy, net in zip(self.critic_targets, self.critics, strict=True):
            copy.copy_from(net, self.params.tau)
        self.actor_target.copy_from(self.actor, self.params.tau)

    def restart(self, b: int, obs: np.ndarray) -> None:
        self._current[b] = copied(obs, self.device)

    def policy(self, b: int) -> Callable[[np.ndarray], np.ndarray]:
        actor = self.actor.agent_network(b)
        return lambda obs: predicted(actor(copied(obs)))

    def agent(self, b: int, env: gym.Env) -> Any:
        """Agent b as an SB3 DDPG/TD3 on ``env`` (saved as model.zip, loaded and
        evaluated by the reference path as any)."""
        from stable_baselines3 import DDPG, TD3

        from lkbench.agents.sb3 import SB3Agent

        cls = TD3 if self.algo == "td3" else DDPG
        model = cls(
            "MlpPolicy", env, buffer_size=1, learning_rate=self.params.learning_rate,
            gamma=self.params.gamma, tau=self.params.tau, seed=self.seeds[b], device="cpu",
            policy_kwargs={"net_arch": list(self.params.net_arch)},
        )  # fmt: skip
        policy = model.policy
        copy_into(policy.actor.mu, self.actor, b)
        copy_into(policy.actor_target.mu, self.actor_target, b)
        copy_critics(policy, self.critics, self.critic_targets, b)
        return SB3Agent(model, env, None)


def copy_critics(
    policy: Any, critics: Sequence[BatchMLP], targets: Sequence[BatchMLP], b: int
) -> None:
    """Agent b's critics and their targets into an SB3 TD3-family or SAC policy."""
    for k, (critic, target) in enumerate(zip(critics, targets, strict=True)):
        copy_into(policy.critic.q_networks[k], critic, b)
        copy_into(policy.critic_target.q_networks[k], target, b)


def set_critic_gradients(
    critics: Sequence[BatchMLP], inputs: torch.Tensor, target: torch.Tensor, weight: float = 1.0
) -> None:
    """The critics' gradients of ``weight`` x the sum of their mean squared errors
    against ``target`` (B x N), by their own backward passes (SB3's critic loss: TD3's
    weight 1, SAC's 1/2). The loss's gradient at each output is written as autograd
    forms it (``grad * (2 * error)``, grad the weight over N), so that its rounding is
    autograd's too."""
    for critic in critics:
        kept = critic.forward_kept(inputs)
        error = kept[-1].squeeze(-1) - target
        critic.set_gradients(kept, (2.0 * error * (weight / target.shape[1])).unsqueeze(-1))
