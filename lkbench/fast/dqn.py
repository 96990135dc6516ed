"""Tiled DQN, with and without replay, for a batch of agents (SB3's DQN, batched).

Each agent follows SB3's DQN step for step (``stable_baselines3/dqn/dqn.py`` and its
off-policy loop): random actions until ``learning_starts``, then epsilon-greedy with
SB3's linear schedule; the transition is stored (an episode's end bootstraps unless
it terminated); the target network is copied every ``target_update_interval`` steps;
every ``train_freq`` steps past ``learning_starts``, ``gradient_steps`` updates on a
batch drawn uniformly from the agent's own memory: Huber loss against
``r + gamma (1 - terminated) max_a Q_target(s', a)``, gradients clipped to norm 10,
Adam. Without replay (``dqn-noreplay``) the memory holds one transition and batches
are of one, as :func:`lkbench.agents.sb3.make_dqn_noreplay` configures SB3.

What is not SB3's: the random streams (each agent draws its exploration and its
batches from its own numpy generator, and initialises its networks from its own
torch generator), so a fast-path run is another sample of the same algorithm, not a
replay of the reference run; docs/fast-path.md compares their distributions.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from lkbench.agents.params import DQNNoReplayParams, DQNParams
from lkbench.agents.tiles import ActionTiles, StateTiles
from lkbench.fast.memory import BatchMemory
from lkbench.fast.nets import CPU, BatchMLP, adam, clip_per_agent, train_if_due
from lkbench.fast.qlearn import active_tiles

#: SB3's DQN clips each update's gradients to this norm.
MAX_GRAD_NORM = 10.0
#: learning_starts of DQN without replay as lkbench.agents.sb3 configures SB3: it
#: trains from the second step on, on the transition of the step before.
NOREPLAY_LEARNING_STARTS = 1


def linear_schedule(start: float, end: float, fraction: float, done: float) -> float:
    """SB3's ``get_linear_fn`` at ``done`` (the share of the budget already trained)."""
    if done > fraction:
        return end
    return start + done * (end - start) / fraction


class EpsilonGreedy:
    """SB3 DQN's exploration for a batch of agents: a uniform action from the agent's
    own generator while warming up (``learning_starts``) or with probability epsilon
    (SB3's linear schedule), else the greedy one."""

    def __init__(self, params: Any, seeds: Sequence[int], learning_starts: int) -> None:
        self.params = params
        self.learning_starts = learning_starts
        self.actions = ActionTiles(params.steer_tiles)
        self.table = self.actions.table.astype(np.float64)
        self.rngs = [np.random.default_rng(seed) for seed in seeds]
        self.chosen = np.zeros(len(seeds), dtype=np.int64)
        """Each agent's last action, as an index into the action tiles."""

    def __call__(self, step: int, total_steps: int, greedy: Callable[[], np.ndarray]) -> np.ndarray:
        """Every agent's SCR action for step ``step`` (``greedy()`` is called only
        when some agent exploits)."""
        p = self.params
        eps = linear_schedule(
            p.exploration_initial_eps,
            p.exploration_final_eps,
            p.exploration_fraction,
            (step - 1) / total_steps,
        )
        warming = step - 1 < self.learning_starts
        best = None if warming else greedy()
        for b, rng in enumerate(self.rngs):
            if warming or rng.uniform() < eps:
                self.chosen[b] = int(rng.integers(self.actions.n))
            else:
                assert best is not None
                self.chosen[b] = int(best[b])
        return self.table[self.chosen]


