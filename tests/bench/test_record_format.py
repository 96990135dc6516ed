"""Every committed record has the shape docs/record-format.md documents."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RECORDS = sorted(ROOT.glob("results/*/*/record.json")) + sorted(
    ROOT.glob("tests/data/results-smoke/*/*/record.json")
)
TOP = {"cell_id", "cell", "eval", "wall_time_s", "run"}
OPTIONAL_TOP = {"summary", "reused_from", "curve"}
#: What protocol 2 added to a cell's configuration.
PROTOCOL_2_CELL = {"curve_points", "curve_episodes", "path", "protocol"}
CURVE_POINT = {
    "point", "step", "episodes", "steps", "laps", "distance_m", "return", "mean_abs_track_pos",
    "off_track_share",
}  # fmt: skip
TRAINING_CELL = {
    "suite", "algo", "scenario", "termination", "seed", "steps", "reward",
    "max_episode_steps", "learned_laps", "eval_episodes", "hp", "identity", "cell_id",
}  # fmt: skip
REFERENCE_CELL = {
    "kind", "driver", "scenario", "termination", "seed", "steps", "max_episode_steps",
    "eval_episodes", "suite", "identity", "cell_id",
}  # fmt: skip
SUMMARY = {
    "algo", "scenario", "termination", "seed", "steps", "episodes", "learned_laps",
    "converged_episode", "converged_step", "best_laps", "wall_time_s", "steps_per_s", "model",
}  # fmt: skip
EPISODE = {
    "laps", "steps", "distance_m", "return", "cause", "last_lap_time_s", "mean_abs_track_pos",
    "off_track_share", "collisions", "collisions_per_km", "steer_rate_straight",
    "steer_rate_curve", "learned",
}  # fmt: skip


def test_there_are_records_to_check():
    assert len(RECORDS) > 100


@pytest.mark.parametrize("path", RECORDS, ids=lambda p: f"{p.parent.parent.name}/{p.parent.name}")
def test_a_record_has_the_documented_shape(path: Path):
    record = json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(c))
    assert TOP <= set(record) <= TOP | OPTIONAL_TOP
    assert record["cell_id"] == path.parent.name == record["cell"]["cell_id"]
    cell = record["cell"]
    protocol_2 = cell.get("protocol", 1) >= 2
    if cell.get("kind") == "reference":
        extra = {"path", "protocol"} if protocol_2 else set()
        assert set(cell) == REFERENCE_CELL | extra and "summary" not in record
        assert record["cell_id"].startswith("ref-")
    else:
        extra = PROTOCOL_2_CELL | {"stop_when_learned"} if protocol_2 else set()
        assert TRAINING_CELL | (PROTOCOL_2_CELL if protocol_2 else set()) <= set(cell)
        assert set(cell) <= TRAINING_CELL | {"stop_when_learned", "allow_dirty"} | extra
        assert SUMMARY <= set(record["summary"]) <= SUMMARY | {"steps_trained"}
        assert ("curve" in record) == protocol_2
        assert all(set(point) == CURVE_POINT for point in record.get("curve", []))
    assert set(record["eval"]) == {"mean", "per_episode"}
    assert len(record["eval"]["per_episode"]) == cell["eval_episodes"]
    assert all(set(e) == EPISODE for e in record["eval"]["per_episode"])
    assert {"git_commit", "versions", "machine", "command"} <= set(record["run"])
