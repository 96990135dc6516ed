"""One cell in its own process: ``python -m lkbench.bench.worker CELL_DIR``.

A crash of libsumo or torch takes down this process only. The cell starts from
scratch every time (whatever an interrupted attempt left in ``run/`` and ``eval/`` is
deleted first), trains, evaluates with the one evaluation protocol, and writes
``record.json`` last, atomically. Exit code 0 means the record is there.
"""

from __future__ import annotations

import shutil
import sys
import time
from pathlib import Path
from typing import Any

from lkbench.agents import one_torch_thread
from lkbench.bench.cells import CELL, PROGRESS, RECORD
from lkbench.records import read_json, write_json

#: Seconds between progress reports while an episode is running.
PROGRESS_INTERVAL_S = 1.0


def run_cell(cell_dir: Path) -> dict[str, Any]:
    """Train and evaluate the cell described by ``cell_dir/cell.json``; return its record."""
    one_torch_thread()  # before torch loads (train imports it)
    from lkbench.evaluation import evaluate
    from lkbench.runinfo import run_info
    from lkbench.train import Convergence, TrainConfig, load_run, train

    cell = read_json(cell_dir / CELL)
    for partial in ("run", "eval", RECORD, PROGRESS):
        target = cell_dir / partial
        if target.is_dir():
            shutil.rmtree(target)
        else:
            target.unlink(missing_ok=True)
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
        out=cell_dir / "run",
        termination=cell["termination"],
        seed=cell["seed"],
        steps=cell["steps"],
        hp=cell["hp"],
        reward=cell["reward"],
        learned_laps=cell["learned_laps"],
        max_episode_steps=cell["max_episode_steps"],
        stop_when_learned=cell.get("stop_when_learned", False),  # absent in older cells
    )
    summary = train(config, on_step=report)
    _cfg, agent, env = load_run(cell_dir / "run")
    result = evaluate(env, agent, episodes=cell["eval_episodes"], out=cell_dir / "eval")
    env.close()
    record = {
        "cell_id": cell["cell_id"],
        "cell": cell,
        "summary": summary,
        "eval": {"mean": result["mean"], "per_episode": result["per_episode"]},
        "wall_time_s": round(time.perf_counter() - start, 2),
        "run": run_info(),
    }
    write_json(cell_dir / RECORD, record)
    (cell_dir / PROGRESS).unlink(missing_ok=True)
    return record


def main() -> None:
    if len(sys.argv) != 2:
        print("usage: python -m lkbench.bench.worker CELL_DIR", file=sys.stderr)
        sys.exit(2)
    run_cell(Path(sys.argv[1]))


if __name__ == "__main__":
    main()
