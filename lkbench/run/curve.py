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
        self.rows = list(kept)
        self._steps = steps[:-1]  # the last point is the final evaluation
        self._passed = int(kept[-1]["point"]) if kept else 0
        self._episodes = episodes
        self._make_eval_env = make_eval_env
        self._eval_env: LaneKeepingEnv | None = None
        self._path = path
        self._step = step
        self._write()

    def reset(self, **kwargs: Any):
        step = self._step()
        passed = sum(step >= s for s in self._steps)
        if passed > self._passed and self.policy is not None:
            self._passed = passed  # an episode that spans two points gives one row
            if self._eval_env is None:
                self._eval_env = self._make_eval_env()
            result = evaluate(self._eval_env, self.policy, episodes=self._episodes)
            self.rows.append(curve_row(passed, step, result))
            self._write()
        return self.env.reset(**kwargs)

    def _write(self) -> None:
        write_curve(self._path, self.rows)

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
