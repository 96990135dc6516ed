"""``lkbench results verify`` and ``prune`` on copies of a committed fixture."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from lkbench.bench.verify import prune, verify_results
from lkbench.core.jsonio import read_json, write_json
from lkbench.testing import invoke

FIXTURE = Path(__file__).parents[1] / "data" / "results-smoke"


@pytest.fixture
def results(tmp_path) -> Path:
    copy = tmp_path / "results"
    shutil.copytree(FIXTURE, copy)
    return copy


def _a_record(results: Path) -> Path:
    return next(p for p in sorted((results / "smoke").glob("qlearn-*/record.json")))


def test_the_fixture_verifies(results):
    found = verify_results(results)
    assert found.ok and found.checked == 12, (found.problems, found.orphans)
    done = invoke("results", "verify", str(results))
    assert done.returncode == 0 and "12 records checked: 0 problems, 0 orphans" in done.stdout


def test_an_edited_configuration_fails_naming_the_cell(results):
    path = _a_record(results)
    record = read_json(path)
    record["cell"]["steps"] += 1
    write_json(path, record)
    found = verify_results(results)
    assert any(str(path) in p and "cell.steps" in p for p in found.problems)
    identity_edit = read_json(path)
    identity_edit["cell"]["identity"]["steps"] = identity_edit["cell"]["steps"]
    write_json(path, identity_edit)
    assert any("not the digest of its identity" in p for p in verify_results(results).problems)
    done = invoke("results", "verify", str(results))
    assert done.returncode == 1 and path.parent.name in done.stderr


def test_a_protocol_2_record_from_uncommitted_code_fails_unless_marked(results):
    path = _a_record(results)
    record = read_json(path)
    record["cell"]["protocol"] = 2  # only in cell, not in identity: no id change
    record["run"]["git_commit"] = "abc-dirty"
    write_json(path, record)
    assert any("not marked allow_dirty" in p for p in verify_results(results).problems)
    record["cell"]["allow_dirty"] = True
    write_json(path, record)
    found = verify_results(results)
    assert not found.problems and any("uncommitted" in n for n in found.notes)


def test_orphans_are_listed_and_pruned_and_the_suite_stays_whole(results):
    orphan = results / "smoke" / "qlearn-racetrack-none-s9-000000000000"
    orphan.mkdir()
    write_json(orphan / "cell.json", {"algo": "qlearn"})
    stray = results / "no-suite-here"
    stray.mkdir()
    found = verify_results(results)
    assert set(found.orphans) == {orphan, stray} and not found.ok
    assert sorted(prune(results, found.orphans)) == sorted([orphan, stray])
    assert verify_results(results).ok
    done = invoke("results", "prune", str(results), "--yes")
    assert done.returncode == 0 and "nothing to prune" in done.stdout
