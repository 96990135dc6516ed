"""Hyperparameters of every algorithm, one frozen dataclass each (no torch import).

The YAML files in ``lkbench/hyperparams`` set them per scenario; a key that is not a
field here is an error. Each field's docstring says what it does.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class TileCodingParams:
    """How a state is tile-coded (Q-learning always; the DQNs with observation=tiles)."""

    inputs: dict[str, list[float]] = field(
        default_factory=lambda: {
            "trackPos": [-1.2, 1.2],
            "angle": [-0.3, 0.3],
            "speedX": [0.0, 0.35],
        }
    )
    """Observation entries tiled, each with its [low, high] in observation units
    (values outside fall in the border tiles)."""
    tiles: int = 8
    """Tiles per input per tiling."""
    tilings: int = 8
    """Offset tilings."""
    table_size: int = 65536
    """Entries of the hashed table the active tiles index."""


@dataclass(frozen=True)
class QLearningParams(TileCodingParams):
    """Hyperparameters of tile-coded Q-learning."""

    total_steps: int = 80_000
    """Training budget in env steps."""
    alpha: float = 0.5
    """Step size, shared over the tilings."""
    gamma: float = 0.98
    """Discount."""
    epsilon_start: float = 1.0
    epsilon_end: float = 0.02
    epsilon_fraction: float = 0.15
    """Share of total_steps over which epsilon falls linearly from start to end."""
    steer_tiles: int = 7
    """Steering values of the action tiles (times accel / coast / brake)."""
    initial_q: float = 0.0
    """Q-value of every (state, action) before learning. Above the returns the
    rewards give, it is optimistic: the greedy policy tries what it has not tried
    (Sutton & Barto, sec. 2.6), where zero, below the value of driving, makes any
    action once found to pay better than nothing the only one tried."""


@dataclass(frozen=True)
class DiscreteParams(TileCodingParams):
    """What every tiled-DQN variant shares (SB3 DQN's arguments)."""

    observation: str = "features"
    """The network's input: ``features`` (the env's observation vector) or ``tiles``
    (the tile-coded state as a binary vector of table_size entries, as in the paper,
    whose DQN ran on tiled states)."""
    total_steps: int = 30_000
    """Training budget in env steps."""
    net_arch: list[int] = field(default_factory=lambda: [64, 64])
    learning_rate: float = 1e-3
    gamma: float = 0.98
    exploration_fraction: float = 0.3
    """Share of total_steps over which epsilon falls linearly."""
    exploration_initial_eps: float = 1.0
    exploration_final_eps: float = 0.02
    steer_tiles: int = 7
    """Steering values of the action tiles (times accel / coast / brake)."""


@dataclass(frozen=True)
class DQNNoReplayParams(DiscreteParams):
    """Tiled DQN without replay memory: no buffer or batch settings exist to set (see
    lkbench.agents.sb3 for how SB3 is configured). The target network stays."""

    target_update_interval: int = 500
    """Env steps between copies of the online network into the target network;
    1 removes the target network too (plain online Q-learning with a network)."""


@dataclass(frozen=True)
class DQNParams(DiscreteParams):
    """Tiled DQN with replay memory and target network."""

    buffer_size: int = 50_000
    learning_starts: int = 1_000
    batch_size: int = 64
    train_freq: int = 1
    gradient_steps: int = 1
    target_update_interval: int = 500
    """Env steps between copies of the online network into the target network."""


@dataclass(frozen=True)
class OffPolicyParams:
    """What the continuous-action agents share (SB3's off-policy arguments)."""

    total_steps: int = 20_000
    """Training budget in env steps."""
    net_arch: list[int] = field(default_factory=lambda: [64, 64])
    learning_rate: float = 1e-3
    buffer_size: int = 100_000
    learning_starts: int = 1_000
    batch_size: int = 64
    gamma: float = 0.98
    tau: float = 0.005
    """Soft update rate of the target networks."""
    train_freq: int = 1
    gradient_steps: int = 1


@dataclass(frozen=True)
class DDACParams(OffPolicyParams):
    """DDAC: DDPG with Ornstein-Uhlenbeck exploration."""

    noise_sigma: list[float] = field(default_factory=lambda: [0.2, 0.5, 0.1])
    """OU noise scale per action (steer, accel, brake), in SB3's [-1, 1] action units."""
    noise_theta: float = 0.15
    """OU mean reversion per step."""


@dataclass(frozen=True)
class TD3Params(DDACParams):
    """TD3: the same OU exploration as DDAC; SB3's target policy smoothing."""


@dataclass(frozen=True)
class SACParams(OffPolicyParams):
    """SAC: exploration by its own entropy bonus (tuned automatically)."""
