"""``lkbench results merge``: cells finished elsewhere come in verified, conflicts
merge nothing."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from lkbench.bench.verify import verify_results
from lkbench.core.jsonio import read_json, write_json
from lkbench.testing import invoke

SUITE = """\
algorithms: [qlearn]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1]
steps: {qlearn: 300}
max_episode_steps: 120
learned_laps: 1
eval_episodes: 1
curve_points: 1
"""


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A results directory with one small suite finished (as another machine's)."""
    root = tmp_path_factory.mktemp("elsewhere")
    (root / "tiny.yml").write_text(SUITE)
    ran = invoke("bench", "--suite", str(root / "tiny.yml"), "--results", str(root / "results"),
                 "--workers", "1", "--allow-dirty")  # fmt: skip
    assert ran.returncode == 0, ran.stderr
    return root / "results"


def _copy(source: Path, target: Path) -> Path:
    shutil.copytree(source, target)
    return target


def _records(results: Path) -> dict[str, dict]:
    return {p.parent.name: read_json(p) for p in results.glob("*/*/record.json")}


def test_a_merge_brings_every_finished_cell_and_verifies(finished, tmp_path):
    target = tmp_path / "mine"
    merged = invoke("results", "merge", str(finished), str(target))
    assert merged.returncode == 0, merged.stderr
    assert "merged 4 finished cells" in merged.stdout  # 2 cells, 2 reference drivers
    assert _records(target) == _records(finished)
    found = verify_results(target)
    assert found.problems == [] and found.orphans == []
    again = invoke("results", "merge", str(finished), str(target))
    assert again.returncode == 0 and "merged 0 finished cells" in again.stdout
    assert "4 already there" in again.stdout


def test_a_cell_finished_in_both_with_other_results_is_a_conflict(finished, tmp_path):
    other = _copy(finished, tmp_path / "other")
    target = tmp_path / "mine"
    assert invoke("results", "merge", str(finished), str(target)).returncode == 0
    (record_path,) = list(other.glob("tiny/qlearn-*-s0-*/record.json"))
    record = read_json(record_path)
    record["eval"]["mean"]["laps"] += 1  # the identity is untouched: verify passes
    write_json(record_path, record)
    shutil.rmtree(target / "tiny" / next(other.glob("tiny/qlearn-*-s1-*")).name)
    before = _records(target)
    refused = invoke("results", "merge", str(other), str(target))
    assert refused.returncode == 2
    assert "finished in both directories with different results" in refused.stderr
    assert _records(target) == before  # nothing merged, not even the missing s1 cell


def test_a_record_that_fails_verification_refuses_the_merge(finished, tmp_path):
    other = _copy(finished, tmp_path / "other")
    (record_path,) = list(other.glob("tiny/qlearn-*-s0-*/record.json"))
    record = read_json(record_path)
    record["cell"]["identity"]["seed"] = 7  # an edited configuration
    write_json(record_path, record)
    refused = invoke("results", "merge", str(other), str(tmp_path / "mine"))
    assert refused.returncode == 2 and "fail verification" in refused.stderr
    assert not (tmp_path / "mine").exists()


def test_another_definition_of_a_suite_is_refused(finished, tmp_path):
    target = _copy(finished, tmp_path / "mine")
    meta = read_json(target / "tiny" / "suite.json")
    meta["cells"] = meta["cells"][:1]  # another definition (one seed)
    write_json(target / "tiny" / "suite.json", meta)
    refused = invoke("results", "merge", str(finished), str(target))
    assert refused.returncode == 2 and "different definitions or code" in refused.stderr


def test_submissions_are_united(finished, tmp_path):
    controller = tmp_path / "c.py"
    controller.write_text("def drive(obs):\n    return [0.0, 0.5, 0.0]\n")
    mine, theirs = tmp_path / "mine", tmp_path / "theirs"
    for results, name in ((mine, "a"), (theirs, "b")):
        done = invoke("eval", "--policy", f"{controller}:drive", "--scenario", "racetrack",
                      "--episodes", "1", "--name", name, "--results", str(results),
                      "--allow-dirty")  # fmt: skip
        assert done.returncode == 0, done.stderr
    assert invoke("results", "merge", str(theirs), str(mine)).returncode == 0
    listed = read_json(mine / "submitted" / "suite.json")["submissions"]
    assert [cell_id.split("-")[0] for cell_id in listed] == ["a", "b"]
