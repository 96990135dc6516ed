"""A run resumed from its checkpoint continues the uninterrupted run exactly, and a
bench cell interrupted mid-training resumes so."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from lkbench.run.checkpoints import latest
from lkbench.run.train import train
from lkbench.testing import episode_rows, tiny_config


class _Killed(Exception):
    """Stands for a kill after the run's first checkpoint past half its budget."""


def _interrupt(config, steps: int) -> None:
    def stop(step: int, _convergence) -> None:
        if step >= steps // 2 and (Path(config.out) / "checkpoint").is_dir():
            raise _Killed

    with pytest.raises(_Killed):
        train(config, on_step=stop)


@pytest.mark.parametrize("algo", ["qlearn", "dqn", "dqn-noreplay", "ddac"])
def test_a_resumed_run_is_the_uninterrupted_run(tmp_path, algo):
    steps = 1500
    full = dataclasses.replace(tiny_config(algo, tmp_path / "full", steps=steps),
                               checkpoint_every_s=0)  # fmt: skip
    train(full)
    cut = dataclasses.replace(full, out=tmp_path / "cut")
    _interrupt(cut, steps)
    _checkpoint, state = latest(cut.out)
    assert 0 < state.step < steps
    train(cut, resume=True)
    assert episode_rows(cut.out) == episode_rows(full.out)


def test_an_interrupted_bench_cell_resumes_from_its_checkpoint(tmp_path):
    from lkbench.bench.cells import expand
    from lkbench.bench.runner import prepare
    from lkbench.bench.suites import load_suite
    from lkbench.bench.worker import run_cell, train_config

    suite_file = tmp_path / "s.yml"
    suite_file.write_text(
        "algorithms: [dqn]\nterminations: [none]\nscenarios: [racetrack]\nseeds: [0, 1]\n"
        "steps: {dqn: 1200}\nmax_episode_steps: 120\nlearned_laps: 1\neval_episodes: 1\n"
        "curve_points: 3\nhyperparameters:\n  dqn: {learning_starts: 100}\n"
    )
    suite = load_suite(suite_file)
    cells = [dataclasses.replace(c, seed=0) for c in expand(suite)]  # the same cell twice
    one, two = (tmp_path / "a", tmp_path / "b")
    for results in (one, two):
        (results / suite.name).mkdir(parents=True)
        prepare(suite, cells[:1], results)
    (cell_id,) = [c.cell_id for c in cells[:1]]
    whole, cut = one / suite.name / cell_id, two / suite.name / cell_id
    run_cell(whole)
    cell = json.loads((cut / "cell.json").read_text())
    config = dataclasses.replace(train_config(cell, cut), checkpoint_every_s=0)
    _interrupt(config, 1200)
    record = run_cell(cut)
    assert json.loads((cut / "run" / "config.json").read_text())["resumed"]
    assert episode_rows(cut / "run") == episode_rows(whole / "run")
    assert record["curve"] == json.loads((whole / "record.json").read_text())["curve"]
