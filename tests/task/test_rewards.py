"""The reward formulas on hand-made SCR states."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lkbench.task.rewards import reward_function
from lkbench.task.sensors import SCRState

ACTION = np.zeros(3, dtype=np.float32)


def state(speed_kmh: float, angle: float = 0.0, track_pos: float = 0.0) -> SCRState:
    return SCRState(
        angle=angle, trackPos=track_pos, speedX=speed_kmh, speedY=0.0,
        track=np.zeros(19), opponents=np.full(36, 200.0), distFromStart=0.0, distRaced=0.0,
        laps=0, curLapTime=0.0, lastLapTime=0.0, damage=0.0, gear=1, rpm=0.0,
    )  # fmt: skip


def test_progress_pays_speed_along_the_axis_and_charges_the_rest():
    progress = reward_function("progress")
    assert progress(state(100.0), ACTION) == pytest.approx(1.0)
    a = 0.3
    expected = (100 * math.cos(a) - abs(100 * math.sin(a)) - 100 * 0.5) / 100
    assert progress(state(100.0, a, 0.5), ACTION) == pytest.approx(expected)
    assert progress(state(0.0, 0.0, 3.0), ACTION) == 0.0  # standing on the grass: nothing


def test_forward_and_centering():
    assert reward_function("forward")(state(50.0, 0.5), ACTION) == pytest.approx(
        0.5 * math.cos(0.5)
    )
    assert reward_function("centering")(state(0.0, 0.0, 2.0), ACTION) == pytest.approx(-0.4)


def test_penalised_charges_wrong_states_whatever_the_speed():
    penalised = reward_function("penalised")
    assert penalised(state(100.0), ACTION) == pytest.approx(1.0)
    assert penalised(state(0.0, 0.0, 3.0), ACTION) == pytest.approx(-2.0)  # off and stuck
    assert penalised(state(4.0), ACTION) == pytest.approx(0.04 - 1.0)  # stuck on the road
    off = state(50.0, 0.0, 1.5)
    assert penalised(off, ACTION) == pytest.approx(reward_function("progress")(off, ACTION) - 1)