class BatchDQN:
    """B DQN agents (one seed each) on B envs, as a ``BatchLearner``; their networks
    and memories on ``device``."""

    def __init__(
        self,
        feature_names: tuple[str, ...],
        params: DQNParams | DQNNoReplayParams,
        seeds: Sequence[int],
        device: torch.device = CPU,
    ) -> None:
        self.params = params
        self.seeds = list(seeds)
        self.device = device
        self.replay = isinstance(params, DQNParams)
        self.buffer_size = params.buffer_size if isinstance(params, DQNParams) else 1
        self.batch_size = params.batch_size if isinstance(params, DQNParams) else 1
        self.learning_starts = (
            params.learning_starts if isinstance(params, DQNParams) else NOREPLAY_LEARNING_STARTS
        )
        self.train_freq = params.train_freq if isinstance(params, DQNParams) else 1
        self.gradient_steps = params.gradient_steps if isinstance(params, DQNParams) else 1
        self.explore = EpsilonGreedy(params, self.seeds, self.learning_starts)
        self.actions = self.explore.actions
        self.feature_names = feature_names
        self._states = (
            StateTiles(
                feature_names, params.inputs, params.tiles, params.tilings, params.table_size
            )
            if params.observation == "tiles"
            else None
        )
        self._coding = self._states.arrays() if self._states is not None else ()
        inputs = params.table_size if self._states is not None else len(feature_names)
        sizes = [inputs, *params.net_arch, self.actions.n]
        self.q_net = BatchMLP(sizes, self.seeds, device=device)
        self.q_target = BatchMLP(sizes, self.seeds, device=device)
        self.q_target.copy_from(self.q_net)
        self.optimizer = adam(self.q_net.parameters(), params.learning_rate)
        batch = len(self.seeds)
        # action tile indices
        self.memory = BatchMemory(batch, self.buffer_size, inputs, 1, device)
        self._current = torch.zeros(batch, inputs, device=device)
        self._step = 0

    # --- inputs ------------------------------------------------------------------------

    def encode(self, obs: np.ndarray, device: torch.device | None = None) -> torch.Tensor:
        """The network's input of observations: the features, or the binary tiles; on
        ``device`` (None: the learner's)."""
        device = self.device if device is None else device
        if self._states is None:  # a copy: the env's buffer is overwritten by its next step
            return torch.tensor(np.asarray(obs, dtype=np.float32), device=device)
        index = active_tiles(obs, self._coding, self.params.tilings)
        out = torch.zeros(obs.shape[0], self.params.table_size, device=device)
        out.scatter_(1, torch.as_tensor(index, device=device), 1.0)
        return out

    # --- the BatchLearner interface --------------------------------------------------

    def begin(self, obs: np.ndarray) -> None:
        self._current = self.encode(obs)

    def act(self, step: int, total_steps: int) -> np.ndarray:
        self._step = step
        return self.explore(step, total_steps, self._greedy)

    def _greedy(self) -> np.ndarray:
        with torch.no_grad():
            q = self.q_net(self._current.unsqueeze(1)).squeeze(1)
            return q.argmax(dim=1).cpu().numpy()

    def learn(
        self, obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray
    ) -> None:
        next_input = self.encode(obs)
        self.memory.add(self._current, self.explore.chosen[:, None], reward, terminated, next_input)
        self._current = next_input
        step = self._step
        if step % max(self.params.target_update_interval, 1) == 0:
            self.q_target.copy_from(self.q_net)
        train_if_due(step, self.learning_starts, self.train_freq, self.gradient_steps, self._train)

    def _train(self) -> None:
        obs, tiles, rew, done, nxt = self.memory.sample(self.explore.rngs, self.batch_size)
        with torch.no_grad():
            best_next = self.q_target(nxt).max(dim=2).values
            target = rew + (1.0 - done) * self.params.gamma * best_next
            kept = self.q_net.forward_kept(obs)
            chosen = tiles.long()  # B x N x 1: each row's action
            current = kept[-1].gather(2, chosen).squeeze(-1)
            # each agent's mean Huber loss; their sum has each agent's gradient
            loss = torch.nn.functional.smooth_l1_loss(current, target, reduction="none")
            if not torch.isfinite(loss.mean(1).sum()):
                raise FloatingPointError("a DQN loss is not finite")
            self.q_net.set_gradients(kept, huber_gradient(kept[-1], chosen, current, target))
        clip_per_agent(self.q_net.tensors, MAX_GRAD_NORM)
        self.optimizer.step()

    def restart(self, b: int, obs: np.ndarray) -> None:
        self._current[b] = self.encode(obs[None])[0]

    def policy(self, b: int) -> Callable[[np.ndarray], np.ndarray]:
        q_net = self.q_net.agent_network(b)
        return lambda obs: self.explore.table[q_net(self.encode(obs, CPU)).argmax(dim=1).numpy()]

    def agent(self, b: int, env: gym.Env) -> Any:
        """Agent b as an SB3 DQN on ``env`` (the reference path's agent: saved as
        model.zip, loaded and evaluated as any)."""
        online, target = (
            [(w[b], bias[b]) for w, bias in zip(net.weights, net.biases, strict=True)]
            for net in (self.q_net, self.q_target)
        )
        return sb3_dqn(self.params, env, self.seeds[b], online=online, target=target)


def huber_gradient(
    q: torch.Tensor, chosen: torch.Tensor, current: torch.Tensor, target: torch.Tensor
) -> torch.Tensor:
    """The gradient at the Q-values ``q`` (B x N x actions) of the agents' summed mean
    Huber losses of ``current`` (B x N: q at each row's action, ``chosen``, B x N x 1)
    against ``target``, formed as autograd forms it, so that it rounds as autograd's (the
    mean's ``1 / N`` as its division, aten's own Huber backward, the gather's gradient
    added into zeros): :meth:`BatchMLP.set_gradients` takes it from there."""
    per_row = torch.ones_like(current) / current.shape[1]
    at_current = torch.ops.aten.smooth_l1_loss_backward(per_row, current, target, 0, 1.0)
    return torch.zeros_like(q).scatter_add_(2, chosen, at_current.unsqueeze(-1))


Layers = Sequence[tuple[Any, Any]]
"""A network's layers as (weight, bias) pairs, weights stored inputs x outputs (a
tensor or an array)."""


def sb3_dqn(params: Any, env: gym.Env, seed: int, online: Layers, target: Layers) -> Any:
    """An SB3 DQN agent on ``env`` with these online and target networks' weights: how
    every batched DQN agent becomes the reference path's (saved, loaded, evaluated)."""
    from stable_baselines3 import DQN

    from lkbench.agents.sb3 import SB3Agent, _discrete_env

    wrapped, actions, states = _discrete_env(env, params)
    model = DQN(
        "MlpPolicy",
        wrapped,
        buffer_size=1,
        learning_rate=params.learning_rate,
        gamma=params.gamma,
        policy_kwargs={"net_arch": list(params.net_arch)},
        seed=seed,
        device="cpu",
    )
    for net, layers in ((model.q_net, online), (model.q_net_target, target)):
        linears = [m for m in net.q_net if isinstance(m, torch.nn.Linear)]
        with torch.no_grad():
            for linear, (w, bias) in zip(linears, layers, strict=True):
                linear.weight.copy_(torch.as_tensor(w, device=CPU).T)
                linear.bias.copy_(torch.as_tensor(bias, device=CPU))
    return SB3Agent(model, env, actions, states)
