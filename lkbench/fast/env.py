"""The fast path's envs: a batch of N independent envs of one scenario, stepped at once.

:class:`FastVecEnv` holds every env's state in arrays and advances them all with one
compiled call (:func:`lkbench.fast.kernels.step_envs`). Its Track comes from the
scenario through its own backend (highway-env's road, SUMO's network built by
netconvert), so the fast path drives the reference path's geometry; the ego's start
and the opponents' placement are the backends' own code (``BackendBase``), drawn from
each env's generator in the backend's order, so that an env reset with seed k starts
as the reference env reset with seed k does.

:class:`FastEnv` is one of them as a gymnasium env with the SCR state in ``info``:
the scripted drivers and :func:`lkbench.run.evaluation.evaluate` run on it unchanged
(the equivalence checks do).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from lkbench import scenario as scenario_io
from lkbench.backends import make_backend
from lkbench.backends.base import BackendBase
from lkbench.core.errors import InputError
from lkbench.fast import highway_traffic
from lkbench.fast import kernels as k
from lkbench.fast.highway_traffic import OPP_SIZE
from lkbench.scenario import Scenario
from lkbench.task.env import ACTION_HIGH, ACTION_LOW, GRIP_LIMITS, check_band
from lkbench.task.features import feature_set
from lkbench.task.rewards import DEFAULT_REWARD, reward_function
from lkbench.task.sensors import SCRState
from lkbench.task.termination import termination as termination_scheme
from lkbench.world.spec import beams_problem
from lkbench.world.track import Track


def edge_spans(track: Track, edge_of_point: Sequence[Any] | None) -> tuple[np.ndarray, ...]:
    """Per Track point, the start (arc length) and the length of the road edge it lies
    on: highway-env's opponents see the cars on their own edge only. Without edges
    (SUMO's networks), one edge of the whole Track."""
    n = len(track.s)
    if edge_of_point is None:
        return np.zeros(n), np.full(n, track.length)
    starts, lengths = np.zeros(n), np.zeros(n)
    first = 0
    for i in range(1, n + 1):
        if i == n or edge_of_point[i] != edge_of_point[first]:
            end = track.length if i == n else track.s[i]
            starts[first:i], lengths[first:i] = track.s[first], end - track.s[first]
            first = i
    return starts, lengths


class BatchEnv:
    """What every batch of envs offers besides ``reset_env`` and ``step``: the
    observations, rewards and cause codes of the last step, a reset of all envs, and
    the step's result from the cause codes."""

    obs: np.ndarray
    reward: np.ndarray
    cause: np.ndarray

    def reset_env(self, e: int, seed: int | None = None) -> np.ndarray:
        raise NotImplementedError

    def reset(self, seeds: list[int | None]) -> np.ndarray:
        for e, seed in enumerate(seeds):
            self.reset_env(e, seed)
        return self.obs

    def _outcome(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(obs, reward, terminated, truncated, cause codes) of the last step."""
        ended = self.cause != k.GOES_ON
        truncated = self.cause == k.TIME_LIMIT
        return self.obs, self.reward, ended & ~truncated, truncated, self.cause


class FastVecEnv(BatchEnv):
    """``num_envs`` independent envs of one scenario, one compiled step for all.

    ``reset_env(e, seed)`` starts env e's next episode (a seed starts its generator
    anew, None continues it, as gymnasium's ``reset``); ``step(actions)`` advances every
    env one policy step and returns (obs, reward, terminated, truncated, cause codes):
    an ended env stays where it ended until it is reset. ``termination`` is one scheme
    for all, or one per env (a batch may train every scheme at once). ``grip_band``
    (lo, hi): each episode's tyre grip drawn from it, as LaneKeepingEnv draws it (the
    episode generator's first draw); sensor noise is on the reference path only.
    """

    def __init__(
        self,
        scenario: str | Path | Scenario,
        num_envs: int,
        termination: str | Sequence[str] = "none",
        reward: str = DEFAULT_REWARD,
        features: str | None = None,
        max_steps: int | None = None,
        beams_deg: Sequence[float] | None = None,
        grip_band: tuple[float, float] | None = None,
    ) -> None:
        sc = scenario if isinstance(scenario, Scenario) else scenario_io.load(scenario)
        if sc.vehicle.model != "dynamic":
            raise InputError(
                f"{sc.name}: the fast path drives the dynamic vehicle model only "
                f"(this scenario's is {sc.vehicle.model!r}: use the reference path)"
            )
        if sc.sensors.noisy:
            raise InputError(f"{sc.name}: noisy sensors are not on the fast path")
        self.scenario = sc
        self.num_envs = num_envs
        self.grip_band = check_band(grip_band, "grip band", GRIP_LIMITS)
        self.grips = np.full(num_envs, sc.vehicle.grip)
        """Each env's tyre grip: the scenario's, or its episode's draw from the band."""
        names = [termination] * num_envs if isinstance(termination, str) else list(termination)
        if len(names) != num_envs:
            raise InputError(f"{len(names)} termination schemes for {num_envs} envs")
        self.terminations = [termination_scheme(name) for name in names]
        self.termination = self.terminations[0]
        self.reward_fn = reward_function(reward)
        self.features = feature_set(features or sc.sensors.features)
        episode = sc.episode
        self.max_steps = max_steps or episode.max_steps
        backend = make_backend(sc)  # the scenario's own geometry; no simulation runs
        try:
            self.track = backend.track
            self.lanes = backend.lane_count
            road_track = getattr(backend, "road_track", None)
        finally:
            backend.close()
        self._edge_of_point = None if road_track is None else road_track.edge_of_point
        self._placement = BackendBase(sc, self.track, self.lanes)
        self._beams_deg = beams_deg
        self._sumo_seed_first = sc.backend == "sumo"  # SumoBackend draws its seed first
        self._compile_constants()
        n, opponents = num_envs, sc.opponents.count
        self.car = np.zeros((n, 9))
        self.gear = np.zeros(n, dtype=np.int64)
        self.rpm = np.zeros(n)
        self.lap = np.zeros((n, 7))
        self.steps = np.zeros(n, dtype=np.int64)
        self.damage = np.zeros(n)
        self.contact = np.zeros(n, dtype=np.bool_)
        self.opp = np.zeros((n, opponents, OPP_SIZE))
        self.target = np.zeros((n, opponents))
        self.opp_xy = np.zeros((n, opponents, 3))
        self.ego_push = np.zeros((n, 2))
        self._ego_seen = np.zeros((n, opponents, 2))
        self.scr = np.zeros((n, k.SCR_SIZE))
        self.obs = np.zeros((n, self.features.size), dtype=np.float32)
        self.reward = np.zeros(n)
        self.cause = np.zeros(n, dtype=np.int64)
        self._ux = np.zeros((n, 19))
        self._uy = np.zeros((n, 19))
        self.rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(n)]

    def _compile_constants(self) -> None:
        """The Track, the vehicle and the task as the kernel's arrays."""
        t = self.track
        self._tr = np.ascontiguousarray(
            np.stack(
                [
                    t.points[:, 0], t.points[:, 1], np.roll(t.points, -1, 0)[:, 0] - t.points[:, 0],
                    np.roll(t.points, -1, 0)[:, 1] - t.points[:, 1], t.segment_lengths, t.s,
                    t.headings, t.widths / 2.0, t.curvature, t.is_curve.astype(float),
                    *edge_spans(t, self._edge_of_point),
                ]
            )
        )  # fmt: skip
        self._edges, self._first_l, self._first_r, self._n_left = t.rays.arrays()
        self._widths = np.ascontiguousarray(t.widths)
        beams = self.scenario.sensors.beams_deg if self._beams_deg is None else self._beams_deg
        problem = beams_problem(beams)
        if problem:
            raise InputError(f"beams_deg: {problem}")
        self._beams = -np.radians(np.asarray(beams, dtype=float))
        v = self.scenario.vehicle
        self._vehicle = v.vector()
        wheels = (v.idle_rpm, v.wheel_radius, v.final_drive, v.drive_front_share)
        self._pv = np.array([*wheels, v.off_road_grip])
        self._upshift = np.asarray(v.upshift_kmh, dtype=float)
        self._ratios = np.asarray(v.gear_ratios, dtype=float)
        ep = self.scenario.episode
        substeps = ep.simulation_frequency // ep.policy_frequency
        highway = self._edge_of_point is not None  # highway-env's traffic (kernels)
        self._episode = np.array(
            [
                1.0 / ep.simulation_frequency, substeps, v.physics_dt, ep.policy_dt,
                self.max_steps, float(highway),
            ]
        )  # fmt: skip
        reward = self.reward_fn
        self._task = np.array(
            [
                [
                    k.REWARD_CODES[reward.name],
                    math.nan if reward.ending is None else reward.ending,
                    term.out_of_track, term.stuck, term.stuck_grace_steps, term.stuck_speed_kmh,
                    term.out_of_track_reward, k.FEATURE_CODES[self.features.name],
                ]
                for term in self.terminations
            ],
            dtype=float,
        )  # fmt: skip

    def reset_env(self, e: int, seed: int | None = None) -> np.ndarray:
        """Start env e's next episode; its observation."""
        if seed is not None:
            self.rngs[e] = np.random.default_rng(seed)
        rng = self.rngs[e]
        if self.grip_band is not None:  # LaneKeepingEnv's first draw
            self.grips[e] = float(rng.uniform(*self.grip_band))
        if self._sumo_seed_first:
            rng.integers(2**31 - 1)
        start = self._placement.start_state()
        self.car[e] = (
            start.x, start.y, start.yaw, start.speed, start.lateral_speed, start.yaw_rate,
            start.wheel_front, start.wheel_rear, start.long_accel,
        )  # fmt: skip
        self.gear[e], self.rpm[e] = start.gear, start.rpm
        for j in range(self.opp.shape[1]):
            s, lane, speed = self._placement.opponent_start(rng, j)
            self.opp[e, j] = 0.0
            self.opp[e, j, [k.OPP_S, k.OPP_LANE, k.OPP_V]] = (s, lane, speed)
            self.target[e, j] = speed
        self.steps[e], self.damage[e], self.contact[e] = 0, 0.0, False
        self.ego_push[e] = 0.0
        t = self._tr
        k.place_opponents(e, self.opp, t, self._widths, self.track.length, self.lanes, self.opp_xy)
        if self._edge_of_point is not None:  # highway-env's IDM vehicles, on their lanes
            highway_traffic.start(e, self.opp, self.opp_xy, t, self._widths, self.track.length,
                                  self.lanes)  # fmt: skip
        k.sense(e, True, 0.0, self.car, self.gear, self.rpm, self.lap, self.damage, self.opp_xy,
                t, self._edges, self._first_l, self._first_r, self._n_left, self.track.length,
                self._beams, self._ux, self._uy, self.scr)  # fmt: skip
        k.encode(int(self._task[e, 7]), self.scr[e], self.obs[e])
        self.cause[e] = k.GOES_ON
        return self.obs[e]

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """One policy step of every env (actions: N x 3, clipped into the action box)."""
        acts = np.ascontiguousarray(actions, dtype=float).reshape(self.num_envs, 3)
        if not np.isfinite(acts).all():
            raise ValueError("actions contain NaN or infinity")
        k.step_envs(
            acts, self.car, self.gear, self.rpm, self.lap, self.steps, self.damage, self.contact,
            self.opp, self.target, self.opp_xy, self.ego_push, self._ego_seen,
            self._tr, self._widths, self._edges,
            self._first_l, self._first_r, self._n_left, self.track.length, self.lanes,
            self._beams, self._ux, self._uy, self._vehicle, self._pv, self.grips, self._upshift,
            self._ratios, self._episode, self._task, self.scr, self.obs, self.reward, self.cause,
        )  # fmt: skip
        return self._outcome()

    def state(self, e: int) -> SCRState:
        """Env e's SCR state now, as the reference env's ``info["scr"]``."""
        row = self.scr[e]
        return SCRState(
            angle=float(row[k.ANGLE]), trackPos=float(row[k.TRACK_POS]),
            speedX=float(row[k.SPEED_X]), speedY=float(row[k.SPEED_Y]),
            track=row[k.TRACK0 : k.OPPONENT0].copy(), opponents=row[k.OPPONENT0 :].copy(),
            distFromStart=float(row[k.DIST_FROM_START]), distRaced=float(row[k.DIST_RACED]),
            laps=int(row[k.LAPS]), curLapTime=float(row[k.CUR_LAP_TIME]),
            lastLapTime=float(row[k.LAST_LAP_TIME]), damage=float(row[k.DAMAGE]),
            gear=int(row[k.GEAR]), rpm=float(row[k.RPM]),
            wheelSpinVel=row[k.WHEEL0 : k.WHEEL0 + 4].copy(),
            x=float(row[k.X]), y=float(row[k.Y]), yaw=float(row[k.YAW]),
            curvature=float(row[k.CURVATURE]), on_curve=bool(row[k.ON_CURVE]),
        )  # fmt: skip

    def opponents(self, e: int) -> list[tuple[float, float]]:
        return [(float(x), float(y)) for x, y, _ in self.opp_xy[e]]


class FastEnv(gym.Env[np.ndarray, np.ndarray]):
    """One fast-path env as a gymnasium env, with the reference env's ``info``
    (``scr``: the SCRState, ``termination``: the cause's name)."""

    metadata: dict[str, Any] = {"render_modes": [], "render_fps": 5}  # noqa: RUF012
    render_mode = None

    def __init__(self, scenario: str | Path | Scenario = "racetrack", **options: Any) -> None:
        self.batch = FastVecEnv(scenario, 1, **options)
        self.scenario = self.batch.scenario
        self.termination = self.batch.termination
        self.features = self.batch.features
        self.max_steps = self.batch.max_steps
        self.track = self.batch.track
        self.action_space = gym.spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float32)
        self.observation_space = gym.spaces.Box(
            self.features.low, self.features.high, dtype=np.float32
        )

    @property
    def feature_names(self) -> tuple[str, ...]:
        return self.features.names

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        obs = self.batch.reset_env(0, seed).copy()
        info = {"grip": float(self.batch.grips[0])} if self.batch.grip_band is not None else {}
        return obs, info | {"scr": self.batch.state(0), "termination": None}

    def step(self, action: np.ndarray):
        obs, reward, terminated, truncated, cause = self.batch.step(np.asarray(action)[None])
        info = {"scr": self.batch.state(0), "termination": k.CAUSES[int(cause[0])]}
        return obs[0].copy(), float(reward[0]), bool(terminated[0]), bool(truncated[0]), info
