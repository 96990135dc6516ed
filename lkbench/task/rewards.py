"""Named rewards: a formula of an SCRState (and the action that led to it), and
optionally the reward of a step that ends the episode.

All are scaled so that driving well at 100 km/h earns about +1 a step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lkbench.core.lookup import lookup
from lkbench.task.sensors import SCRState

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


#: Penalty (per step) of the ``penalised`` reward for each wrong state: off the track,
#: stuck. About one step of good driving at 100 km/h.
WRONG_STATE_PENALTY = 1.0
#: speedX (km/h) below which the ``penalised`` reward counts the car as stuck (the
#: stuck scheme's threshold).
STUCK_KMH = 5.0


def penalised(state: SCRState, action: np.ndarray) -> float:
    """The paper's reward in words: good driving earns (progress); wrong states cost
    whatever the termination scheme: -1 a step off the track (|trackPos| > 1) and -1 a
    step stuck (speedX < 5 km/h). Standing still on the grass, progress's zero-reward
    local optimum, costs 2 a step here."""
    penalty = WRONG_STATE_PENALTY * ((abs(state.trackPos) > 1.0) + (state.speedX < STUCK_KMH))
    return progress(state, action) - penalty


#: Reward of a step that ends the episode under ``penalised-end``: at least what the
#: worst continuation costs over the agents' horizon (2 a step, on the grass and
#: stuck, for the 50 steps of gamma 0.98), so that ending an episode never pays.
ENDING_PENALTY = -100.0


@dataclass(frozen=True)
class Reward:
    """A named reward: the per-step formula and what the step that ends an episode
    earns (by any end but the time limit, which is not the agent's doing)."""

    name: str
    formula: RewardFn
    ending: float | None = None
    """The ending step's reward, in place of the formula's; None: the formula's,
    except that the termination scheme's out-of-track end earns the scheme's reward."""

    def __call__(self, state: SCRState, action: np.ndarray) -> float:
        return self.formula(state, action)


REWARDS: dict[str, Reward] = {
    r.name: r
    for r in (
        Reward("progress", progress),
        Reward("forward", forward),
        Reward("centering", centering),
        Reward("penalised", penalised),
        # The paper's words, ends included: under scheme none a car that turns
        # horizontal ends its episode; with a per-step penalty, ending it early is a
        # way out of the penalties (agents learn to spin at the start) unless the end
        # costs more than any continuation.
        Reward("penalised-end", penalised, ending=ENDING_PENALTY),
    )
}
#: Chosen by experiment on tuning seeds 0-4 (suites tune-reward, tune-agents,
#: tune-noreplay-reward; see docs/results.md, "Choosing the reward").
DEFAULT_REWARD = "penalised"


def reward_function(name: str) -> Reward:
    return lookup(REWARDS, name, "reward")
