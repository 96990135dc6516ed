"""Scenario files: the bundled ones load; broken ones fail with FILE:LINE, fast."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from lkbench import scenario as sc

BROKEN = Path(__file__).parent / "data" / "broken"

#: broken file -> (line, fragment of the message) of each expected problem.
EXPECTED = {
    "not-xml.xml": [(1, "not well-formed XML")],
    "truncated.xml": [(5, "Premature end of data")],
    "unknown-attribute.xml": [(6, "maxSpeeed")],
    "unknown-road.xml": [(4, "nurburgring")],
    "billion-laughs.xml": [(2, "DOCTYPE and ENTITY declarations are not allowed")],
    "external-entity.xml": [(2, "DOCTYPE and ENTITY declarations are not allowed")],
    "bad-lanes.xml": [
        (4, "has 2 lanes, not 4"),
        (6, "minSpeed 9.0 is above maxSpeed 6.0"),
        (8, "policyFrequency 4 must divide simulationFrequency 15"),
    ],
    "bad-values.xml": [(2, "version"), (2, "Bad Name"), (2, "carla"), (6, "-5")],
}


@pytest.mark.parametrize("name", sc.bundled_names())
def test_bundled_scenarios_load(name):
    scenario = sc.load(name)
    assert scenario.name == name
    assert scenario.episode.learned_laps == 10


def test_defaults_come_from_the_schema():
    scenario = sc.load("lane-keeping")
    assert scenario.vehicle.grip == 1.0
    assert scenario.episode.simulation_frequency == 15
    assert scenario.episode.policy_frequency == 5


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_files_report_every_problem_with_its_line(name):
    path = BROKEN / name
    with pytest.raises(sc.ScenarioError) as info:
        sc.load(path)
    got = [(p.line, p.message) for p in info.value.problems]
    for line, fragment in EXPECTED[name]:
        assert any(g_line == line and fragment in msg for g_line, msg in got), got
    for problem in info.value.problems:
        assert str(problem).startswith(f"{path}:")


def test_oversized_file_is_rejected_before_parsing(tmp_path):
    big = tmp_path / "big.xml"
    big.write_bytes(b"<scenario>" + b" " * (sc.MAX_FILE_BYTES + 1) + b"</scenario>")
    with pytest.raises(sc.ScenarioError, match="limited to"):
        sc.load(big)


def test_missing_file_and_unknown_name():
    with pytest.raises(sc.ScenarioError, match="no such scenario file"):
        sc.load("does/not/exist.xml")
    with pytest.raises(sc.ScenarioError, match="not a scenario file nor a bundled scenario"):
        sc.load("nurburgring")


def test_cli_reports_a_broken_file_in_one_line_and_exits_2():
    path = BROKEN / "unknown-attribute.xml"
    proc = subprocess.run(
        [sys.executable, "-m", "lkbench", "drive", str(path), "--steps", "5"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines and all(line.startswith(f"{path}:") for line in lines)
    assert f"{path}:6:" in lines[0]
