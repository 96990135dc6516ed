"""One cell in its own process: ``python -m lkbench.bench.worker CELL_DIR``.

A crash of libsumo or torch takes down this process only. A reference cell (a
scripted driver) is evaluated without training. A cell interrupted during training
resumes from the last checkpoint of its ``run/`` (``train --resume``: the same
episodes as an uninterrupted cell); otherwise it starts from scratch (whatever an
attempt left is deleted first). It trains (evaluating its learning curve on the
way), evaluates at the end of its budget with protocol 2 (scheme ``none``, fixed
seeds), and writes ``record.json`` last, atomically. Exit code 0 means the record is
there. A fast-path batch interrupted during training resumes from its checkpoint
(:mod:`lkbench.run.batch_state`) in the same way.
"""

from __future__ import annotations

import shutil
import sys
import time
from pathlib import Path
from typing import Any

from lkbench.agents import one_thread_per_process
from lkbench.bench.cells import (
    CELL,
    EVAL,
    LOG,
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
from lkbench.run.checkpoints import has_checkpoint

#: Seconds between progress reports while an episode is running.
PROGRESS_INTERVAL_S = 1.0


def _prepare(cell_dir: Path, resumable: bool = False) -> dict[str, Any]:
    """A cell's configuration, its directory cleared of an interrupted attempt (but
    for its training run when it is ``resumable``: it has a checkpoint)."""
    cell = read_json(cell_dir / CELL)
    if cell.get("protocol", 1) != PROTOCOL:
        raise InputError(
            f"{cell_dir}: a cell of protocol {cell.get('protocol', 1)}; this lkbench runs "
            f"protocol {PROTOCOL} (run the cell with the code that made it)"
        )
    for partial in (EVAL, RECORD, PROGRESS) if resumable else (RUN, EVAL, RECORD, PROGRESS):
        target = cell_dir / partial
        if target.is_dir():
            shutil.rmtree(target)
        else:
            target.unlink(missing_ok=True)
    return cell


def _finish(cell_dir: Path, record: dict[str, Any]) -> dict[str, Any]:
    write_json(cell_dir / RECORD, record)
    (cell_dir / PROGRESS).unlink(missing_ok=True)
    return record


def run_cell(cell_dir: Path) -> dict[str, Any]:
    """Train and evaluate the cell described by ``cell_dir/cell.json`` (a reference
    cell: evaluate its scripted driver); return its record."""
    one_thread_per_process()  # before torch loads (train imports it)
    resume = has_checkpoint(run_dir(cell_dir).path)
    cell = _prepare(cell_dir, resumable=resume)
    if is_reference(cell):
        return _finish(cell_dir, run_reference(cell))
    from lkbench.run.train import train

    start = time.perf_counter()
    reports = _Reports([cell_dir], cell["steps"])
    summary = train(
        train_config(cell, cell_dir), on_step=lambda step, c: reports(step, [c]), resume=resume
    )
    return _finish(cell_dir, evaluated_record(cell, cell_dir, summary, start))


def run_batch(cell_dirs: list[Path]) -> list[dict[str, Any]]:
    """Train fast-path cells that share everything but seed and scheme as one batch
    (:func:`lkbench.run.batch.train_batch`), then evaluate and record each."""
    one_thread_per_process()
    from lkbench.run.batch import train_batch
    from lkbench.run.batch_state import checkpoint_path

    resume = checkpoint_path(run_dir(cell_dirs[0]).path).is_file()
    cells = [_prepare(d, resumable=resume) for d in cell_dirs]
    for other in cell_dirs[1:]:
        with (other / LOG).open("a") as log:
            log.write(f"trained in a batch of {len(cell_dirs)}: see {cell_dirs[0] / LOG}\n")
    start = time.perf_counter()
    configs = [train_config(c, d) for c, d in zip(cells, cell_dirs, strict=True)]
    summaries = train_batch(
        configs,
        on_step=_Reports(cell_dirs, cells[0]["steps"]),
        resume=resume,
        device=cells[0].get("device", "cpu"),
    )
    return [
        _finish(d, evaluated_record(c, d, s, start))
        for c, d, s in zip(cells, cell_dirs, summaries, strict=True)
    ]


class _Reports:
    """Writes each cell's progress.json at most every PROGRESS_INTERVAL_S."""

    def __init__(self, cell_dirs: list[Path], steps: int) -> None:
        self.cell_dirs, self.steps, self.last = cell_dirs, steps, 0.0

    def __call__(self, step: int, convergences: list[Any]) -> None:
        now = time.perf_counter()
        if now - self.last < PROGRESS_INTERVAL_S:
            return
        self.last = now
        for cell_dir, conv in zip(self.cell_dirs, convergences, strict=True):
            progress = {"step": step, "steps": self.steps, "episode": conv.episodes}
            write_json(cell_dir / PROGRESS, progress | {"best_laps": conv.best_laps})


def run_reference(cell: dict[str, Any]) -> dict[str, Any]:
    """A reference cell's record: its scripted driver through the one evaluation, on
    the cell's path; on a track set, on each of its tracks (``tracks``: a row each)."""
    from lkbench.agents.scripted import scripted_policy
    from lkbench.run.evaluation import episode_means
    from lkbench.run.generalization import drive_tracks, reference_policy, track_rows
    from lkbench.run.provenance import run_info
    from lkbench.scenario.tracksets import is_track_set, track_set
    from lkbench.task.env import LaneKeepingEnv

    start = time.perf_counter()
    options = {
        "termination": cell["termination"],
        "max_steps": cell["max_episode_steps"],
        "beams_deg": scripted_policy(cell["driver"]).beams_deg,
    }

    def env_of(scenario: str) -> Any:
        if cell.get("path") == "fast":
            from lkbench.fast.env import FastEnv

            return FastEnv(scenario, **options)
        return LaneKeepingEnv(scenario, **options)

    scenario = cell["scenario"]
    tracks = track_set(scenario) if is_track_set(scenario) else [scenario]
    driver = reference_policy(cell["driver"], cell["seed"])
    results = drive_tracks(driver, tracks, env_of, cell["eval_episodes"])
    episodes = [row for _, result in results for row in result["per_episode"]]
    record = {
        "cell_id": cell["cell_id"],
        "cell": cell,
        "eval": {"mean": episode_means(episodes), "per_episode": episodes},
        "wall_time_s": round(time.perf_counter() - start, 2),
        "run": run_info(),
    }
    return record | ({"tracks": track_rows(results)} if is_track_set(scenario) else {})


def train_config(cell: dict[str, Any], cell_dir: Path):
    """The training configuration of a cell (its run directory inside the cell's)."""
    from lkbench.agents.contestant import recorded_spec
    from lkbench.run.train import TrainConfig

    return TrainConfig(
        algo=recorded_spec(cell),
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
        grip_band=cell.get("grip_band"),
    )


def evaluated_record(
    cell: dict[str, Any], cell_dir: Path, summary: dict[str, Any], start: float
) -> dict[str, Any]:
    """A trained cell's record: the evaluation at the end of its budget (protocol 2:
    scheme none, fixed seeds, on the path it trained on) and its learning curve."""
    from lkbench.run.curve import final_row, read_curve
    from lkbench.run.evaluation import EVAL_TERMINATION, evaluate
    from lkbench.run.provenance import run_info
    from lkbench.run.train import load_run

    run = run_dir(cell_dir)
    _cfg, agent, env = load_run(run.path, termination=EVAL_TERMINATION)
    result = evaluate(env, agent, episodes=cell["eval_episodes"], out=eval_dir(cell_dir).path)
    env.close()
    curve = read_curve(run.curve)
    if cell["curve_points"]:
        ended = summary["steps_trained"]
        curve.append(final_row(cell["curve_points"], ended, result, cell["curve_episodes"]))
    held_out = (
        {"generalization": scored_on_tracks(cell, run.path)} if cell.get("test_tracks") else {}
    )
    return {
        "cell_id": cell["cell_id"],
        "cell": cell,
        "summary": summary,
        "eval": {"mean": result["mean"], "per_episode": result["per_episode"]},
        "curve": curve,
        **held_out,
        "wall_time_s": round(time.perf_counter() - start, 2),
        "run": run_info(),
    }


def scored_on_tracks(cell: dict[str, Any], run: Path) -> dict[str, Any]:
    """A cell's policy on its scored training tracks and on its held-out tracks: a row
    per track each (the reference cells hold the reference driver's)."""
    from lkbench.bench.cells import scored_training_tracks
    from lkbench.run.generalization import run_on_tracks

    train = scored_training_tracks(cell["scenario"], cell["test_tracks"])
    test, episodes = cell["test_tracks"], cell["test_episodes"]
    scored = {
        "train": {"tracks": train, "rows": run_on_tracks(run, train, episodes)},
        "test": {"tracks": test, "rows": run_on_tracks(run, test, episodes)},
    }
    band = cell.get("test_grip_band")
    if band is not None:
        rows = run_on_tracks(run, test, episodes, grip_band=tuple(band))
        scored["test_grip"] = {"tracks": test, "grip_band": list(band), "rows": rows}
    return scored


def main() -> None:
    if len(sys.argv) < 2:
        print("usage: python -m lkbench.bench.worker CELL_DIR [CELL_DIR...]", file=sys.stderr)
        sys.exit(2)
    dirs = [Path(arg) for arg in sys.argv[1:]]
    first = read_json(dirs[0] / CELL)
    if len(dirs) == 1 and (is_reference(first) or first.get("path") != "fast"):
        run_cell(dirs[0])  # a scripted driver evaluates alone on either path
    else:
        run_batch(dirs)


if __name__ == "__main__":
    main()
