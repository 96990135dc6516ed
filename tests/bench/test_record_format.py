"""Every committed record has the shape docs/record-format.md documents."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lkbench.bench.verify import schema_problems, verify_results

ROOT = Path(__file__).resolve().parents[2]
RECORDS = sorted(ROOT.glob("results/*/*/record.json")) + sorted(
    ROOT.glob("tests/data/results-smoke/*/*/record.json")
)
SCHEMA = ROOT / "lkbench" / "schemas" / "record.schema.json"


def test_there_are_records_to_check():
    assert len(RECORDS) > 100


@pytest.mark.parametrize("path", RECORDS, ids=lambda p: f"{p.parent.parent.name}/{p.parent.name}")
def test_a_record_has_the_documented_shape(path: Path):
    """The schema (shipped in the package, documented in docs/record-format.md), and
    what a schema cannot say: the id is the directory's, one evaluation row per
    evaluation episode (and track of a reference cell on a track set), a learning
    curve exactly in protocol 2's training cells."""
    record = json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(c))
    assert schema_problems(record) == []
    cell = record["cell"]
    assert record["cell_id"] == path.parent.name == cell["cell_id"]
    tracks = len(record["tracks"]) if "tracks" in record else 1  # a reference on a set
    assert len(record["eval"]["per_episode"]) == cell["eval_episodes"] * tracks
    training = cell.get("kind") not in ("reference", "submitted")
    assert ("summary" in record) == training
    assert ("curve" in record) == (training and cell.get("protocol", 1) >= 2)


def test_the_schema_is_valid_and_catches_what_it_should():
    import jsonschema

    jsonschema.Draft202012Validator.check_schema(json.loads(SCHEMA.read_text()))
    record = json.loads(RECORDS[0].read_text())
    record["cell"]["seed"] = -1
    record["eval"]["per_episode"][0]["laps"] = "three"
    record["unknown"] = 1
    assert schema_problems(record) == [
        "$: Additional properties are not allowed ('unknown' was unexpected)",
        "$.cell.seed: -1 is less than the minimum of 0",
        "$.eval.per_episode[0].laps: 'three' is not of type 'integer'",
    ]


def test_verify_names_a_record_that_breaks_the_schema(tmp_path):
    import shutil

    suite = RECORDS[0].parent.parent
    copy = tmp_path / suite.name
    shutil.copytree(suite, copy)
    target = copy / RECORDS[0].parent.name / "record.json"
    record = json.loads(target.read_text())
    record["eval"]["per_episode"][0]["off_track_share"] = 2.0
    target.write_text(json.dumps(record))
    problems = verify_results(tmp_path).problems
    assert any(str(target) in p and "off_track_share: 2.0 is greater" in p for p in problems)
