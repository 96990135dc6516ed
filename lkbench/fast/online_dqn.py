"""Tiled DQN without replay on tile-coded states, sparse and exact, for a batch of agents.

The benchmark's DQN without replay (``lkbench/hyperparams/dqn-noreplay.yml``) is SB3's
DQN with a memory of one transition, on a binary input of ``table_size`` entries of
which ``tilings`` are ones, and one hidden layer. The dense learner
(:class:`lkbench.fast.dqn.BatchDQN`) pays three matrix products and an Adam step over
every one of the first layer's ``table_size x hidden`` weights, per agent and step,
although only the active tiles' rows have a gradient. This learner does the same
arithmetic over what it touches, in compiled code:

- the first layer's forward pass is the sum of the active rows (an index twice among
  the tiles counts once: the input is binary), its gradient is zero elsewhere;
- Adam still moves a weight whose gradient is zero (its moments decay and the bias
  corrections change), so every row records the Adam step it is current at and is
  brought up to date when next read, the missed zero-gradient steps applied in order.
  Their size falls with every step (the first moment decays faster than the square
  root of the second), so once a step moves no weight of the row in float32, none of
  the later ones would: the replay stops there and the moments' remaining decay is
  applied in closed form.

Everything else is :class:`BatchDQN`'s: SB3's schedule (train at every step past the
first, the target network copied every ``target_update_interval`` steps; 1 makes it
the online network), the Huber loss, gradients clipped to norm 10 per agent, torch's
Adam (``betas`` 0.9/0.999, ``eps`` 1e-8), the exploration, the initial weights (the
same seed gives the same network) and the SB3 model an agent exports.
tests/fast/test_online_dqn.py shows a late row equal to one stepped at every update,
updates equal SB3's, and runs equal to the dense learner's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numba import njit

from lkbench.agents.params import DQNNoReplayParams
from lkbench.agents.tiles import StateTiles
from lkbench.fast.dqn import (
    MAX_GRAD_NORM,
    NOREPLAY_LEARNING_STARTS,
    BatchDQN,
    EpsilonGreedy,
    sb3_dqn,
)
from lkbench.fast.nets import BatchMLP
from lkbench.fast.qlearn import active_tiles

#: torch.optim.Adam's defaults, which SB3's DQN uses.
BETA1, BETA2, EPS = 0.9, 0.999, 1e-8


def noreplay_learner(
    feature_names: tuple[str, ...], params: DQNNoReplayParams, seeds: Sequence[int]
) -> BatchDQN | BatchOnlineDQN:
    """DQN without replay's batched learner: the sparse one where it applies (tiles in,
    one hidden layer: the benchmark's settings), the dense one otherwise."""
    if params.observation == "tiles" and len(params.net_arch) == 1:
        return BatchOnlineDQN(feature_names, params, seeds)
    return BatchDQN(feature_names, params, seeds)


@njit(cache=True, nogil=True, error_model="numpy")
def _adam(w, m, v, g, step_size, bc2_sqrt):
    """One Adam step of torch's formula on a row of float32 weights and moments."""
    for j in range(w.shape[0]):
        mj = np.float32(m[j] + (1.0 - BETA1) * (g[j] - m[j]))
        vj = np.float32(BETA2 * v[j] + (1.0 - BETA2) * g[j] * g[j])
        m[j], v[j] = mj, vj
        w[j] = w[j] - step_size * mj / (math.sqrt(vj) / bc2_sqrt + EPS)


@njit(cache=True, nogil=True, error_model="numpy")
def _idle_step(w, m, v, step_size, bc2_sqrt):
    """One Adam step with a zero gradient on a row (``_adam``'s formula); whether it
    moved a weight. Branch-free over the row, so that the compiler vectorizes it: the
    replay of idle steps is most of the learner's time."""
    moved = False
    for j in range(w.shape[0]):
        mj = np.float32(m[j] - (1.0 - BETA1) * m[j])
        vj = np.float32(BETA2 * v[j])
        m[j], v[j] = mj, vj
        old = w[j]
        new = np.float32(old - step_size * mj / (math.sqrt(vj) / bc2_sqrt + EPS))
        moved |= new != old
        w[j] = new
    return moved


