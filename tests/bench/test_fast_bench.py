"""Fast-path suites through the harness: cells batched into one process, recorded as
every cell is, on real highway-env and SUMO geometry."""

from __future__ import annotations

from pathlib import Path

from lkbench.bench.cells import expand, reference_cells
from lkbench.bench.runner import CellState, jobs_of
from lkbench.bench.suites import load_suite, with_path
from lkbench.core.jsonio import read_json
from lkbench.report.publish import write_leaderboards
from lkbench.testing import run_cli

SUITE = """\
algorithms: [qlearn, dqn-noreplay]
terminations: [none, out-of-track]
scenarios: [racetrack]
seeds: [0, 1]
steps: {qlearn: 600, dqn-noreplay: 300}
max_episode_steps: 150
learned_laps: 1
eval_episodes: 1
curve_points: 2
path: fast
"""


def _suite(tmp_path: Path) -> Path:
    path = tmp_path / "fast.yml"
    path.write_text(SUITE)
    return path


def test_fast_cells_of_one_algorithm_and_scenario_form_one_job(tmp_path):
    suite = load_suite(_suite(tmp_path))
    states = [CellState(c, tmp_path / c.cell_id) for c in [*expand(suite), *reference_cells(suite)]]
    jobs = jobs_of(states)
    sizes = sorted(len(job) for job in jobs)
    assert sizes == [1, 1, 4, 4]  # two scripted drivers alone, a batch per algorithm
    reference = with_path(suite, "reference")
    assert all(
        len(job) == 1 for job in jobs_of([CellState(c, tmp_path) for c in expand(reference)])
    )
    assert {c.cell_id for c in expand(reference)}.isdisjoint({c.cell_id for c in expand(suite)})


def test_a_fast_suite_runs_records_and_publishes(tmp_path):
    results = tmp_path / "results"
    done = run_cli("bench", "--suite", str(_suite(tmp_path)), "--results", str(results),
                   "--workers", "2")  # fmt: skip
    assert done.returncode == 0, done.stderr
    records = [read_json(p) for p in sorted((results / "fast").glob("*/record.json"))]
    assert len(records) == 8 + 2
    assert {r["cell"]["path"] for r in records} == {"fast"}
    trained = [r for r in records if "summary" in r]
    assert all(len(r["curve"]) == 2 for r in trained)
    assert all(read_json(Path(results / "fast" / r["cell_id"] / "run" / "config.json"))["path"]
               == "fast" for r in trained)  # fmt: skip
    logs = [p.read_text() for p in (results / "fast").glob("*/worker.log")]
    assert sum("trained in a batch of 4" in log for log in logs) == 6  # 2 batches x 3 others
    written = write_leaderboards(results, tmp_path / "boards")
    assert (tmp_path / "boards" / "fast.md") in written
