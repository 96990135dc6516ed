"""Protocol 2's ties between records and code: ids hash the source and the budget run,
reported suites refuse uncommitted code, a suite never silently drops finished cells."""

from __future__ import annotations

from pathlib import Path

import pytest

from lkbench.bench import runner
from lkbench.bench.cells import PROTOCOL, expand
from lkbench.bench.runner import DirtyTree, SuiteChanged, check_clean, check_continuation
from lkbench.bench.suites import load_suite
from lkbench.core.jsonio import write_json
from lkbench.core.source import source_digest, source_files
from lkbench.testing import run_cli


def _suite(tmp_path: Path, extra: str = "") -> Path:
    path = tmp_path / "s.yml"
    path.write_text(
        "algorithms: [qlearn]\nterminations: [none]\nscenarios: [racetrack]\nseeds: [0]\n"
        "steps: {qlearn: 1234}\n" + extra
    )
    return path


def test_the_source_digest_covers_the_code_and_not_the_suites(tmp_path):
    for name in ("a", "b"):
        (tmp_path / name / "suites").mkdir(parents=True)
        (tmp_path / name / "m.py").write_text("x = 1\n")
        (tmp_path / name / "suites" / "s.yml").write_text(f"seeds: [{name!r}]\n")
    assert source_files(tmp_path / "a") == [Path("m.py")]
    assert source_digest(tmp_path / "a") == source_digest(tmp_path / "b")  # suites differ
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "m.py").write_text("x = 2\n")
    assert source_digest(tmp_path / "c") != source_digest(tmp_path / "a")


def test_a_cell_id_hashes_the_protocol_the_source_and_the_budget_it_runs(tmp_path):
    (cell,) = expand(load_suite(_suite(tmp_path)))
    identity = cell.identity
    assert identity["protocol"] == PROTOCOL == cell.protocol == 2
    assert identity["source_sha256"] == source_digest()
    assert identity["eval_termination"] == "none"
    # the hyperparameters' total_steps is the budget the cell runs, not the YAML default
    assert identity["hyperparameters"]["total_steps"] == cell.steps == 1234
    other = expand(load_suite(_suite(tmp_path, "curve_points: 3\n")))[0]
    assert other.cell_id != cell.cell_id


def test_a_reported_suite_refuses_uncommitted_code(tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "uncommitted_changes", lambda: [" M lkbench/task/env.py"])
    reported = load_suite(_suite(tmp_path, "reported: true\n"))
    with pytest.raises(DirtyTree, match=r"lkbench/task/env.py.*--allow-dirty"):
        check_clean(reported, allow_dirty=False)
    assert check_clean(reported, allow_dirty=True)  # dirty, allowed: its cells are marked
    assert check_clean(load_suite(_suite(tmp_path)), allow_dirty=False)  # not reported


def _finished(directory: Path, cell_id: str) -> None:
    (directory / cell_id).mkdir(parents=True)
    write_json(directory / cell_id / "record.json", {"cell_id": cell_id})


def test_a_suite_never_drops_finished_cells_of_other_code(tmp_path):
    directory = tmp_path / "s"
    _finished(directory, "old-finished")
    (directory / "old-pending").mkdir()
    write_json(
        directory / "suite.json",
        {"cells": ["old-finished", "old-pending"], "git_commit": "abc123-dirty"},
    )
    with pytest.raises(SuiteChanged, match=r"1 finished cells.*old-finished.*commit abc123-dirty"):
        check_continuation(directory, {"new"}, replace=False)
    check_continuation(directory, {"new"}, replace=True)
    check_continuation(directory, {"old-finished", "new"}, replace=False)  # kept: fine


def test_bench_says_which_code_made_a_suite_in_one_line(tmp_path):
    suite = _suite(tmp_path)
    results = tmp_path / "results"
    _finished(results / "s", "qlearn-racetrack-none-s0-000000000000")
    write_json(
        results / "s" / "suite.json",
        {"cells": ["qlearn-racetrack-none-s0-000000000000"], "git_commit": "abc123"},
    )
    done = run_cli("bench", "--suite", str(suite), "--results", str(results))
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0
    assert "git worktree add DIR abc123" in done.stderr and "--replace" in done.stderr
