"""RaceEnv: several cars on one track, each its own agent (PettingZoo's parallel API).

TORCS's SCR races put up to ten cars on one track, one client each, every car seeing
the others in its ``opponents`` and its place in ``racePos``. RaceEnv is that race
for any number of cars on a highway-env scenario: car ``k`` (agent ``car_k``) starts
on TORCS's staggered grid (``GRID_GAP_M`` behind car k - 1, one lane to its left; car
0 at the scenario's start, so a race of one is :class:`LaneKeepingEnv`'s episode,
state for state), is moved by its own vehicle model and read by its own SCR adapter
(its own rangefinder angles: each SCR client asks for its own).

Per car, as in :class:`LaneKeepingEnv`: the reward, the termination scheme and the
step limit (``step_outcome``). A car whose episode a scheme ends leaves the race (it
is taken off the track: nobody sees or hits it) and the agent leaves ``agents``; the
step limit ends everyone's. Contacts are damage: with traffic as in the single-car
env, and between two racing cars once per contact for each of them
(``backend.pair_contacts`` counts each pair's). ``racePos`` ranks every car, the
retired ones at their last distance, by its distance in the race: its ``distRaced``
(from its own place on the grid) less its grid place's distance behind car 0; ties go
to the lower car number, so the grid's order is the first ranking.

The API is PettingZoo's ``ParallelEnv`` (``reset(seed) -> (observations, infos)``,
``step(actions) -> (observations, rewards, terminations, truncations, infos)``, dicts
keyed by agent); ``infos[agent]["scr"]`` is the car's SCRState and
``infos[agent]["termination"]`` the cause of its end, as the single-car env's.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from lkbench import scenario as scenario_io
from lkbench.backends import make_backend
from lkbench.backends.base import RaceBackend
from lkbench.core.errors import InputError
from lkbench.scenario import Scenario
from lkbench.task.env import ACTION_HIGH, ACTION_LOW, ActionClipper, step_outcome
from lkbench.task.features import feature_set
from lkbench.task.rewards import DEFAULT_REWARD, reward_function
from lkbench.task.sensors import SCRAdapter, SCRState
from lkbench.task.termination import termination as termination_scheme
from lkbench.world.spec import beams_problem

#: TORCS's SCR server serves ten cars (ports 3001-3010).
MAX_CARS = 10


def agent_name(car: int) -> str:
    """The agent of car ``car``."""
    return f"car_{car}"


def car_of(agent: str) -> int:
    """The car of agent ``car_<k>``."""
    return int(agent.removeprefix("car_"))


class RaceEnv(ParallelEnv):
    """``cars`` cars racing on one scenario's track; see the module docstring."""

    metadata: dict[str, Any] = {"name": "lkbench_race_v0", "render_modes": []}  # noqa: RUF012

    def __init__(
        self,
        scenario: str | Path | Scenario = "racetrack",
        cars: int = 2,
        termination: str = "none",
        features: str | None = None,
        reward: str = DEFAULT_REWARD,
        noisy: bool | None = None,
        max_steps: int | None = None,
        beams_deg: Sequence[float] | None = None,
        leave_on_end: bool = True,
    ) -> None:
        """Names are checked here (InputError), as :class:`LaneKeepingEnv` does.
        ``leave_on_end=False``: a car whose scheme ends its episode races on (the end
        is reported, the agent stays in ``agents``): the SCR server's client mode, in
        which the client decides, as in TORCS; only the step limit ends the race."""
        if not 1 <= cars <= MAX_CARS:
            raise InputError(f"cars: 1 to {MAX_CARS} (TORCS's SCR races), not {cars}")
        self.scenario = scenario if isinstance(scenario, Scenario) else scenario_io.load(scenario)
        self.termination = termination_scheme(termination)
        sensors = self.scenario.sensors
        self.features = feature_set(features or sensors.features)
        self.reward_fn = reward_function(reward)
        beams = tuple(float(a) for a in (sensors.beams_deg if beams_deg is None else beams_deg))
        problem = beams_problem(beams)
        if problem:
            raise InputError(f"beams_deg: {problem}")
        self.max_steps = max_steps or self.scenario.episode.max_steps
        self.backend: RaceBackend = make_backend(self.scenario, cars=cars)  # type: ignore[assignment]
        self.track = self.backend.track
        self.noisy = sensors.noisy if noisy is None else noisy
        self.adapters = [SCRAdapter(self.track, beams, self.noisy) for _ in range(cars)]
        self.possible_agents = [agent_name(k) for k in range(cars)]
        self.agents: list[str] = []
        self._action_space = gym.spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float32)
        self._observation_space = gym.spaces.Box(
            self.features.low, self.features.high, dtype=np.float32
        )
        self.leave_on_end = leave_on_end
        self.np_random: np.random.Generator | None = None
        self.states: list[SCRState] = []
        self._steps = 0
        self._clip = ActionClipper()

    @property
    def cars(self) -> int:
        return len(self.possible_agents)

    def observation_space(self, agent: str) -> gym.spaces.Box:
        return self._observation_space

    def action_space(self, agent: str) -> gym.spaces.Box:
        return self._action_space

    def set_beams(self, car: int, beams_deg: Sequence[float]) -> None:
        """Car ``car`` reads its rangefinders at these angles from the next reset on
        (an SCR client's identification asks for its own)."""
        problem = beams_problem(beams_deg)
        if problem:
            raise InputError(f"beams_deg: {problem}")
        self.adapters[car] = SCRAdapter(
            self.track, tuple(float(a) for a in beams_deg), self.adapters[car].noisy
        )

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """A new race; the generator as gymnasium's ``reset(seed=...)`` makes it (a
        seed starts it anew, None continues it), shared by the traffic and the
        sensors' noise in car order, so a race of one is the single-car env's."""
        if seed is not None or self.np_random is None:
            self.np_random, _ = seeding.np_random(seed)
        self.backend.reset(self.np_random)
        for adapter in self.adapters:
            adapter.rng = self.np_random
        self.states = [
            adapter.reset(self.backend.car(k), self.backend.opponents_of(k))
            for k, adapter in enumerate(self.adapters)
        ]
        self._rank()
        self._steps = 0
        self.agents = list(self.possible_agents)
        observations = {a: self.features.encode(s) for a, s in self._racing_states()}
        infos = {a: {"scr": s, "termination": None} for a, s in self._racing_states()}
        return observations, infos

    def step(self, actions: dict[str, np.ndarray]) -> tuple[dict, dict, dict, dict, dict]:
        """One policy step of every racing car (a racing car without an action
        raises KeyError; actions of cars that left the race are ignored)."""
        if not self.agents:
            raise RuntimeError("the race is over: reset it")
        racing = [car_of(a) for a in self.agents]
        controls = [(0.0, 0.0, 1.0)] * self.cars  # retired cars: ignored
        for k in racing:
            controls[k] = self._clip(actions[agent_name(k)], self._steps)
        off_road = [abs(state.trackPos) > 1.0 for state in self.states]
        self.backend.step_cars(controls, off_road)
        self._steps += 1
        dt = self.scenario.episode.policy_dt
        for k in racing:
            self.states[k] = self.adapters[k].read(
                self.backend.car(k),
                self.backend.opponents_of(k),
                dt,
                float(self.backend.collisions_of(k)),
            )
        self._rank()
        observations, rewards, terminations, truncations, infos = {}, {}, {}, {}, {}
        for k in racing:
            agent, state = agent_name(k), self.states[k]
            reward, terminated, truncated, cause = step_outcome(
                state, actions[agent], self._steps, self.max_steps, self.reward_fn, self.termination
            )
            observations[agent] = self.features.encode(state)
            rewards[agent], terminations[agent], truncations[agent] = reward, terminated, truncated
            infos[agent] = {"scr": state, "termination": cause}
        for agent in list(terminations):
            if truncations[agent] or (terminations[agent] and self.leave_on_end):
                self.leave(agent)
        return observations, rewards, terminations, truncations, infos

    def leave(self, agent: str) -> None:
        """Take an agent's car out of the race (its episode ended, or its client is
        gone): off the track, out of ``agents``."""
        if agent in self.agents:
            self.agents.remove(agent)
            self.backend.retire(car_of(agent))

    def _racing_states(self) -> list[tuple[str, SCRState]]:
        return [(agent_name(k), self.states[k]) for k in range(self.cars)]

    def race_distance(self, car: int) -> float:
        """Car ``car``'s distance in the race (m): from car 0's start line."""
        return self.states[car].distRaced - self.backend.grid_offset(car)

    def _rank(self) -> None:
        """Every car's racePos by race distance (ties: the lower car number first)."""
        order = sorted(range(self.cars), key=lambda k: (-self.race_distance(k), k))
        for place, k in enumerate(order, start=1):
            self.states[k].racePos = place

    def close(self) -> None:
        self.backend.close()
