"""One cell in its own process: ``python -m lkbench.bench.worker CELL_DIR``.

A crash of libsumo or torch takes down this process only. A reference cell (a
scripted driver) is evaluated without training. The cell starts from
scratch every time (whatever an interrupted attempt left in ``run/`` and ``eval/`` is
deleted first), trains (evaluating its learning curve on the way), evaluates at the
end of its budget with protocol 2 (scheme ``none``, fixed seeds), and writes
``record.json`` last, atomically. Exit code 0 means the record is there.
"""

from __future__ import annotations

import shutil
import sys
import time
from pathlib import Path
from typing import Any

from lkbench.agents import one_torch_thread
from lkbench.bench.cells import (
    CELL,
    EVAL,
    PROGRESS,
    PROTOCOL,
    RECORD,
    RUN,
    eval_dir,
    is_reference,
    run_dir,
)
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_json

#: Seconds between progress reports while an episode is running.
PROGRESS_INTERVAL_S = 1.0


def run_cell(cell_dir: Path) -> dict[str, Any]:
    """Train and evaluate the cell described by ``cell_dir/cell.json`` (a reference
    cell: evaluate its scripted driver); return its record."""
    one_torch_thread()  # before torch loads (train imports it)
    cell = read_json(cell_dir / CELL)
    if cell.get("protocol", 1) != PROTOCOL:
        raise InputError(
            f"{cell_dir}: a cell of protocol {cell.get('protocol', 1)}; this lkbench runs "
            f"protocol {PROTOCOL} (run the cell with the code that made it)"
        )
    for partial in (RUN, EVAL, RECORD, PROGRESS):
        target = cell_dir / partial
        if target.is_dir():
            shutil.rmtree(target)
        else:
            target.unlink(missing_ok=True)
    record = run_reference(cell) if is_reference(cell) else run_training(cell, cell_dir)
    write_json(cell_dir / RECORD, record)
    (cell_dir / PROGRESS).unlink(missing_ok=True)
    return record


def run_reference(cell: dict[str, Any]) -> dict[str, Any]:
    """A reference cell's record: its scripted driver through the one evaluation."""
    from lkbench.agents.scripted import make_policy, scripted_policy
    from lkbench.run.evaluation import evaluate
    from lkbench.run.provenance import run_info
    from lkbench.task.env import LaneKeepingEnv

    start = time.perf_counter()
    env = LaneKeepingEnv(
        cell["scenario"],
        termination=cell["termination"],
        max_steps=cell["max_episode_steps"],
        beams_deg=scripted_policy(cell["driver"]).beams_deg,
    )
    policy = make_policy(cell["driver"], env.track, env.scenario.vehicle, cell["seed"])
    result = evaluate(env, policy, episodes=cell["eval_episodes"])
    env.close()
    return {
        "cell_id": cell["cell_id"],
        "cell": cell,
        "eval": {"mean": result["mean"], "per_episode": result["per_episode"]},
        "wall_time_s": round(time.perf_counter() - start, 2),
        "run": run_info(),
    }


def run_training(cell: dict[str, Any], cell_dir: Path) -> dict[str, Any]:
    """A training cell's record: train, then the one evaluation of the trained policy."""
    from lkbench.run.curve import final_row, read_curve
    from lkbench.run.evaluation import EVAL_TERMINATION, evaluate
    from lkbench.run.provenance import run_info
    from lkbench.run.train import Convergence, TrainConfig, load_run, train

    start = time.perf_counter()
    last_report = [0.0]

    def report(step: int, conv: Convergence) -> None:
        now = time.perf_counter()
        if now - last_report[0] >= PROGRESS_INTERVAL_S:
            last_report[0] = now
            write_json(
                cell_dir / PROGRESS,
                {
                    "step": step,
                    "steps": cell["steps"],
                    "episode": conv.episodes,
                    "best_laps": conv.best_laps,
                },
            )

    config = TrainConfig(
        algo=cell["algo"],
        scenario=cell["scenario"],
        out=run_dir(cell_dir).path,
        termination=cell["termination"],
        seed=cell["seed"],
        steps=cell["steps"],
        hp=cell["hp"],
        reward=cell["reward"],
        learned_laps=cell["learned_laps"],
        max_episode_steps=cell["max_episode_steps"],
        stop_when_learned=cell["stop_when_learned"],
        curve_points=cell["curve_points"],
        curve_episodes=cell["curve_episodes"],
    )
    summary = train(config, on_step=report)
    run = run_dir(cell_dir)
    _cfg, agent, env = load_run(run.path, termination=EVAL_TERMINATION)
    result = evaluate(env, agent, episodes=cell["eval_episodes"], out=eval_dir(cell_dir).path)
    env.close()
    curve = read_curve(run.curve)
    if cell["curve_points"]:
        ended = summary["steps_trained"]
        curve.append(final_row(cell["curve_points"], ended, result, cell["curve_episodes"]))
    return {
        "cell_id": cell["cell_id"],
        "cell": cell,
        "summary": summary,
        "eval": {"mean": result["mean"], "per_episode": result["per_episode"]},
        "curve": curve,
        "wall_time_s": round(time.perf_counter() - start, 2),
        "run": run_info(),
    }


def main() -> None:
    if len(sys.argv) != 2:
        print("usage: python -m lkbench.bench.worker CELL_DIR", file=sys.stderr)
        sys.exit(2)
    run_cell(Path(sys.argv[1]))


if __name__ == "__main__":
    main()
