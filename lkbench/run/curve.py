"""The learning curve: the policy being trained, evaluated at evenly spaced points.

Protocol 2 evaluates every cell at ``points`` evenly spaced points of its budget, each
time on the fixed protocol (:func:`lkbench.run.evaluation.evaluate`: the first
``episodes`` evaluation seeds, scheme ``none``, the cell's episode cap). A point is
evaluated at the first training reset at or after its step, *before* the training
env resets: an evaluation mid-episode would interrupt the training episode, and SUMO
runs one simulation per process, so the evaluation env takes libsumo over and the
training env's reset takes it back. The training stream (its env's generator, the
agent's) is untouched: a run with a curve trains step for step as one without. The
last point, the end of the budget, is the cell's final evaluation.

Rows go to ``curve.csv`` of the run directory as they are measured.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym

from lkbench.agents.scripted import Policy
from lkbench.run.evaluation import episode_means, evaluate
from lkbench.task.env import LaneKeepingEnv

CURVE_FIELDS = (
    "point", "step", "episodes", "steps", "laps", "distance_m", "return",
    "mean_abs_track_pos", "off_track_share",
)  # fmt: skip


def curve_steps(total_steps: int, points: int) -> list[int]:
    """The steps of the curve's points: ``k * total / points`` for k = 1..points."""
    return [round(total_steps * k / points) for k in range(1, points + 1)]


def curve_row(point: int, step: int, result: dict[str, Any]) -> dict[str, Any]:
    """One curve row from an evaluation's result (its episodes' means)."""
    mean = result["mean"]
    return {"point": point, "step": step, "episodes": result["episodes"]} | {
        k: mean[k] for k in CURVE_FIELDS[3:]
    }


def final_row(points: int, step: int, result: dict[str, Any], episodes: int) -> dict[str, Any]:
    """The last point, from the final evaluation's first ``episodes`` episodes: the
    same episodes (fixed seeds, deterministic actions) as a curve point there."""
    first = result["per_episode"][:episodes]
    return curve_row(points, step, {"episodes": len(first), "mean": episode_means(first)})


class CurvePoints:
    """One run's curve points: which are due at a training reset, and the rows so far
    (written to ``curve.csv`` as each is added). The reference trainer's
    :class:`LearningCurve` and the fast path's batch trainer share this rule."""

    def __init__(
        self, steps: list[int], path: Path, kept: list[dict[str, Any]] | None = None
    ) -> None:
        """``steps``: the points' steps (the last is the final evaluation, not due
        here); ``kept``: a resumed run's rows."""
        self.steps = steps[:-1]
        self.rows = list(kept or [])
        self.passed = int(self.rows[-1]["point"]) if self.rows else 0
        self.path = path
        write_curve(path, self.rows)

    def due(self, step: int) -> int:
        """The last point passed at ``step`` if it is a new one, else 0 (an episode
        that spans two points gives one row)."""
        passed = sum(step >= s for s in self.steps)
        return passed if passed > self.passed else 0

    def add(self, point: int, step: int, result: dict[str, Any]) -> None:
        self.passed = point
        self.rows.append(curve_row(point, step, result))
        write_curve(self.path, self.rows)


class LearningCurve(gym.Wrapper):
    """Evaluates ``policy`` at the curve's points (all but the last), as the training
    env is about to reset; ``policy`` is set once the agent exists."""

    def __init__(
        self,
        env: gym.Env,
        steps: list[int],
        episodes: int,
        make_eval_env: Callable[[], LaneKeepingEnv],
        path: Path,
        kept: list[dict[str, Any]],
        step: Callable[[], int],
    ) -> None:
        """``steps``: the points' steps; ``kept``: a resumed run's rows; ``step()``:
        the training steps so far."""
        super().__init__(env)
        self.policy: Policy | None = None
        self.points = CurvePoints(steps, path, kept)
        self._episodes = episodes
        self._make_eval_env = make_eval_env
        self._eval_env: LaneKeepingEnv | None = None
        self._step = step

    def reset(self, **kwargs: Any):
        step = self._step()
        point = self.points.due(step)
        if point and self.policy is not None:
            if self._eval_env is None:
                self._eval_env = self._make_eval_env()
            result = evaluate(self._eval_env, self.policy, episodes=self._episodes)
            self.points.add(point, step, result)
        return self.env.reset(**kwargs)

    def close(self) -> None:
        if self._eval_env is not None:
            self._eval_env.close()
        super().close()


def write_curve(path: Path, rows: list[dict[str, Any]]) -> None:
    """curve.csv: every point measured so far (rewritten as each is added)."""
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CURVE_FIELDS)
        writer.writeheader()
        writer.writerows(rows)


def read_curve(path: Path) -> list[dict[str, Any]]:
    """The rows of a curve.csv, numbers as numbers (none when there is no file)."""
    if not path.is_file():
        return []
    with path.open(newline="") as f:
        return [
            {k: int(v) if k in ("point", "step", "episodes") else float(v) for k, v in row.items()}
            for row in csv.DictReader(f)
        ]
