"""LaneKeepingEnv: a gymnasium env over any backend, seen through the SCR adapter.

The action is SCR's (steer, accel, brake) for every backend and scenario:
``Box(low=[-1, 0, 0], high=[1, 1, 1])``, steer +1 = full left. The observation is a
named feature set of the SCR state; ``info["scr"]`` carries the whole SCRState every
step and ``info["termination"]`` names the cause of the episode's end (None before).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from lkbench import scenario as scenario_io
from lkbench.backends import make_backend
from lkbench.core.errors import InputError, require_display
from lkbench.scenario import Scenario
from lkbench.task.features import feature_set
from lkbench.task.render import TopDownRenderer
from lkbench.task.rewards import DEFAULT_REWARD, reward_function
from lkbench.task.sensors import SCRAdapter, SCRState
from lkbench.task.termination import OUT_OF_TRACK, TIME_LIMIT
from lkbench.task.termination import termination as termination_scheme
from lkbench.world.dynamics import VehicleModel
from lkbench.world.spec import beams_problem

ACTION_LOW = np.array([-1.0, 0.0, 0.0], dtype=np.float32)
ACTION_HIGH = np.array([1.0, 1.0, 1.0], dtype=np.float32)
#: The same bounds as Python floats, for the per-step clip (no numpy scalars in step).
_BOUNDS = tuple(zip(ACTION_LOW.tolist(), ACTION_HIGH.tolist(), strict=True))


class LaneKeepingEnv(gym.Env[np.ndarray, np.ndarray]):
    """Drive a scenario's track; reward, termination and observation by name."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 5}  # noqa: RUF012

    def __init__(
        self,
        scenario: str | Path | Scenario = "racetrack",
        termination: str = "none",
        features: str | None = None,
        reward: str = DEFAULT_REWARD,
        noisy: bool | None = None,
        max_steps: int | None = None,
        stuck_grace_steps: int | None = None,
        stuck_speed_kmh: float | None = None,
        beams_deg: Sequence[float] | None = None,
        backend_options: dict[str, Any] | None = None,
        render_mode: str | None = None,
        vehicle_model: str | None = None,
        grip_band: tuple[float, float] | None = None,
        noise_band: tuple[float, float] | None = None,
    ) -> None:
        """Build the env; names are checked here, so a typo fails before any episode.

        ``features``, ``noisy`` and ``beams_deg`` (the 19 rangefinder angles in
        degrees, SCR's clockwise convention: negative looks left) default to the
        scenario's <sensors>; ``max_steps``
        overrides its step limit; the stuck numbers override the scheme's grace period
        and speed threshold. ``backend_options`` go to the backend (SUMO: ``gui``).
        ``render_mode``: ``rgb_array`` (top-down frames of the track, the same on every
        backend, for videos: gymnasium's RecordVideo works) or ``human`` (SUMO: sumo-gui,
        as ``gui=True``; highway-env: a matplotlib window, drawn every step).
        ``vehicle_model`` overrides the scenario's (``dynamic`` or ``kinematic``: the
        ``-v3`` ids are registered with ``kinematic``). ``grip_band`` (lo, hi): the
        tyres' grip (mu) of each episode drawn uniformly from it, the first draw of the
        episode's generator (``info["grip"]`` after reset); None keeps the scenario's.
        ``noise_band`` (lo, hi): SCR's sensor noise on, its deviations times a factor
        drawn uniformly from the band each episode (after the grip;
        ``info["noise_scale"]``); 1 is SCR's own noise.
        """
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise InputError(
                f"render_mode {render_mode!r}: choose from {self.metadata['render_modes']} or None"
            )
        self.render_mode = render_mode
        self.scenario = scenario if isinstance(scenario, Scenario) else scenario_io.load(scenario)
        if vehicle_model is not None and vehicle_model != self.scenario.vehicle.model:
            # VehicleParams checks the name (InputError)
            vehicle = dataclasses.replace(self.scenario.vehicle, model=vehicle_model)
            self.scenario = dataclasses.replace(self.scenario, vehicle=vehicle)
        self.termination = termination_scheme(termination).with_options(
            stuck_grace_steps, stuck_speed_kmh
        )
        sensors = self.scenario.sensors
        self.features = feature_set(features or sensors.features)
        self.reward_fn = reward_function(reward)
        beams = sensors.beams_deg if beams_deg is None else beams_deg
        problem = beams_problem(beams)
        if problem:  # before the backend: a SUMO start costs a second
            raise InputError(f"beams_deg: {problem}")
        self.grip_band = check_band(grip_band, "grip band", GRIP_LIMITS)
        self.noise_band = check_band(noise_band, "noise band", NOISE_LIMITS)
        if self.noise_band is not None:
            noisy = True
        self.max_steps = max_steps or self.scenario.episode.max_steps
        self.metadata = {**self.metadata, "render_fps": self.scenario.episode.policy_frequency}
        options = dict(backend_options or {})
        if render_mode == "human" and self.scenario.backend == "sumo":
            options["gui"] = True
        elif render_mode == "human":
            require_display("a highway-env window (render_mode='human')")
        self.backend = make_backend(self.scenario, **options)
        self.track = self.backend.track
        self.adapter = SCRAdapter(
            self.track, tuple(float(a) for a in beams), sensors.noisy if noisy is None else noisy
        )
        self.action_space = gym.spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float32)
        self.observation_space = gym.spaces.Box(
            self.features.low, self.features.high, dtype=np.float32
        )
        self._steps = 0
        self._clip = ActionClipper()
        self.state: SCRState | None = None
        self._renderer: TopDownRenderer | None = None
        self._window: Any = None
        self._beams_deg = tuple(float(a) for a in beams)

    def set_beams(self, beams_deg: Sequence[float]) -> None:
        """Read the rangefinders at other angles from the next reset on (SCR's clockwise
        convention): what an SCR client's identification asks for. Cheaper than a new
        env, whose SUMO start costs about a second."""
        problem = beams_problem(beams_deg)
        if problem:
            raise InputError(f"beams_deg: {problem}")
        self._beams_deg = tuple(float(a) for a in beams_deg)
        self.adapter = SCRAdapter(self.track, self._beams_deg, self.adapter.noisy)
        self._renderer = None

    @property
    def feature_names(self) -> tuple[str, ...]:
        """The names of the observation's entries, in order (e.g. ``trackPos``).

        The public way for an agent to select entries by name (tile coding does):
        ``env.get_wrapper_attr("feature_names")``, through any wrapper."""
        return self.features.names

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        info: dict[str, Any] = {}
        if self.grip_band is not None:
            grip = float(self.np_random.uniform(*self.grip_band))
            vehicle = dataclasses.replace(self.scenario.vehicle, grip=grip)
            self.backend.model = VehicleModel(vehicle)
            info["grip"] = grip
        if self.noise_band is not None:
            self.adapter.noise_scale = float(self.np_random.uniform(*self.noise_band))
            info["noise_scale"] = self.adapter.noise_scale
        self.backend.reset(self.np_random)
        self.adapter.rng = self.np_random
        self.state = self.adapter.reset(self.backend.ego(), self.backend.opponents())
        self._steps = 0
        info |= {"scr": self.state, "termination": None}
        return self.features.encode(self.state), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        result = self._step(action)
        if self.render_mode == "human":
            self.render()
        return result

    def _current(self) -> SCRState:
        """The SCR state of the running episode (after reset)."""
        if self.state is None:
            raise RuntimeError("reset the env before stepping it")
        return self.state

    def _step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        steer, accel, brake = self._clip(action, self._steps)
        self.backend.step(steer, accel, brake, abs(self._current().trackPos) > 1.0)
        self._steps += 1
        state = self.adapter.read(
            self.backend.ego(),
            self.backend.opponents(),
            self.scenario.episode.policy_dt,
            float(self.backend.collisions),
        )
        self.state = state
        reward, terminated, truncated, cause = step_outcome(
            state, action, self._steps, self.max_steps, self.reward_fn, self.termination
        )
        info = {"scr": state, "termination": cause}
        return self.features.encode(state), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """The current frame (``rgb_array``), or draw it in the window (``human``)."""
        if self.render_mode is None or self.state is None:
            return None
        if self.render_mode == "human" and self.scenario.backend == "sumo":
            return None  # sumo-gui draws itself every simulation step
        if self._renderer is None:
            self._renderer = TopDownRenderer(self.track, self._beams_deg)
        frame = self._renderer.frame(self.state, self.backend.opponents())
        if self.render_mode == "rgb_array":
            return frame
        self._show(frame)
        return None

    def _show(self, frame: np.ndarray) -> None:
        import matplotlib.pyplot as plt

        if self._window is None:
            plt.ion()
            _figure, axes = plt.subplots(num=f"lkbench: {self.scenario.name}")
            axes.set_axis_off()
            self._window = axes.imshow(frame)
        else:
            self._window.set_data(frame)
        plt.pause(self.scenario.episode.policy_dt)

    def close(self) -> None:
        self.backend.close()
        if self._window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._window.figure)
            self._window = None


