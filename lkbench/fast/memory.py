"""Replay memories of a batch of agents: B circular buffers as tensors, one per agent.

Agent b's transitions live in row b of each tensor; a batch for each agent is drawn
from its own memory with its own generator (SB3's uniform sampling of the filled
part), and gathered for all agents at once.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from lkbench.fast.nets import CPU


class BatchMemory:
    """B agents' memories of (observation, action, reward, terminated, next observation)."""

    def __init__(
        self, batch: int, size: int, inputs: int, action_dim: int, device: torch.device = CPU
    ) -> None:
        """``device``: where the memories live, the learner's (batches are drawn there)."""
        self.size = size
        self.device = device
        self.obs = torch.zeros(batch, size, inputs, device=device)
        self.next = torch.zeros(batch, size, inputs, device=device)
        self.act = torch.zeros(batch, size, action_dim, device=device)
        self.rew = torch.zeros(batch, size, device=device)
        self.done = torch.zeros(batch, size, device=device)
        self.pos = self.filled = 0

    def add(
        self,
        obs: torch.Tensor,
        action: np.ndarray,
        reward: np.ndarray,
        terminated: np.ndarray,
        next_obs: torch.Tensor,
    ) -> None:
        """One step of every agent (the env's arrays; the tensors must be their own, on
        the memory's device)."""
        pos, device = self.pos, self.device
        self.obs[:, pos] = obs
        self.next[:, pos] = next_obs
        self.act[:, pos] = torch.as_tensor(action, dtype=torch.float32, device=device)
        self.rew[:, pos] = torch.as_tensor(reward, dtype=torch.float32, device=device)
        self.done[:, pos] = torch.as_tensor(terminated, dtype=torch.float32, device=device)
        self.pos, self.filled = (pos + 1) % self.size, min(self.filled + 1, self.size)

    def sample(
        self, rngs: Sequence[np.random.Generator], batch_size: int
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Each agent's batch from its own memory and generator: observations, actions,
        rewards, terminated flags, next observations (B x batch_size x ...)."""
        index = torch.as_tensor(
            np.stack([rng.integers(0, self.filled, size=batch_size) for rng in rngs]),
            device=self.device,
        )
        agents = index.shape[0]
        first_rows = torch.arange(agents, device=self.device).unsqueeze(1) * self.size
        rows = (index + first_rows).reshape(-1)

        def pick(memory: torch.Tensor) -> torch.Tensor:
            """Agent b's chosen rows of its memory, for every b: one ``index_select`` on
            the agents' memories laid end to end (``gather`` along the memory axis needs an
            index as wide as a row, and took 7x as long for 20 agents' 64 rows of 29)."""
            flat = memory.reshape(agents * self.size, *memory.shape[2:])
            return flat.index_select(0, rows).reshape(agents, batch_size, *memory.shape[2:])

        return pick(self.obs), pick(self.act), pick(self.rew), pick(self.done), pick(self.next)
