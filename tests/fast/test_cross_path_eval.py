"""``lkbench eval --path``: a run of one path driven on the other path's simulator,
written beside the run's own evaluation (docs/fast-path.md, "Trained on one path,
evaluated on the other")."""

from __future__ import annotations

import dataclasses
import json

import pytest

from lkbench.fast.env import FastEnv
from lkbench.run.batch import train_batch
from lkbench.run.train import load_run
from lkbench.task.env import LaneKeepingEnv
from lkbench.testing import run_cli, tiny_config


@pytest.fixture(scope="module")
def fast_run(tmp_path_factory):
    """A Q-learning run the fast path trained (a batch of one)."""
    run = tmp_path_factory.mktemp("cross") / "run"
    train_batch([dataclasses.replace(tiny_config("qlearn", run, steps=300))])
    assert json.loads((run / "config.json").read_text())["path"] == "fast"
    return run


def test_a_run_is_loaded_on_the_path_asked_for(fast_run):
    for path, kind in ((None, FastEnv), ("fast", FastEnv), ("reference", LaneKeepingEnv)):
        _cfg, _agent, env = load_run(fast_run, path=path)
        assert type(env.unwrapped) is kind, path
        env.close()


@pytest.mark.slow
def test_eval_on_the_other_path_is_written_beside_the_run_s_own(fast_run):
    own = run_cli("eval", str(fast_run), "--episodes", "1")
    assert own.returncode == 0, own.stderr
    before = (fast_run / "eval.json").read_bytes()
    other = run_cli("eval", str(fast_run), "--episodes", "1", "--path", "reference")
    assert other.returncode == 0, other.stderr
    assert (fast_run / "eval.json").read_bytes() == before  # the run's own is kept
    crossed = json.loads((fast_run / "eval-on-reference" / "eval.json").read_text())
    assert crossed["scenario"] == "racetrack" and len(crossed["per_episode"]) == 1
    # the run's own path is no other path: its evaluation goes where a plain eval's goes
    same = run_cli("eval", str(fast_run), "--episodes", "1", "--path", "fast")
    assert same.returncode == 0, same.stderr
    assert not (fast_run / "eval-on-fast").exists()


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (("--path", "gpu"), "--path: choose one of reference, fast, not 'gpu'"),
        (
            ("--path", "reference", "--scenario", "gen-medium[0:2]"),
            "--path: generated tracks have no opponents, so both paths drive them alike",
        ),
    ],
)
def test_a_bad_path_is_one_line_exit_2(fast_run, arguments, message):
    refused = run_cli("eval", str(fast_run), *arguments)
    assert refused.returncode == 2
    assert refused.stderr.strip() == message
    assert not (fast_run / "eval-on-gpu").exists()
