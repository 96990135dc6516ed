"""The benchmark harness with real processes: suites, resuming, faults, executors."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lkbench.bench.cells import expand
from lkbench.bench.runner import suite_lock
from lkbench.bench.suites import SuiteError, bundled_suites, load_suite, suites_dir
from lkbench.core.jsonio import read_json, write_json
from lkbench.testing import interruptible, run_cli

TIMING = ("wall_time_s", "steps_per_s")


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


# --- suites --------------------------------------------------------------------------


@pytest.mark.parametrize("name", bundled_suites())
def test_bundled_suites_load_and_expand(name):
    suite = load_suite(name)
    cells = expand(suite)
    assert len(cells) == suite.size
    assert len({c.cell_id for c in cells}) == len(cells)
    if name.startswith("tune-"):  # tuning suites: tuning seeds only
        assert all(seed < 5 for seed in suite.seeds)
    else:  # reported suites: held-out seeds
        assert all(seed >= 100 for seed in suite.seeds)


def test_bundled_suites_are_the_four_the_readme_names():
    assert set(bundled_suites()) >= {"smoke", "quick", "standard", "paper"}


def test_a_suite_without_algorithms_is_its_reference_drivers_only(tmp_path):
    from lkbench.bench.cells import reference_cells

    text = "algorithms: []\nterminations: [none]\nscenarios: [racetrack, hairpin]\nseeds: [0]\n"
    suite = load_suite(_write(tmp_path / "drivers.yml", text))
    assert suite.size == 0 and expand(suite) == []
    assert [(c.driver, c.scenario) for c in reference_cells(suite)] == [
        ("centerline", "racetrack"), ("scr-simple", "racetrack"),
        ("centerline", "hairpin"), ("scr-simple", "hairpin"),
    ]  # fmt: skip
    for key in ("terminations", "scenarios", "seeds"):  # these stay required
        bad = _write(tmp_path / "bad.yml", text.replace(f"{key}: [", f"{key}: [] #["))
        with pytest.raises(SuiteError, match=f"'{key}' must be a non-empty list"):
            load_suite(bad)


def test_suite_errors_name_the_file_and_line(tmp_path):
    bad = _write(
        tmp_path / "bad.yml",
        "algorithms: [qlearn, ppo]\n"
        "terminations: [none]\n"
        "scenarios: [racetrack, nowhere.xml]\n"
        "seeds: [1, -2]\n"
        "stepz: {qlearn: 10}\n"
        "steps: {qlearn: many, ddac: 5}\n"
        "eval_episodes: 0\n"
        "stop_when_learned: yes please\n",
    )
    with pytest.raises(SuiteError) as info:
        load_suite(bad)
    assert [str(p) for p in info.value.problems] == [f"{bad}:5: unknown key 'stepz'; known: "
        "algorithms, curve_episodes, curve_points, description, device, eval_episodes, grip_band, "
        "hyperparameters, learned_laps, max_episode_steps, path, reported, reward, scenarios, "
        "seeds, steps, stop_when_learned, terminations, test_episodes, test_grip_band, "
        "test_tracks"]  # fmt: skip
    del_typo = _write(tmp_path / "bad2.yml", bad.read_text().replace("stepz: {qlearn: 10}\n", ""))
    with pytest.raises(SuiteError) as info:
        load_suite(del_typo)
    got = [str(p) for p in info.value.problems]
    assert f"{del_typo}:1: unknown algorithm 'ppo'; choose one of " in got[0]
    assert any(g.startswith(f"{del_typo}:3: scenario 'nowhere.xml'") for g in got)
    assert f"{del_typo}:4: seeds must be non-negative integers, got -2" in got
    assert f"{del_typo}:5: steps.qlearn must be a positive integer, got 'many'" in got
    assert any(g.startswith(f"{del_typo}:5: steps.ddac: 'ddac' is not one of") for g in got)
    assert f"{del_typo}:6: eval_episodes must be a positive integer, got 0" in got
    assert f"{del_typo}:7: stop_when_learned must be true or false" in got


@pytest.mark.slow
def test_cli_rejects_a_bad_suite_with_one_line_per_problem(tmp_path):
    bad = _write(tmp_path / "typo.yml", "algorithms: [qlearn]\nterminatons: [none]\n")
    result = run_cli("bench", "--suite", str(bad), "--results", str(tmp_path / "r"))
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert f"{bad}:2: unknown key 'terminatons'" in result.stderr
    unknown = run_cli("bench", "--suite", "nope", "--dry-run")
    assert unknown.returncode == 2 and "not a suite file nor a bundled suite" in unknown.stderr


def test_suite_hyperparameters_are_checked_like_hp(tmp_path):
    bad = _write(
        tmp_path / "hp.yml",
        "algorithms: [ddac]\nterminations: [none]\nscenarios: [racetrack]\nseeds: [0]\n"
        "hyperparameters:\n  ddac: {learning_rate: fast}\n",
    )
    with pytest.raises(SuiteError) as info:
        load_suite(bad)
    assert [str(p) for p in info.value.problems] == [
        f"{bad}:5: hyperparameters.ddac: hyperparameter learning_rate of ddac: "
        "expected float, got 'fast'"
    ]


def test_a_list_of_override_sets_is_a_grid_dimension_of_its_algorithm(tmp_path):
    sweep = _write(
        tmp_path / "sweep.yml",
        "algorithms: [qlearn, ddac]\nterminations: [none]\nscenarios: [racetrack]\n"
        "seeds: [0, 1]\nhyperparameters:\n  qlearn: [{alpha: 0.2}, {alpha: 0.1, gamma: 0.99}]\n",
    )
    suite = load_suite(sweep)
    cells = expand(suite)
    assert suite.size == len(cells) == 6  # qlearn: 2 sets x 2 seeds; ddac: its YAML x 2 seeds
    assert sorted(str(c.hp) for c in cells if c.algo == "qlearn") == [
        "{'alpha': 0.1, 'gamma': 0.99}", "{'alpha': 0.1, 'gamma': 0.99}",
        "{'alpha': 0.2}", "{'alpha': 0.2}",
    ]  # fmt: skip
    assert len({c.cell_id for c in cells}) == 6
    bad = _write(
        tmp_path / "bad.yml",
        sweep.read_text().replace(
            "[{alpha: 0.2}, {alpha: 0.1, gamma: 0.99}]", "[{alpha: 0.2}, {alpha: 0.2}, 3]"
        ),
    )
    with pytest.raises(SuiteError) as info:
        load_suite(bad)
    assert [str(p) for p in info.value.problems] == [
        f"{bad}:5: hyperparameters.qlearn must map names to values, or list such mappings"
    ]
    twice = _write(
        tmp_path / "twice.yml",
        sweep.read_text().replace("{alpha: 0.1, gamma: 0.99}", "{alpha: 0.2}"),
    )
    with pytest.raises(SuiteError, match="lists an override set twice"):
        load_suite(twice)


def test_cell_identity_follows_the_resolved_configuration(tmp_path):
    base = "algorithms: [ddac]\nterminations: [none]\nscenarios: [racetrack]\nseeds: [0]\n"
    a = expand(load_suite(_write(tmp_path / "a.yml", base)))[0]
    b = expand(load_suite(_write(tmp_path / "b.yml", base)))[0]
    assert a.cell_id == b.cell_id  # the suite's name is not part of a cell's identity
    tuned = expand(
        load_suite(_write(tmp_path / "c.yml", base + "hyperparameters: {ddac: {gamma: 0.9}}\n"))
    )[0]
    assert tuned.cell_id != a.cell_id
    longer = expand(load_suite(_write(tmp_path / "d.yml", base + "steps: {ddac: 123}\n")))[0]
    assert longer.cell_id != a.cell_id and longer.steps == 123
    stops, keeps = (
        expand(load_suite(_write(tmp_path / f"{v}.yml", base + f"stop_when_learned: {v}\n")))[0]
        for v in ("true", "false")
    )
    assert stops.cell_id != a.cell_id and stops.stop_when_learned
    assert keeps.cell_id == a.cell_id  # false is the default: ids from before the key hold


def test_a_schemes_revision_changes_the_ids_of_its_cells_only(tmp_path, monkeypatch):
    import dataclasses

    from lkbench.task import termination

    suite = _write(
        tmp_path / "s.yml",
        "algorithms: [qlearn]\nterminations: [none, out-of-track]\n"
        "scenarios: [racetrack]\nseeds: [0]\n",
    )
    before = {c.termination: c.cell_id for c in expand(load_suite(suite))}
    revised = dataclasses.replace(termination.TERMINATIONS["out-of-track"], revision=2)
    monkeypatch.setitem(termination.TERMINATIONS, "out-of-track", revised)
    after = {c.termination: c.cell_id for c in expand(load_suite(suite))}
    assert after["none"] == before["none"]
    assert after["out-of-track"] != before["out-of-track"]


@pytest.mark.slow
def test_suites_and_dry_run_print_the_grid(tmp_path):
    listed = run_cli("suites")
    assert listed.returncode == 0, listed.stderr
    for name in ("smoke", "quick", "standard", "paper"):
        assert name in listed.stdout
    dry = run_cli("bench", "--suite", "smoke", "--dry-run", "--results", str(tmp_path))
    assert dry.returncode == 0, dry.stderr
    # 8 training cells and 4 reference cells (2 scenarios x the 2 scripted drivers)
    assert "12 cells" in dry.stdout and "estimated time left" in dry.stdout
    assert dry.stdout.count("(scripted)") == 4
    assert not (tmp_path / "smoke").exists()  # nothing run, nothing written


# --- running the smoke suite ---------------------------------------------------------


def _bench(results: Path, *extra: str, suite: str = "smoke") -> subprocess.CompletedProcess:
    return run_cli("bench", "--suite", suite, "--results", str(results), *extra, timeout=600)


def _start_bench(results: Path, suite: str = "smoke") -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "lkbench", "bench", "--suite", suite, "--results", str(results)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=interruptible,
    )


def _outcomes(suite_dir: Path) -> dict[str, tuple]:
    """Each finished cell's numbers, without wall times: what a rerun must reproduce."""
    out = {}
    for record in sorted(suite_dir.glob("*/record.json")):
        r = read_json(record)
        summary = {k: v for k, v in r.get("summary", {}).items() if k not in TIMING}
        out[record.parent.name] = (summary, r["eval"])
    return out