class ActionClipper:
    """Clips an action outside Box([-1, 0, 0], [1, 1, 1]) into it, with one warning per
    env (SCR's server clips too; a warning every step would drown a log)."""

    def __init__(self) -> None:
        self.warned = False

    def __call__(self, action: np.ndarray, step: int) -> tuple[float, float, float]:
        """The action as three finite floats inside the space (ValueError: not three
        finite numbers)."""
        controls = _controls(action, step)
        steer, accel, brake = (
            min(max(v, lo), hi) for v, (lo, hi) in zip(controls, _BOUNDS, strict=True)
        )
        clipped = (steer, accel, brake)
        if clipped != controls and not self.warned:
            self.warned = True
            warnings.warn(
                f"action {list(controls)} is outside the action space "
                f"[{ACTION_LOW.tolist()}, {ACTION_HIGH.tolist()}]; clipped (warned once)",
                stacklevel=4,
            )
        return clipped


#: The grips a band may span (a guard against typos: the scenarios' dry road is 1.0).
GRIP_LIMITS = (0.05, 2.0)
#: The factors on SCR's noise a band may span (0: none; 5: rangefinders off by 50%).
NOISE_LIMITS = (0.0, 5.0)


def check_band(
    band: tuple[float, float] | None, what: str, limits: tuple[float, float]
) -> tuple[float, float] | None:
    """A band as (lo, hi) floats within ``limits``; InputError naming ``what``."""
    if band is None:
        return None
    lo, hi = (float(v) for v in band)
    if not limits[0] <= lo <= hi <= limits[1]:
        raise InputError(
            f"{what} {lo:g}:{hi:g}: LO <= HI, both within {limits[0]:g} to {limits[1]:g}"
        )
    return lo, hi


