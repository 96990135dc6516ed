"""One source of truth for settings: the reported suites train what ``lkbench train``
trains by default (lkbench/hyperparams/*.yml), with nothing repeated in a suite."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from lkbench.agents.builtin import BUILTINS
from lkbench.agents.contestant import as_dict
from lkbench.bench.cells import expand
from lkbench.bench.suites import bundled_suites, load_suite
from lkbench.core.jsonio import read_json

#: Bundled suites that are short on purpose (a first run, the CI's harness check):
#: their descriptions say so, and they are never reported.
SHORT = {"quick", "smoke"}


@pytest.mark.parametrize("name", bundled_suites())
def test_every_bundled_suite_trains_the_default_settings(name):
    suite = load_suite(name)
    if name in SHORT:
        assert not suite.reported and (suite.steps or suite.max_episode_steps)
        return
    assert not suite.steps and not suite.hyperparameters, f"{name} repeats settings"
    for cell in expand(suite):
        defaults = as_dict(BUILTINS[cell.algo].hyperparameters(cell.identity["scenario"], {}))
        assert cell.identity["hyperparameters"] == defaults
        assert cell.steps == defaults["total_steps"]


def test_the_benchmark_budgets_are_the_defaults():
    budgets = {name: c.hyperparameters("racetrack", {}).total_steps for name, c in BUILTINS.items()}
    assert budgets == {
        "qlearn": 150_000, "dqn": 80_000, "dqn-noreplay": 400_000,
        "ddac": 80_000, "td3": 80_000, "sac": 80_000,
    }  # fmt: skip


def test_train_with_no_options_records_the_suites_settings(tmp_path):
    """``lkbench train --algo dqn-noreplay --scenario racetrack`` starts the reported
    suites' run (its config.json says so); stopped once it has written its config."""
    out = tmp_path / "run"
    command = [sys.executable, "-m", "lkbench", "train", "--algo", "dqn-noreplay",
               "--scenario", "racetrack", "--out", str(out)]  # fmt: skip
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while not (out / "config.json").is_file() and time.monotonic() < deadline:
            assert process.poll() is None, process.stderr.read().decode() if process.stderr else ""
            time.sleep(0.2)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    config = read_json(out / "config.json")
    standard = next(c for c in expand(load_suite("standard")) if c.algo == "dqn-noreplay")
    assert config["steps"] == 400_000 == standard.steps
    assert config["hyperparameters"] == standard.identity["hyperparameters"]