def _wait_for(predicate, timeout: float = 120.0, every: float = 0.05) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError("timed out waiting")
        time.sleep(every)


def _cell_processes(results: Path) -> list[int]:
    """Pids of cell processes working under ``results``."""
    pids = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cmdline = (proc / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"lkbench.bench.worker" in cmdline and any(str(results).encode() in a for a in cmdline):
            pids.append(int(proc.name))
    return pids


@pytest.fixture(scope="module")
def reference_results(tmp_path_factory) -> Path:
    """The results directory of an uninterrupted local run of the smoke suite."""
    results = tmp_path_factory.mktemp("reference")
    result = _bench(results)
    assert result.returncode == 0, result.stderr
    assert "12 cells run now, 0 finished before, 0 failed" in result.stdout
    outcomes = _outcomes(results / "smoke")
    assert len(outcomes) == 12
    assert sum(cell.startswith("ref-") for cell in outcomes) == 4
    again = _bench(results)  # resumed: nothing left to run
    assert again.returncode == 0
    assert "0 cells run now, 12 finished before" in again.stdout
    assert _outcomes(results / "smoke") == outcomes
    return results


@pytest.fixture(scope="module")
def reference(reference_results) -> dict[str, tuple]:
    """An uninterrupted local run of the smoke suite: its outcomes."""
    return _outcomes(reference_results / "smoke")


@pytest.mark.slow
def test_a_suite_copies_the_cells_another_suite_finished_and_runs_the_rest(
    reference_results, reference, tmp_path
):
    results = tmp_path / "results"
    shutil.copytree(reference_results, results)
    smoke = (suites_dir() / "smoke.yml").read_text()
    # The smoke grid's qlearn cells (same configuration: same ids) plus one new seed.
    subset = _write(
        tmp_path / "subset.yml",
        smoke.replace("algorithms: [qlearn, ddac]", "algorithms: [qlearn]")
        .replace("hyperparameters:\n  ddac: {learning_starts: 100}\n", "")
        .replace("steps: {qlearn: 300, ddac: 300}", "steps: {qlearn: 300}")
        .replace("seeds: [100]", "seeds: [100, 101]"),
    )
    dry = _bench(results, "--dry-run", suite=str(subset))
    # 4 qlearn cells and the 4 reference cells (the same scenarios and episodes)
    assert dry.stdout.count("finished in smoke (copied)") == 8, dry.stdout
    result = _bench(results, suite=str(subset))
    assert result.returncode == 0, result.stderr
    assert "8 cells are the same experiments as finished cells of smoke" in result.stdout
    assert "4 cells run now, 8 finished before" in result.stdout
    copied = {k: v for k, v in _outcomes(results / "subset").items() if "-s100-" in k}
    assert copied == {k: v for k, v in reference.items() if k.startswith("qlearn")}
    for name in copied:
        record = read_json(results / "subset" / name / "record.json")
        assert record["reused_from"] == f"smoke/{name}"
        assert record["cell"]["suite"] == "subset"
        assert (results / "subset" / name / "eval" / "trajectory.csv.xz").is_file()
    # --dry-run --markdown: the finished cells' table, nothing run.
    table = tmp_path / "table.md"
    assert _bench(results, "--dry-run", "--markdown", str(table), suite=str(subset)).returncode == 0
    rows = [line for line in table.read_text().splitlines() if line.startswith("| race")]
    assert len(rows) == 2 and all(" qlearn " in r and "/2 |" in r for r in rows)


@pytest.mark.slow
def test_every_record_is_strict_json(reference, tmp_path):
    results = tmp_path
    assert _bench(results).returncode == 0
    for path in (results / "smoke").rglob("*.json"):
        read_json(path)  # rejects NaN and infinity


@pytest.mark.slow
def test_kill_9_of_the_harness_then_rerun_matches_an_uninterrupted_run(reference, tmp_path):
    harness = _start_bench(tmp_path)
    suite_dir = tmp_path / "smoke"
    # Mid-suite: two cells finished and another one training (it reported progress).
    _wait_for(
        lambda: (
            len(list(suite_dir.glob("*/record.json"))) >= 2
            and any(suite_dir.glob("*/progress.json"))
        )
    )
    harness.send_signal(signal.SIGKILL)
    harness.wait()
    finished_before = {p: p.read_bytes() for p in suite_dir.glob("*/record.json")}
    assert 2 <= len(finished_before) < 12
    _wait_for(lambda: not _cell_processes(tmp_path), timeout=2)  # no orphans left behind
    rerun = _bench(tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{len(finished_before)} finished before" in rerun.stdout
    for path, data in finished_before.items():
        assert path.read_bytes() == data  # a finished cell never runs twice
    assert _outcomes(suite_dir) == reference


@pytest.mark.slow
def test_kill_9_of_a_worker_retries_its_cell(reference, tmp_path):
    harness = _start_bench(tmp_path)
    _wait_for(lambda: _cell_processes(tmp_path))
    victim = _cell_processes(tmp_path)[0]
    os.kill(victim, signal.SIGKILL)
    _, err = harness.communicate(timeout=600)
    assert harness.returncode == 0, err
    assert "retrying once" in err
    assert _outcomes(tmp_path / "smoke") == reference
    assert not list((tmp_path / "smoke").glob("*/error.json"))  # the retry succeeded


@pytest.mark.slow
def test_a_truncated_record_is_reported_and_its_cell_rerun(reference, tmp_path):
    assert _bench(tmp_path).returncode == 0
    record = sorted((tmp_path / "smoke").glob("*/record.json"))[3]
    data = record.read_bytes()
    record.write_bytes(data[: len(data) // 2])
    rerun = _bench(tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{record.parent.name}: record.json is unreadable; running it again" in rerun.stderr
    assert "1 cells run now, 11 finished before" in rerun.stdout
    assert _outcomes(tmp_path / "smoke") == reference


@pytest.mark.slow
def test_a_failing_cell_keeps_its_traceback_is_retried_once_and_fails_the_exit_code(tmp_path):
    # A step size of 1e308 is a valid number that makes Q-learning diverge (NaN): the
    # cell's process stops with TrainingDiverged, its traceback in the log.
    suite = _write(
        tmp_path / "failing.yml",
        "algorithms: [qlearn, dqn]\nterminations: [none]\nscenarios: [racetrack]\n"
        "seeds: [100]\nsteps: {qlearn: 2000, dqn: 200}\nmax_episode_steps: 100\n"
        "eval_episodes: 1\nhyperparameters: {dqn: {learning_starts: 50}, qlearn: "
        "{alpha: 1.0e+308, epsilon_start: 0.0, epsilon_end: 0.0}}\n",
    )
    result = _bench(tmp_path / "r", suite=str(suite))
    assert result.returncode == 1
    assert "retrying once" in result.stderr and "failed twice" in result.stderr
    assert "rerun failed cells with: lkbench bench --suite" in result.stderr
    suite_dir = tmp_path / "r" / "failing"
    (error,) = suite_dir.glob("qlearn-*/error.json")
    failure = read_json(error)
    assert failure["attempt"] == 2 and failure["exit_code"] != 0
    assert "Traceback" in failure["log"] and "TrainingDiverged" in failure["log"]
    assert len(list(suite_dir.glob("dqn-*/record.json"))) == 1  # the other cell went on


@pytest.mark.slow
def test_a_second_harness_on_the_same_results_refuses(tmp_path):
    suite_dir = tmp_path / "smoke"
    with suite_lock(suite_dir):
        second = _bench(tmp_path)
    assert second.returncode == 2
    assert "another lkbench bench" in second.stderr and "Traceback" not in second.stderr
    assert not list(suite_dir.glob("*/record.json"))


@pytest.mark.slow
def test_ctrl_c_stops_keeps_finished_cells_and_prints_the_resume_command(tmp_path):
    harness = _start_bench(tmp_path)
    suite_dir = tmp_path / "smoke"
    _wait_for(lambda: len(list(suite_dir.glob("*/record.json"))) >= 1)
    harness.send_signal(signal.SIGINT)
    stopped = time.monotonic()
    _, err = harness.communicate(timeout=30)
    assert time.monotonic() - stopped < 5.0
    assert harness.returncode == 130
    assert f"resume with: lkbench bench --suite smoke --results {tmp_path}" in err
    assert not _cell_processes(tmp_path)
    for record in suite_dir.glob("*/record.json"):
        read_json(record)


@pytest.mark.slow
def test_ray_executor_gives_the_local_results(reference, tmp_path):
    pytest.importorskip("ray")
    result = _bench(tmp_path, "--executor", "ray", "--workers", "2")
    assert result.returncode == 0, result.stderr
    assert _outcomes(tmp_path / "smoke") == reference


# --- records -------------------------------------------------------------------------


def test_atomic_writes_leave_the_old_file_when_a_write_fails(tmp_path):
    path = tmp_path / "r.json"
    write_json(path, {"a": 1})
    with pytest.raises(TypeError):
        write_json(path, {"a": object()})
    assert json.loads(path.read_text()) == {"a": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]  # no temporary left
    write_json(path, {"nan": float("nan"), "inf": float("inf")})
    assert read_json(path) == {"inf": None, "nan": None}


def _suite_format_examples() -> list[str]:
    page = (Path(__file__).parents[2] / "docs" / "suite-format.md").read_text()
    return [block.split("```")[0] for block in page.split("```yaml\n")[1:]]


@pytest.mark.parametrize("example", _suite_format_examples())
def test_every_example_of_the_suite_format_page_loads_and_expands(example, tmp_path):
    """What the format page shows is what the harness accepts."""
    suite = load_suite(_write(tmp_path / "example.yml", example))
    assert len(expand(suite)) == suite.size > 0


def test_the_suite_format_page_documents_every_key():
    from lkbench.bench.suites import _KNOWN

    page = (Path(__file__).parents[2] / "docs" / "suite-format.md").read_text()
    assert all(f"| `{key}` |" in page for key in _KNOWN), sorted(_KNOWN)


def test_tuning_suites_are_experiments_listed_with_all_and_found_by_name():
    """The wheel ships the suites a user runs; a clone's experiments/ has the tuning
    history, still runnable by name (lkbench bench --suite tune-reward)."""
    from lkbench.testing import invoke

    assert "tune-reward" not in bundled_suites()
    assert "tune-reward" in bundled_suites(include_experiments=True)
    assert load_suite("tune-reward").source.endswith("experiments/tune-reward.yml")
    assert not list(suites_dir().glob("tune-*.yml"))
    listed, everything = invoke("suites"), invoke("suites", "--all")
    assert listed.returncode == everything.returncode == 0
    assert "tune-reward" not in listed.stdout and "tune-reward" in everything.stdout