def step_outcome(
    state: SCRState,
    action: np.ndarray,
    steps: int,
    max_steps: int,
    reward_fn: Any,
    termination: Any,
) -> tuple[float, bool, bool, str | None]:
    """A car's reward, whether its episode ended (terminated, truncated) and why,
    after its ``steps``-th step: one rule for the single-car env and every car of a
    race. An ending scheme's step gets the reward's ending value (or the scheme's
    out-of-track reward); the step limit truncates an episode nothing else ended."""
    reward = reward_fn(state, action)
    cause = termination.cause(state, steps)
    terminated = cause is not None
    if terminated and reward_fn.ending is not None:
        reward = reward_fn.ending
    elif cause == OUT_OF_TRACK:
        reward = termination.out_of_track_reward
    truncated = not terminated and steps >= max_steps
    if truncated:
        cause = TIME_LIMIT
    return float(reward), terminated, truncated, cause


def _controls(action: np.ndarray, step: int) -> tuple[float, float, float]:
    """Validate an action as three finite Python floats (the vehicle model clips them)."""
    if len(action) != 3:
        raise ValueError(f"action must be (steer, accel, brake), got {len(action)} values")
    steer, accel, brake = float(action[0]), float(action[1]), float(action[2])
    if not (math.isfinite(steer) and math.isfinite(accel) and math.isfinite(brake)):
        raise ValueError(f"action contains NaN or infinity at step {step}: {list(action)}")
    return steer, accel, brake


class TimeLimitCause(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Names the cause when gymnasium's TimeLimit (``gym.make(id, max_episode_steps=N)``)
    truncates an episode that the env itself would have gone on with: the env cannot
    see that wrapper, so this one, registered outside it, sets
    ``info["termination"] = "time-limit"``."""

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)

    def step(self, action: np.ndarray):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if truncated and not terminated and info.get("termination") is None:
            info = {**info, "termination": TIME_LIMIT}
        return obs, reward, terminated, truncated, info
