"""Fast-path suites through the harness: cells batched into one process, recorded as
every cell is, on real highway-env and SUMO geometry."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from lkbench.bench.cells import expand, reference_cells
from lkbench.bench.runner import CellState, jobs_of
from lkbench.bench.suites import SuiteError, load_suite, with_path
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json
from lkbench.report.publish import write_leaderboards
from lkbench.testing import run_cli


def torch_cuda() -> bool:
    import torch

    return torch.cuda.is_available()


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


def test_batches_start_longest_first_then_the_cells_that_run_alone(tmp_path):
    """On 2 workers a long batch started last runs alone at the end of the suite."""
    suite = load_suite(_suite(tmp_path))
    states = [CellState(c, tmp_path / c.cell_id) for c in [*expand(suite), *reference_cells(suite)]]
    jobs = jobs_of(states)
    assert [len(job) for job in jobs] == [4, 4, 1, 1]
    first, second = (sum(cs.cell.estimate_seconds() for cs in job) for job in jobs[:2])
    assert first > second
    assert jobs[0][0].cell.algo == "dqn-noreplay"  # listed after qlearn in the suite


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
    assert {r["cell"]["device"] for r in trained} == {"cpu"}
    logs = [p.read_text() for p in (results / "fast").glob("*/worker.log")]
    assert sum("trained in a batch of 4" in log for log in logs) == 6  # 2 batches x 3 others
    written = write_leaderboards(results, tmp_path / "boards")
    assert (tmp_path / "boards" / "fast.md") in written


@pytest.mark.slow
def test_a_killed_batch_resumes_from_its_checkpoint_in_the_harness(tmp_path):
    """kill -9 of a fast-path batch's process after its first checkpoint: the harness
    retries the batch, which resumes from its checkpoint, and every record equals an
    uninterrupted suite's (but wall times); config.json says where each run resumed."""
    suite = tmp_path / "batch.yml"
    suite.write_text(BATCH_SUITE)
    whole = run_cli("bench", "--suite", str(suite), "--results", str(tmp_path / "whole"))
    assert whole.returncode == 0, whole.stderr
    results = tmp_path / "killed"
    env = os.environ | {"LKBENCH_BATCH_CHECKPOINT_S": "0.5"}
    harness = subprocess.Popen(
        ["lkbench", "bench", "--suite", str(suite), "--results", str(results)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
    )  # fmt: skip
    deadline = time.monotonic() + 300
    while not list(results.glob("batch/*/run/batch-checkpoint.pkl")):
        assert time.monotonic() < deadline and harness.poll() is None, "no checkpoint"
        time.sleep(0.05)
    workers = [p for p in Path("/proc").iterdir() if p.name.isdigit() and _is_worker(p, results)]
    assert len(workers) == 1
    os.kill(int(workers[0].name), signal.SIGKILL)
    _, err = harness.communicate(timeout=600)
    assert harness.returncode == 0, err.decode()
    assert "retrying once" in err.decode()
    for record in sorted((tmp_path / "whole" / "batch").glob("*/record.json")):
        mine = read_json(results / "batch" / record.parent.name / "record.json")
        assert _numbers(mine) == _numbers(read_json(record))
        if "summary" in mine:
            config = read_json(results / "batch" / record.parent.name / "run" / "config.json")
            assert config["resumed"][0]["at_step"] > 0


BATCH_SUITE = """\
algorithms: [qlearn]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1]
steps: {qlearn: 20000}
max_episode_steps: 300
eval_episodes: 1
curve_points: 2
path: fast
"""


def _is_worker(proc: Path, results: Path) -> bool:
    try:
        cmdline = (proc / "cmdline").read_bytes().split(b"\0")
    except OSError:
        return False
    batch = [a for a in cmdline if str(results).encode() in a and b"/qlearn-" in a]
    return b"lkbench.bench.worker" in cmdline and len(batch) == 2  # the batch, not a driver


def _numbers(record: dict) -> tuple:
    """What a resumed cell must reproduce: its summary without timings, its evaluation
    and its curve."""
    timing = {"wall_time_s", "steps_per_s"}
    summary = {k: v for k, v in record.get("summary", {}).items() if k not in timing}
    return summary, record["eval"], record.get("curve")


GPU_SUITE = """\
algorithms: [qlearn, ddac]
terminations: [none]
scenarios: [racetrack]
seeds: [0]
steps: {qlearn: 100, ddac: 100}
path: fast
device: cuda
"""


def test_a_suite_device_goes_to_its_torch_learners_only(tmp_path):
    path = tmp_path / "gpu.yml"
    path.write_text(GPU_SUITE)
    suite = load_suite(path)  # loads on any machine: the device is checked when it runs
    devices = {c.algo: c.device for c in expand(suite)}
    assert devices == {"qlearn": "cpu", "ddac": "cuda"}
    ids = {c.algo: c.cell_id for c in expand(suite)}
    on_cpu = {c.algo: c.cell_id for c in expand(with_path(suite, None, "cpu"))}
    assert on_cpu["ddac"] != ids["ddac"]  # the device is in the id
    assert on_cpu["qlearn"] == ids["qlearn"]  # the same cell: its learner is numba's
    with pytest.raises(InputError, match="only the fast path's learners"):
        with_path(suite, "reference")
    with pytest.raises(InputError, match="--device: cpu, cuda or cuda:N"):
        with_path(suite, None, "gpu")


@pytest.mark.parametrize(
    ("line", "says"),
    [("device: gpu", "device must be cpu, cuda or cuda:N"),
     ("device: cuda\npath: reference", "only the fast path's learners use a device")],
)  # fmt: skip
def test_a_suite_device_is_checked_with_its_file_and_line(tmp_path, line, says):
    path = tmp_path / "bad.yml"
    path.write_text(GPU_SUITE.replace("path: fast\ndevice: cuda\n", line + "\n"))
    with pytest.raises(SuiteError) as err:
        load_suite(path)
    assert f"{path}:6:" in str(err.value)  # the device key's line
    assert says in str(err.value)


@pytest.mark.skipif(torch_cuda(), reason="this machine has a CUDA GPU")
def test_a_gpu_suite_on_a_machine_without_one_is_refused_before_it_starts(tmp_path):
    path = tmp_path / "gpu.yml"
    path.write_text(GPU_SUITE)
    results = tmp_path / "results"
    done = run_cli("bench", "--suite", str(path), "--results", str(results))
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "no CUDA GPU" in done.stderr
    assert not (results / "gpu").exists()


@pytest.mark.skipif(torch_cuda(), reason="this machine has a CUDA GPU")
def test_the_worker_trains_a_batch_on_its_cells_device(tmp_path):
    """The harness's worker hands the cells' device to the learner: on a machine
    without a GPU a cuda cell fails there, naming the device."""
    from lkbench.bench.worker import run_batch
    from lkbench.core.jsonio import write_json

    path = tmp_path / "gpu.yml"
    path.write_text(GPU_SUITE)
    cell = next(c for c in expand(load_suite(path)) if c.algo == "ddac")
    cell_dir = tmp_path / cell.cell_id
    cell_dir.mkdir()
    write_json(cell_dir / "cell.json", cell.as_dict())
    with pytest.raises(InputError, match="device cuda: this machine has no CUDA GPU"):
        run_batch([cell_dir])
