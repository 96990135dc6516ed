"""The batched learners' building blocks against their one-agent definitions: a
memory's batch is each agent's own rows, drawn with its own generator; a Polyak
update is each tensor's ``(1 - tau) mine + tau theirs``, to the bit."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lkbench.fast.memory import BatchMemory
from lkbench.fast.nets import BatchMLP


def _filled(agents: int, size: int, steps: int) -> BatchMemory:
    memory = BatchMemory(agents, size, inputs=5, action_dim=3)
    rng = np.random.default_rng(3)
    for _ in range(steps):
        obs = torch.tensor(rng.normal(size=(agents, 5)), dtype=torch.float32)
        nxt = torch.tensor(rng.normal(size=(agents, 5)), dtype=torch.float32)
        memory.add(
            obs, rng.uniform(-1, 1, (agents, 3)), rng.normal(size=agents),
            rng.integers(0, 2, agents), nxt,
        )  # fmt: skip
    return memory


@pytest.mark.parametrize("steps", [7, 40])  # part filled; wrapped around (size 16)
def test_each_agent_s_batch_is_its_own_rows_drawn_by_its_own_generator(steps):
    agents, size, batch = 4, 16, 9
    memory = _filled(agents, size, steps)
    seeds = [11, 12, 13, 14]
    obs, act, rew, done, nxt = memory.sample([np.random.default_rng(s) for s in seeds], batch)
    for b, seed in enumerate(seeds):
        rows = torch.as_tensor(np.random.default_rng(seed).integers(0, memory.filled, batch))
        assert torch.equal(obs[b], memory.obs[b, rows])
        assert torch.equal(act[b], memory.act[b, rows])
        assert torch.equal(rew[b], memory.rew[b, rows])
        assert torch.equal(done[b], memory.done[b, rows])
        assert torch.equal(nxt[b], memory.next[b, rows])


@pytest.mark.parametrize("tau", [0.005, 1.0])
def test_a_polyak_update_is_each_tensor_s_own(tau):
    mine, theirs = BatchMLP([5, 8, 2], [1, 2, 3]), BatchMLP([5, 8, 2], [4, 5, 6])
    expected = [
        p.detach().clone() if tau >= 1.0 else m.detach().mul(1.0 - tau).add(p.detach(), alpha=tau)
        for m, p in zip(mine.parameters(), theirs.parameters(), strict=True)
    ]
    mine.copy_from(theirs, tau)
    for got, want in zip(mine.parameters(), expected, strict=True):
        assert torch.equal(got.detach(), want)