@njit(cache=True, nogil=True)
def bring_up(w, m, v, row_step, b, r, t, lr):
    """Row r of agent b's first layer after Adam steps up to t with zero gradients."""
    k = row_step[b, r]
    wr, mr, vr = w[b, r], m[b, r], v[b, r]
    while k < t:
        k += 1
        if not _idle_step(wr, mr, vr, lr / (1.0 - BETA1**k), math.sqrt(1.0 - BETA2**k)):
            break
    if k < t:  # the rest of the steps move no weight: only the moments decay
        mr *= BETA1 ** (t - k)
        vr *= BETA2 ** (t - k)
    row_step[b, r] = t


@njit(cache=True, nogil=True)
def bring_up_all(net, row_step, t, lr):
    """Every row of every agent's first layer brought up to Adam step t."""
    w1, m1, v1 = net[0], net[4], net[5]
    for b in range(w1.shape[0]):
        for r in range(w1.shape[1]):
            bring_up(w1, m1, v1, row_step, b, r, t, lr)


@njit(cache=True, nogil=True)
def _unique(tiles, b, out):
    """Agent b's distinct active rows into ``out``; how many."""
    n = 0
    for i in range(tiles.shape[1]):
        r = tiles[b, i]
        seen = False
        for k in range(n):
            if out[k] == r:
                seen = True
        if not seen:
            out[n] = r
            n += 1
    return n


@njit(cache=True, nogil=True)
def _forward(w1, b1, w2, b2, b, rows, n, pre, q):
    """Agent b's hidden pre-activations and Q-values for the active rows."""
    for j in range(w1.shape[2]):
        s = np.float64(b1[b, j])
        for k in range(n):
            s += w1[b, rows[k], j]
        pre[j] = s
    for a in range(w2.shape[2]):
        s = np.float64(b2[b, a])
        for j in range(w1.shape[2]):
            if pre[j] > 0.0:
                s += pre[j] * w2[b, j, a]
        q[a] = s


@njit(cache=True, nogil=True)
def greedy_actions(net, row_step, agents, tiles, t, lr, out):
    """argmax_a Q(s_i, a) of agent ``agents[i]`` on its current weights, for every
    state i (training: agent i's own; an evaluation: one agent's many)."""
    w1, b1, w2, b2, m1, v1 = net[0], net[1], net[2], net[3], net[4], net[5]
    rows = np.empty(tiles.shape[1], dtype=np.int64)
    pre, q = np.empty(w1.shape[2]), np.empty(w2.shape[2])
    for i in range(tiles.shape[0]):
        b = agents[i]
        n = _unique(tiles, i, rows)
        for k in range(n):
            bring_up(w1, m1, v1, row_step, b, rows[k], t, lr)
        _forward(w1, b1, w2, b2, b, rows, n, pre, q)
        out[i] = np.argmax(q)


