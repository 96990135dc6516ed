"""A third-party contestant package, installed into a fresh virtual environment,
enters through the entry point ``lkbench.algorithms``: ``lkbench algos`` lists it, a
suite naming it runs through ``lkbench bench`` on both executors, and its rows are on
the leaderboard with the built-ins'."""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from lkbench.core.jsonio import read_json

PACKAGE = Path(__file__).resolve().parents[1] / "data" / "lkbench-hillclimb"
SUITE = """\
description: a plugin's contestant beside a built-in
algorithms: [hillclimb, qlearn]
terminations: [none]
scenarios: [racetrack]
seeds: [0]
steps: {hillclimb: 400, qlearn: 400}
max_episode_steps: 200
learned_laps: 1
eval_episodes: 1
curve_points: 2
"""


@pytest.fixture(scope="module")
def venv(tmp_path_factory) -> Path:
    """A fresh venv that sees this environment's packages (lkbench and its
    dependencies: a .pth file adds this environment's site directories, with their own
    .pth files, such as an editable install's) and has the plugin installed in it alone."""
    root = tmp_path_factory.mktemp("plugin") / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(root)], check=True)
    site = Path(sysconfig.get_path("purelib", vars={"base": str(root), "platbase": str(root)}))
    parents = {sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
    lines = [f"import site; site.addsitedir({path!r})" for path in sorted(parents)]
    (site / "_parent_environment.pth").write_text("\n".join(lines) + "\n")
    python = root / "bin" / "python"
    source = root.parent / "lkbench-hillclimb"  # a copy: pip builds inside the source tree
    shutil.copytree(PACKAGE, source)
    subprocess.run(
        [str(python), "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--no-index", str(source)],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    return python


def _lkbench(python: Path, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(python), "-m", "lkbench", *args], capture_output=True, text=True, timeout=600, cwd=cwd
    )


def test_the_plugin_is_not_seen_outside_its_environment():
    from lkbench.agents.discovery import registered

    assert "hillclimb" not in registered()


@pytest.mark.slow
def test_lkbench_algos_lists_the_plugin_with_its_origin(venv):
    listed = _lkbench(venv, "algos")
    assert listed.returncode == 0, listed.stderr
    line = next(x for x in listed.stdout.splitlines() if x.startswith("hillclimb"))
    assert "entry point lkbench_hillclimb:contestant (lkbench-hillclimb 0.1.0)" in line
    assert "window = 200" in listed.stdout


@pytest.mark.slow
@pytest.mark.parametrize("executor", ["local", "ray"])
def test_a_suite_naming_the_plugin_runs_and_reaches_the_leaderboard(venv, tmp_path, executor):
    if executor == "ray":
        pytest.importorskip("ray")
    suite = tmp_path / "plugin.yml"
    suite.write_text(SUITE)
    results, boards = tmp_path / "results", tmp_path / "boards"
    ran = _lkbench(venv, "bench", "--suite", str(suite), "--results", str(results),
                   "--executor", executor, "--workers", "2", "--allow-dirty")  # fmt: skip
    assert ran.returncode == 0, ran.stderr
    records = [read_json(p) for p in (results / "plugin").glob("hillclimb-*/record.json")]
    assert len(records) == 1
    cell = records[0]["cell"]
    assert cell["algo"] == "hillclimb" and cell["identity"]["contestant_version"] == "0.1.0"
    assert cell["identity"]["contestant_origin"].startswith("entry point lkbench_hillclimb")
    board = _lkbench(venv, "leaderboard", "--results", str(results), "--out", str(boards))
    assert board.returncode == 0, board.stderr
    table = (boards / "plugin.md").read_text()
    assert "| racetrack (highway) | hillclimb | none |" in table
    assert "| qlearn |" in table
    verified = _lkbench(venv, "results", "verify", str(results))
    assert verified.returncode == 0, verified.stdout + verified.stderr
