"""Batched multilayer perceptrons: B independent networks as one set of tensors.

Layer l of agent b is ``weight[l][b]`` (in x out) and ``bias[l][b]``; a forward pass
is one batched matrix product per layer for all agents, so the cost of a step no
longer grows with the Python and torch overhead of B separate small networks.
Agents never share a number: their parameters are slices of the tensors, Adam's
update is elementwise, and gradients are clipped by each agent's own norm, as SB3
clips one agent's (``max_grad_norm``). Initialisation is torch's ``nn.Linear``'s
(uniform in +-1/sqrt(fan_in) for weights and biases), from each agent's own seed.
"""

from __future__ import annotations

import contextlib
import itertools
import math
from collections.abc import Callable, Iterable, Iterator, Sequence

import torch

#: Where the batched learners compute unless told otherwise, and where an agent's
#: exported network always lives (SB3's models are loaded on the CPU).
CPU = torch.device("cpu")


class BatchMLP(torch.nn.Module):
    """B MLPs of the same shape: ReLU between layers, ``out_activation`` at the end."""

    def __init__(
        self,
        sizes: Sequence[int],
        seeds: Sequence[int],
        out_activation: str | None = None,
        device: torch.device = CPU,
    ) -> None:
        """Initialised on the CPU from each agent's seed (the same numbers on every
        device), then moved to ``device``."""
        super().__init__()
        self.weights = torch.nn.ParameterList()
        self.biases = torch.nn.ParameterList()
        batch = len(seeds)
        layers = list(itertools.pairwise(sizes))
        weights = [torch.empty(batch, fan_in, fan_out, device=CPU) for fan_in, fan_out in layers]
        biases = [torch.empty(batch, fan_out, device=CPU) for _, fan_out in layers]
        for b, seed in enumerate(seeds):
            generator = torch.Generator().manual_seed(int(seed))
            for (fan_in, _), w, bias in zip(layers, weights, biases, strict=True):
                bound = 1.0 / math.sqrt(fan_in)
                w[b].uniform_(-bound, bound, generator=generator)
                bias[b].uniform_(-bound, bound, generator=generator)
        for w, bias in zip(weights, biases, strict=True):
            self.weights.append(torch.nn.Parameter(w.to(device)))
            self.biases.append(torch.nn.Parameter(bias.to(device)))
        self.out_activation = out_activation
        # the same Parameters as plain lists: iterating a ParameterList goes through
        # its __getitem__ in Python, 4% of a TD3 batch's training time
        self.layers = list(zip(self.weights, self.biases, strict=True))
        self.tensors: list[torch.Tensor] = list(self.parameters())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x: B x N x in -> B x N x out."""
        return self.forward_kept(x)[-1]

    def forward_kept(self, x: torch.Tensor) -> list[torch.Tensor]:
        """The forward pass, keeping what :meth:`set_gradients` and
        :meth:`input_gradient` need: the input and every layer's output after its
        activation (the last is the network's output; run it under
        ``torch.no_grad()`` for them). The ReLU works in place on the product it
        follows (whose gradient needs its inputs, not its output): one tensor less to
        allocate per layer."""
        kept = [x]
        last = len(self.layers) - 1
        for k, (w, b) in enumerate(self.layers):
            x = torch.baddbmm(b.unsqueeze(1), x, w)
            if k < last:
                x = x.relu_()
            elif self.out_activation == "tanh":
                x = torch.tanh(x)
            kept.append(x)
        return kept

    def set_gradients(self, kept: list[torch.Tensor], grad_out: torch.Tensor) -> None:
        """Backpropagate ``grad_out`` (the loss's gradient at the output, B x N x out)
        through the pass :meth:`forward_kept` kept, into the parameters' ``.grad``
        (replaced, as after ``zero_grad``), for the optimizer."""
        grads, _ = self._backward(kept, grad_out, parameters=True)
        for (grad_w, grad_b), (w, b) in zip(grads, self.layers, strict=True):
            w.grad, b.grad = grad_w, grad_b

    def input_gradient(self, kept: list[torch.Tensor], grad_out: torch.Tensor) -> torch.Tensor:
        """The loss's gradient at the input of the kept pass, the parameters' untouched
        (an actor's loss through its critic)."""
        return self._backward(kept, grad_out, parameters=False)[1]

    def _backward(
        self, kept: list[torch.Tensor], grad_out: torch.Tensor, parameters: bool
    ) -> tuple[list[tuple[torch.Tensor, torch.Tensor]], torch.Tensor]:
        """(the layers' (weight, bias) gradients, first layer first, or none unless
        ``parameters``; the gradient at the input, or with ``parameters`` at the first
        layer's output: a network's own update needs no input gradient).

        Why by hand: autograd's graph of these small layers costs more than their
        arithmetic on a CPU (its nodes, saved tensors and engine: a fifth of a
        critic's update for 20 agents). These are autograd's own operations, in its
        order (``tanh_backward``, ``threshold_backward``, the batched products with
        transposes, the bias's sum over rows), so the gradients are its to the bit
        (tests/fast/test_nets.py)."""
        g = grad_out
        if self.out_activation == "tanh":
            g = torch.ops.aten.tanh_backward(g, kept[-1])
        grads: list[tuple[torch.Tensor, torch.Tensor]] = []
        for k in range(len(self.layers) - 1, -1, -1):
            if parameters:
                grads.append((torch.bmm(kept[k].transpose(1, 2), g), g.sum(1)))
            if k > 0 or not parameters:
                g = torch.bmm(g, self.layers[k][0].transpose(1, 2))
            if k > 0:
                g = torch.ops.aten.threshold_backward(g, kept[k], 0)
        return grads[::-1], g

    def agent_network(
        self, b: int, outputs: slice | None = None
    ) -> Callable[[torch.Tensor], torch.Tensor]:
        """Agent b's network as it stands, on its own (N x in -> N x out, no gradient;
        ``outputs``: only these of the last layer's, as SAC's mean head): an
        evaluation's forward pass. Its layers are copies taken once, laid out as
        ``nn.Linear`` holds them (out x in) on the CPU, where the exported SB3 model
        lives, and applied as it applies them, so that the float32 bits are that
        model's, one observation at a time (slicing the batch's tensors at every step
        would also cost three times as much)."""
        last = len(self.weights) - 1
        with torch.no_grad():
            layers = [
                (w[b].T[outputs].contiguous().to(CPU), bias[b][outputs].clone().to(CPU))
                if k == last and outputs is not None
                else (w[b].T.contiguous().to(CPU), bias[b].clone().to(CPU))
                for k, (w, bias) in enumerate(zip(self.weights, self.biases, strict=True))
            ]
        tanh = self.out_activation == "tanh"

        def one(x: torch.Tensor) -> torch.Tensor:
            for k, (w, bias) in enumerate(layers):
                x = torch.nn.functional.linear(x, w, bias)
                if k < last:
                    x = torch.relu(x)
            return torch.tanh(x) if tanh else x

        def forward(x: torch.Tensor) -> torch.Tensor:
            """Row by row, as the exported agent sees observations: a product of N
            rows may round otherwise than N products of one row."""
            with torch.no_grad():
                return torch.cat([one(x[i : i + 1]) for i in range(x.shape[0])])

        return forward

    def copy_from(self, other: BatchMLP, tau: float = 1.0) -> None:
        """Polyak update towards ``other`` (tau 1: a copy), every agent and layer at
        once (``_foreach``: one call for all tensors, the same arithmetic)."""
        mine, theirs = self.tensors, other.tensors
        with torch.no_grad():
            if tau >= 1.0:
                torch._foreach_copy_(mine, theirs)
            else:
                torch._foreach_mul_(mine, 1.0 - tau)
                torch._foreach_add_(mine, theirs, alpha=tau)


def adam(parameters: Iterable[torch.Tensor], lr: float) -> torch.optim.Adam:
    """SB3's optimizer (torch's Adam, its defaults) for a batch's tensors, fused: one
    pass over each tensor, where torch's default on a CPU loops over the tensors in
    Python (a quarter of an update). Fused Adam runs in OpenMP's thread team, so a
    training process needs one thread (:func:`lkbench.agents.one_thread_per_process`)."""
    return torch.optim.Adam(parameters, lr=lr, fused=True)


def clip_per_agent(parameters: Sequence[torch.Tensor], max_norm: float) -> None:
    """Scale each agent's gradients so that their joint norm is at most ``max_norm``
    (``clip_grad_norm_`` of one agent's parameters, for every agent)."""
    grads = [p.grad for p in parameters if p.grad is not None]
    if not grads:
        return
    per_tensor = torch.stack(
        [torch.linalg.vector_norm(g.reshape(g.shape[0], -1), dim=1) for g in grads]
    )
    norms = torch.linalg.vector_norm(per_tensor, dim=0)
    scale = (max_norm / (norms + 1e-6)).clamp(max=1.0)
    if bool((scale < 1.0).any()):  # most updates are within the norm: nothing to scale
        for g in grads:
            g.mul_(scale.reshape(-1, *([1] * (g.dim() - 1))))


def train_if_due(
    step: int,
    learning_starts: int,
    train_freq: int,
    gradient_steps: int,
    update: Callable[[], None],
) -> None:
    """SB3's off-policy schedule: ``gradient_steps`` updates every ``train_freq`` steps
    once past ``learning_starts`` (subnormals flushed meanwhile: see below)."""
    if step > learning_starts and step % train_freq == 0:
        with denormals_flushed():
            for _ in range(gradient_steps):
                update()


@contextlib.contextmanager
def denormals_flushed() -> Iterator[None]:
    """Flush subnormal floats to zero inside the block, and only there.

    Adam's second moments of unused weights decay into subnormal floats, whose
    arithmetic is ~100x slower on CPUs; flushed to zero they change nothing else.
    The flag is the CPU's global state (MXCSR), so it is set around the gradient
    steps and cleared after them: left on, it breaks code that later needs IEEE
    subnormals in the same process (hypothesis refuses to run, for one).
    """
    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


def copy_into(module: torch.nn.Module, batch: BatchMLP, b: int, layers: int | None = None) -> None:
    """Agent b's weights into an SB3 network of the same shape (its ``Linear`` layers
    in order; ``layers``: only the first so many of the batch's): how a batched agent
    becomes a model the reference path loads."""
    linears = [m for m in module.modules() if isinstance(m, torch.nn.Linear)]
    weights, biases = list(batch.weights)[:layers], list(batch.biases)[:layers]
    with torch.no_grad():
        for linear, w, bias in zip(linears, weights, biases, strict=True):
            linear.weight.copy_(w[b].T)
            linear.bias.copy_(bias[b])