@njit(cache=True, nogil=True)
def train_step(net, moments, target, shared, row_step, t, tiles, actions, reward,
               terminated, next_tiles, gamma, lr, max_norm):  # fmt: skip
    """Adam step t + 1 of every agent on its newest transition; each agent's loss.

    ``net``: (w1, b1, w2, b2, m1, v1), the first layer's moments with it (they are
    brought up lazily); ``moments``: the other layers' (mb1, vb1, mw2, vw2, mb2, vb2);
    ``target``: the target network's (w1, b1, w2, b2), ``shared`` when it is the
    online network itself (whose next-state rows are then brought up first)."""
    w1, b1, w2, b2, m1, v1 = net[0], net[1], net[2], net[3], net[4], net[5]
    mb1, vb1, mw2, vw2, mb2, vb2 = moments
    tw1, tb1, tw2, tb2 = target
    hidden, n_act = w1.shape[2], w2.shape[2]
    rows = np.empty(tiles.shape[1], dtype=np.int64)
    pre, relu, q = np.empty(hidden), np.empty(hidden), np.empty(n_act)
    g_pre, g_w2 = np.empty(hidden), np.zeros(hidden * n_act, dtype=np.float32)
    g_row, g_col = np.empty(hidden, dtype=np.float32), np.empty(n_act, dtype=np.float32)
    loss = np.empty(tiles.shape[0])
    k = t + 1
    step_size = lr / (1.0 - BETA1**k)
    bc2_sqrt = math.sqrt(1.0 - BETA2**k)
    for b in range(tiles.shape[0]):
        n = _unique(next_tiles, b, rows)
        if shared:
            for i in range(n):
                bring_up(w1, m1, v1, row_step, b, rows[i], t, lr)
        _forward(tw1, tb1, tw2, tb2, b, rows, n, pre, q)
        y = reward[b] + (0.0 if terminated[b] else gamma * q.max())
        n = _unique(tiles, b, rows)
        for i in range(n):
            bring_up(w1, m1, v1, row_step, b, rows[i], t, lr)
        _forward(w1, b1, w2, b2, b, rows, n, pre, q)
        a = actions[b]
        err = q[a] - y
        loss[b] = 0.5 * err * err if abs(err) < 1.0 else abs(err) - 0.5
        d = min(max(err, -1.0), 1.0)  # the Huber loss's derivative (a batch of one)
        norm2 = d * d
        for j in range(hidden):
            relu[j] = pre[j] if pre[j] > 0.0 else 0.0
            g_pre[j] = w2[b, j, a] * d if pre[j] > 0.0 else 0.0
            norm2 += (n + 1) * g_pre[j] * g_pre[j] + (relu[j] * d) * (relu[j] * d)
        scale = min(max_norm / (math.sqrt(norm2) + 1e-6), 1.0)
        for j in range(hidden):  # gradients in float32, as torch's
            g_row[j] = g_pre[j] * scale
            g_w2[j * n_act + a] = relu[j] * d * scale
        for i in range(n):
            _adam(w1[b, rows[i]], m1[b, rows[i]], v1[b, rows[i]], g_row, step_size, bc2_sqrt)
            row_step[b, rows[i]] = k
        _adam(b1[b], mb1[b], vb1[b], g_row, step_size, bc2_sqrt)
        # w2's gradient is zero outside column a: all of w2 in one pass, as one row
        _adam(w2[b].reshape(-1), mw2[b].reshape(-1), vw2[b].reshape(-1), g_w2, step_size,
              bc2_sqrt)  # fmt: skip
        for j in range(hidden):
            g_w2[j * n_act + a] = 0.0
        g_col[:] = 0.0
        g_col[a] = d * scale
        _adam(b2[b], mb2[b], vb2[b], g_col, step_size, bc2_sqrt)
    return loss


