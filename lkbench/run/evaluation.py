"""The one episode loop and the one evaluation protocol of lkbench.

Every number in lkbench comes from :func:`run_episode`: ``lkbench drive``, the test
helpers and :func:`evaluate` (fixed evaluation seeds, deterministic actions), which
every leaderboard number comes from.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lkbench.agents.scripted import Policy
from lkbench.core.errors import InputError
from lkbench.core.jsonio import write_json
from lkbench.run.rundir import EvalDir
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.lane_metrics import LANE_METRICS, lane_keeping_metrics
from lkbench.task.metrics import EpisodeMetrics
from lkbench.task.render import write_video
from lkbench.task.sensors import SCRState

if TYPE_CHECKING:
    from lkbench.fast.env import FastEnv

#: Seeds of evaluation episode k: fixed, and disjoint from training seeds (< 10^6).
EVAL_SEED_BASE = 1_000_000
#: The scheme of every evaluation of benchmark protocol 2, whatever the cell trained
#: under: the car drives on after leaving the road, so leaving it shows in the
#: off-track share instead of ending the episode.
EVAL_TERMINATION = "none"

TRAJECTORY_FIELDS = (
    "step",
    "x",
    "y",
    "s",
    "trackPos",
    "steer",
    "accel",
    "brake",
    "speedX",
    "on_curve",
)
#: Decimals each trajectory field is written with: 1 cm of position, 0.001 of trackPos
#: and of the controls, 0.1 km/h (the figures' resolution, far finer than a pixel).
TRAJECTORY_DECIMALS = {
    "x": 2, "y": 2, "s": 2, "trackPos": 3, "steer": 3, "accel": 3, "brake": 3, "speedX": 1,
}  # fmt: skip


@dataclass
class EpisodeRecord:
    """One episode: its metrics, and (when asked for) its trajectory rows."""

    summary: dict
    max_abs_track_pos: float
    trajectory: list[tuple] = field(default_factory=list)
    observations: list[np.ndarray] = field(default_factory=list)


StepHook = Callable[[int, SCRState], None]


class LaneRecorder:
    """The per-step values the lane-keeping metrics need (:mod:`lkbench.task.lane_metrics`)."""

    def __init__(self, track: Any) -> None:
        self.track = track
        self.rows: list[tuple[float, float, float, float, float, float, float]] = []

    def add(self, state: SCRState) -> None:
        self.add_values(
            state.trackPos, state.distFromStart, state.speedX, state.speedY, state.yaw,
            state.angle, state.distRaced,
        )  # fmt: skip

    def add_values(
        self, track_pos: float, s: float, speed_x: float, speed_y: float, yaw: float,
        angle: float, raced: float,
    ) -> None:  # fmt: skip
        """One step's values (``s``: the distance from the start, where the half width
        is read)."""
        half = 0.5 * float(self.track.widths[self.track.index_at(s)])
        self.rows.append((track_pos, half, speed_x, speed_y, yaw, angle, raced))

    def metrics(self, dt: float) -> dict[str, float | None]:
        if not self.rows:
            return dict.fromkeys(LANE_METRICS)
        track_pos, half, speed_x, speed_y, yaw, angle, raced = np.array(self.rows).T
        return lane_keeping_metrics(track_pos, half, speed_x, speed_y, yaw, dt, angle, raced)


def run_episode(
    env: LaneKeepingEnv | FastEnv,
    policy: Policy,
    seed: int,
    max_steps: int | None = None,
    record: bool = False,
    on_step: StepHook | None = None,
    frames: list[np.ndarray] | None = None,
) -> EpisodeRecord:
    """Run one episode of ``policy`` from ``env.reset(seed=seed)``.

    ``record`` keeps the trajectory and observations; ``on_step(step, state)`` is
    called after every step (progress bars); ``frames`` receives ``env.render()`` after
    the reset and every step (an env made with ``render_mode="rgb_array"``: videos).
    """
    obs, info = env.reset(seed=seed)
    if frames is not None:
        frames.append(_frame(env))
    metrics = EpisodeMetrics(env.scenario.episode.policy_dt)
    lane = LaneRecorder(env.track)
    limit = max_steps or env.max_steps
    worst = 0.0
    rec = EpisodeRecord({}, 0.0)
    if record:
        rec.observations.append(obs)
    for step in range(1, limit + 1):
        action = policy.act(obs, info["scr"])
        obs, reward, terminated, truncated, info = env.step(action)
        state = info["scr"]
        metrics.update(state, float(action[0]), reward, info["termination"])
        lane.add(state)
        worst = max(worst, abs(state.trackPos))
        if record:
            rec.observations.append(obs)
            rec.trajectory.append(
                (
                    step,
                    state.x,
                    state.y,
                    state.distFromStart,
                    state.trackPos,
                    float(action[0]),
                    float(action[1]),
                    float(action[2]),
                    state.speedX,
                    int(state.on_curve),
                )
            )
        if on_step is not None:
            on_step(step, state)
        if frames is not None:
            frames.append(_frame(env))
        if terminated or truncated:
            break
    rec.summary = metrics.summary() | lane.metrics(env.scenario.episode.policy_dt)
    rec.max_abs_track_pos = worst
    return rec


def evaluate(
    env: LaneKeepingEnv | FastEnv,
    policy: Policy,
    episodes: int = 3,
    out: Path | None = None,
    on_step: StepHook | None = None,
    video_dir: Path | None = None,
) -> dict:
    """Evaluate a policy on fixed seeds with deterministic actions; the leaderboard's
    only source of numbers. Writes ``eval.json`` and ``trajectory.csv.xz`` (episode 0)
    into ``out`` when given, and a video of each episode (``episode-<k>.mp4``) into
    ``video_dir`` (the env must render ``rgb_array``).
    """
    _check_observations(env, policy)
    if video_dir is not None and env.render_mode != "rgb_array":
        raise InputError("videos need an env made with render_mode='rgb_array'")
    records = []
    for k in range(episodes):
        frames: list[np.ndarray] | None = [] if video_dir is not None else None
        seed = EVAL_SEED_BASE + k
        records.append(
            run_episode(env, policy, seed, record=k == 0, on_step=on_step, frames=frames)
        )
        if frames is not None:
            fps = env.metadata["render_fps"]
            write_video(frames, Path(str(video_dir)) / f"episode-{k}.mp4", fps)
    result = evaluation_result(env, [rec.summary for rec in records])
    if out is not None:
        files = EvalDir(Path(out))
        files.path.mkdir(parents=True, exist_ok=True)
        write_json(files.result, result)
        files.write_trajectory(TRAJECTORY_FIELDS, records[0].trajectory, TRAJECTORY_DECIMALS)
    return result


def evaluation_result(env: Any, summaries: list[dict]) -> dict:
    """The evaluation's result from its episodes' summaries (episode k from evaluation
    seed k) on ``env`` (anything with the env's ``scenario``, ``termination`` and
    ``features``): each row with its collisions per km and whether it learned."""
    learned = env.scenario.episode.learned_laps
    rows = []
    for summary in summaries:
        s = dict(summary)
        km = max(s["distance_m"], 1e-9) / 1000.0
        s["collisions_per_km"] = s["collisions"] / km if s["distance_m"] > 0 else math.nan
        s["learned"] = s["laps"] >= learned
        rows.append(s)
    return {
        "scenario": env.scenario.name,
        "termination": env.termination.name,
        "features": env.features.name,
        "episodes": len(rows),
        "seeds": [EVAL_SEED_BASE + k for k in range(len(rows))],
        "learned_laps": learned,
        "per_episode": rows,
        "mean": episode_means(rows),
    }


def _frame(env: LaneKeepingEnv | FastEnv) -> np.ndarray:
    frame = env.render()
    if not isinstance(frame, np.ndarray):  # the fast path draws no frames
        raise InputError("frames need an env made with render_mode='rgb_array'")
    return frame


def _check_observations(env: LaneKeepingEnv | FastEnv, policy: Policy) -> None:
    """Refuse a trained agent on an env whose observation has other entries (another
    feature set): it would read every entry as the one it learned in its place."""
    trained_on = getattr(policy, "feature_names", None)
    if trained_on is not None and tuple(trained_on) != env.feature_names:
        raise InputError(
            f"the agent observes {len(trained_on)} entries ({', '.join(trained_on[:4])}, ...), "
            f"this env's feature set {env.features.name!r} {len(env.feature_names)} "
            f"({', '.join(env.feature_names[:4])}, ...): evaluate it with its own feature set"
        )


def episode_means(rows: list[dict]) -> dict:
    """The means over episodes of every number of their rows (a metric an episode
    could not measure, None, is left out of its mean; None when no episode measured
    it), and the learned share."""

    def number(v: Any) -> bool:
        return isinstance(v, int | float) and not isinstance(v, bool)

    keys = [k for k in rows[0] if all(number(r[k]) or r[k] is None for r in rows)]
    keys = [k for k in keys if any(number(r[k]) for r in rows)] + [
        k for k in keys if all(r[k] is None for r in rows)
    ]
    means: dict[str, float | None] = {}
    for k in keys:
        values = [r[k] for r in rows if r[k] is not None]
        means[k] = float(np.mean(values)) if values else None
    means["learned_share"] = float(np.mean([r["learned"] for r in rows]))
    return means


def scripted_lap_times(
    scenario: Any, drivers: tuple[str, ...] = ("centerline", "scr-simple")
) -> dict[str, float | None]:
    """Each scripted driver's last lap time (s) in one evaluation episode of a scenario
    (scheme none, the first evaluation seed); None when it did not complete a lap."""
    from lkbench.agents.scripted import make_policy, scripted_policy
    from lkbench.task.env import LaneKeepingEnv

    times: dict[str, float | None] = {}
    for driver in drivers:
        env = LaneKeepingEnv(
            scenario, termination=EVAL_TERMINATION, beams_deg=scripted_policy(driver).beams_deg
        )
        try:
            policy = make_policy(driver, env.track, env.scenario.vehicle, 0)
            summary = run_episode(env, policy, EVAL_SEED_BASE).summary
        finally:
            env.close()
        times[driver] = round(summary["last_lap_time_s"], 2) if summary["laps"] >= 2 else None
    return times


def with_lap_times(scenario: Any) -> Any:
    """The scenario with its scripted drivers' lap times added to its description
    (what ``lkbench scenario generate`` writes as a generated track's metadata)."""
    import dataclasses

    times = scripted_lap_times(scenario)
    said = ", ".join(
        f"{driver} {'no lap' if t is None else f'{t:.1f} s'}" for driver, t in times.items()
    )
    text = f"{scenario.description} Lap times (scheme none, {scenario.backend}): {said}."
    return dataclasses.replace(scenario, description=text.strip())
