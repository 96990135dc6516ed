"""Replay memories of a batch of agents: B circular buffers as tensors, one per agent.

Agent b's transitions live in row b of each tensor; a batch for each agent is drawn
from its own memory with its own generator (SB3's uniform sampling of the filled
part), and gathered for all agents at once.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch


class BatchMemory:
    """B agents' memories of (observation, action, reward, terminated, next observation)."""

    def __init__(self, batch: int, size: int, inputs: int, action_dim: int) -> None:
        self.size = size
        self.obs = torch.zeros(batch, size, inputs)
        self.next = torch.zeros(batch, size, inputs)
        self.act = torch.zeros(batch, size, action_dim)
        self.rew = torch.zeros(batch, size)
        self.done = torch.zeros(batch, size)
        self.pos = self.filled = 0

    def add(
        self,
        obs: torch.Tensor,
        action: np.ndarray,
        reward: np.ndarray,
        terminated: np.ndarray,
        next_obs: torch.Tensor,
    ) -> None:
        """One step of every agent (the env's arrays; the tensors must be their own)."""
        pos = self.pos
        self.obs[:, pos] = obs
        self.next[:, pos] = next_obs
        self.act[:, pos] = torch.as_tensor(action, dtype=torch.float32)
        self.rew[:, pos] = torch.as_tensor(reward, dtype=torch.float32)
        self.done[:, pos] = torch.as_tensor(terminated, dtype=torch.float32)
        self.pos, self.filled = (pos + 1) % self.size, min(self.filled + 1, self.size)

    def sample(
        self, rngs: Sequence[np.random.Generator], batch_size: int
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Each agent's batch from its own memory and generator: observations, actions,
        rewards, terminated flags, next observations (B x batch_size x ...)."""
        index = torch.as_tensor(
            np.stack([rng.integers(0, self.filled, size=batch_size) for rng in rngs])
        )
        pick = index.unsqueeze(-1)
        obs = torch.gather(self.obs, 1, pick.expand(-1, -1, self.obs.shape[2]))
        nxt = torch.gather(self.next, 1, pick.expand(-1, -1, self.next.shape[2]))
        act = torch.gather(self.act, 1, pick.expand(-1, -1, self.act.shape[2]))
        rew, done = torch.gather(self.rew, 1, index), torch.gather(self.done, 1, index)
        return obs, act, rew, done, nxt