class BatchOnlineDQN:
    """B agents of DQN without replay on tile-coded states (one seed each), as a
    ``BatchLearner``: :class:`BatchDQN`'s exploration and export, a sparse update."""

    def __init__(
        self, feature_names: tuple[str, ...], params: DQNNoReplayParams, seeds: Sequence[int]
    ) -> None:
        self.params = params
        self.seeds = list(seeds)
        self.explore = EpsilonGreedy(params, self.seeds, NOREPLAY_LEARNING_STARTS)
        self.actions = self.explore.actions
        self._coding = StateTiles(
            feature_names, params.inputs, params.tiles, params.tilings, params.table_size
        ).arrays()
        batch = len(self.seeds)
        init = BatchMLP([params.table_size, *params.net_arch, self.actions.n], self.seeds)
        w1, w2, b1, b2 = (t.detach().numpy().copy() for t in init.parameters())
        self.net = (w1, b1, w2, b2, np.zeros_like(w1), np.zeros_like(w1))
        """The online network (w1, b1, w2, b2) and its first layer's Adam moments."""
        self.moments = tuple(np.zeros_like(x) for x in (b1, b1, w2, w2, b2, b2))
        """Adam's moments of b1, w2 and b2, in pairs."""
        self.row_step = np.zeros((batch, params.table_size), dtype=np.int64)
        """The Adam step each agent's first-layer row is current at."""
        self.updates = 0
        """Adam steps taken (every agent takes one per training step)."""
        self.shared_target = params.target_update_interval <= 1
        self.target = self.net[:4] if self.shared_target else self._copy_online()
        self._tiles = np.zeros((batch, params.tilings), dtype=np.int64)
        self._greedy_out = np.zeros(batch, dtype=np.int64)
        self._agents = np.arange(batch)
        self._step = 0

    def _code(self, obs: np.ndarray) -> np.ndarray:
        return active_tiles(obs, self._coding, self.params.tilings)

    def _copy_online(self) -> tuple[np.ndarray, ...]:
        """The online network's four layers, every row brought up to date, as copies."""
        return tuple(x.copy() for x in self.current_weights())

    def current_weights(self) -> tuple[np.ndarray, ...]:
        """(w1, b1, w2, b2) of every agent with every row brought up to date."""
        bring_up_all(self.net, self.row_step, self.updates, self.params.learning_rate)
        return self.net[:4]

    # --- the BatchLearner interface --------------------------------------------------

    def begin(self, obs: np.ndarray) -> None:
        self._tiles = self._code(obs)

    def act(self, step: int, total_steps: int) -> np.ndarray:
        self._step = step
        return self.explore(step, total_steps, self._greedy)

    def _greedy(self) -> np.ndarray:
        return self._argmax(self._agents, self._tiles, self._greedy_out)

    def _argmax(self, agents: np.ndarray, tiles: np.ndarray, out: np.ndarray) -> np.ndarray:
        lr = self.params.learning_rate
        greedy_actions(self.net, self.row_step, agents, tiles, self.updates, lr, out)
        return out

    def policy(self, b: int) -> Callable[[np.ndarray], np.ndarray]:
        """Agent b's greedy actions (the learner's own kernel: no update runs while
        they are taken, so its rows are read as they stand)."""

        def act(obs: np.ndarray) -> np.ndarray:
            n = obs.shape[0]
            best = self._argmax(np.full(n, b), self._code(obs), np.empty(n, dtype=np.int64))
            return self.explore.table[best]

        return act

    def learn(
        self, obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray
    ) -> None:
        next_tiles = self._code(obs)
        step, p = self._step, self.params
        if not self.shared_target and step % p.target_update_interval == 0:
            self.target = self._copy_online()
        if step > NOREPLAY_LEARNING_STARTS:  # SB3's train_freq 1 and one gradient step
            loss = train_step(
                self.net, self.moments, self.target, self.shared_target, self.row_step,
                self.updates, self._tiles, self.explore.chosen,
                np.asarray(reward, dtype=np.float64), np.asarray(terminated, dtype=np.bool_),
                next_tiles, p.gamma, p.learning_rate, MAX_GRAD_NORM,
            )  # fmt: skip
            self.updates += 1
            if not np.isfinite(loss).all():
                raise FloatingPointError("a DQN loss is not finite")
        self._tiles = next_tiles

    def restart(self, b: int, obs: np.ndarray) -> None:
        self._tiles[b] = self._code(obs[None])[0]

    def agent(self, b: int, env: gym.Env) -> Any:
        """Agent b as an SB3 DQN on ``env`` (as :meth:`BatchDQN.agent`)."""
        w1, b1, w2, b2 = self.current_weights()
        tw1, tb1, tw2, tb2 = self.target
        return sb3_dqn(
            self.params, env, self.seeds[b],
            online=[(w1[b], b1[b]), (w2[b], b2[b])], target=[(tw1[b], tb1[b]), (tw2[b], tb2[b])],
        )  # fmt: skip
