"""Named reward functions of an SCRState (and the action that led to it).

All are scaled so that driving well at 100 km/h earns about +1 a step.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from lkbench.registry import lookup
from lkbench.scr import SCRState

RewardFn = Callable[[SCRState, np.ndarray], float]

#: speedX (km/h) that earns a reward of 1 on the axis.
REWARD_SCALE_KMH = 100.0


def progress(state: SCRState, action: np.ndarray) -> float:
    """The SCR progress reward of DDPG-Keras-Torcs, over 100 km/h:
    speedX*cos(angle) - |speedX*sin(angle)| - speedX*|trackPos|.

    Speed along the axis pays; speed across it and distance from it cost."""
    v = state.speedX
    a = state.angle
    return (v * math.cos(a) - abs(v * math.sin(a)) - v * abs(state.trackPos)) / REWARD_SCALE_KMH


def forward(state: SCRState, action: np.ndarray) -> float:
    """gym_torcs's reward over 100 km/h: speedX*cos(angle), speed along the axis."""
    return state.speedX * math.cos(state.angle) / REWARD_SCALE_KMH


def centering(state: SCRState, action: np.ndarray) -> float:
    """Progress reward that also punishes off-axis driving at any speed:
    progress - 0.1 * trackPos^2 (keeps a gradient when the car stands still)."""
    return progress(state, action) - 0.1 * state.trackPos * state.trackPos


REWARDS: dict[str, RewardFn] = {
    "progress": progress,
    "forward": forward,
    "centering": centering,
}
DEFAULT_REWARD = "progress"


def reward_function(name: str) -> RewardFn:
    return lookup(REWARDS, name, "reward")
