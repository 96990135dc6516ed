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


@pytest.mark.parametrize("rows", [64, 100])  # a power of two, and not
@pytest.mark.parametrize("out_activation", [None, "tanh"])
def test_the_hand_written_backward_is_autograd_s_to_the_bit(rows, out_activation):
    """A mean squared error's gradients by ``set_gradients`` and autograd's, and a loss
    through the network to its input (an actor's through its critic)."""
    net = BatchMLP([26, 64, 64, 3], [1, 2, 3], out_activation=out_activation)
    gen = torch.Generator().manual_seed(rows)
    x = torch.randn(3, rows, 26, generator=gen)
    target = torch.randn(3, rows, 3, generator=gen)
    ((net(x) - target) ** 2).mean(1).sum().backward()
    expected = [p.grad.clone() for p in net.parameters()]
    with torch.no_grad():
        kept = net.forward_kept(x)
        net.set_gradients(kept, 2.0 * (kept[-1] - target) * (1.0 / rows))
    for p, want in zip(net.parameters(), expected, strict=True):
        assert torch.equal(p.grad, want)

    leaf = x.clone().requires_grad_()
    (-net(leaf).mean(1).sum()).backward(inputs=[leaf])
    with torch.no_grad():
        kept = net.forward_kept(x)
        got = net.input_gradient(kept, torch.full_like(kept[-1], -1.0 / rows))
    assert torch.equal(got, leaf.grad)
    assert not torch.equal(got, torch.zeros_like(got))
