"""The README's lap video: a trained run drives its first full lap, as a GIF.

    python docs/make_lap_video.py RUN_DIR docs/ddac-paper-track.gif [SCENARIO]

The evaluation's first episode (seed 1,000,000, deterministic actions) is driven once
to find the step that completes the first lap, then again, as deterministic, with
frames up to that step. Every second frame is kept (a GIF at twice real time).
SCENARIO drives another scenario than the run's own, with the run's feature set.
"""

from __future__ import annotations

import sys
from pathlib import Path

from lkbench.agents import one_thread_per_process
from lkbench.run.evaluation import EVAL_SEED_BASE, run_episode
from lkbench.run.train import load_run
from lkbench.task.render import write_video


def main(run_dir: str, out: str, scenario: str | None = None) -> None:
    one_thread_per_process()
    _cfg, agent, env = load_run(Path(run_dir), scenario, render_mode="rgb_array")
    laps: list[int] = []
    run_episode(env, agent, EVAL_SEED_BASE, on_step=lambda step, state: laps.append(state.laps))
    if 1 not in laps:
        sys.exit(f"{run_dir}: the evaluation episode completes no lap")
    lap_steps = laps.index(1) + 1
    frames: list = []
    run_episode(env, agent, EVAL_SEED_BASE, max_steps=lap_steps, frames=frames)
    env.close()
    path = write_video(frames[::2], Path(out), fps=env.metadata["render_fps"])
    print(f"{path}: {lap_steps} steps ({lap_steps / env.metadata['render_fps']:.0f} s) of driving")


if __name__ == "__main__":
    main(*sys.argv[1:])
