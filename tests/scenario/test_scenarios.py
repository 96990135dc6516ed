"""Scenario files: the bundled ones load; broken ones fail with FILE:LINE, fast."""

from __future__ import annotations

from pathlib import Path

import pytest

from lkbench import scenario as sc
from lkbench.testing import invoke
from lkbench.world.segments import Straight

BROKEN = Path(__file__).parent.parent / "data" / "broken"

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
    "not-closed.xml": [
        (4, "does not close: the last segment ends 7.39 m and 5.00 degrees"),
        (4, "at dx +7.39 m, dy +0.11 m, heading -5.00 degrees"),  # which way to fix it
    ],
    "tight-radius.xml": [(6, "radius 7 m is too tight"), (8, "use a radius of at least 10 m")],
    "step-limit.xml": [(6, "maxSteps 200 (40 s at 5 Hz) cannot allow learnedLaps 10 of 581 m")],
    "missing-sumo-files.xml": [
        (4, "nodes file 'nowhere.nod.xml' not found"),
        (4, "edges file 'nowhere.edg.xml' not found"),
    ],
    "sumo-on-highway.xml": [(4, 'a <sumo> track needs backend="sumo"')],
    "unknown-element.xml": [(6, "Element 'weather': This element is not expected")],
    "bad-segment.xml": [(5, "'length'"), (6, "'400'"), (6, "'up'")],
    "unknown-features.xml": [(6, "beyond the lap of 361.0 m"), (7, "unknown feature set")],
    "empty.xml": [(1, "Document is empty")],
    "wrong-root.xml": [(2, "No matching global declaration")],
    "deep-nesting.xml": [(2, "Excessive depth")],
    "beams-out-of-range.xml": [(6, "angle 18 is 200 degrees, outside SCR's [-180, 180]")],
    "beams-count.xml": [(8, "SCR has 19 rangefinders, got 7 angles")],
    "beams-nan.xml": [(6, "angle 9 is nan: rangefinder angles must be finite")],
    "sumo-ego-lane.xml": [(6, "ego lane 2 does not exist: the road has lanes 0..1")],
    # the schema's problem and the meaning's, together
    "schema-and-meaning.xml": [
        (11, "Element 'weather': This element is not expected"),
        (4, "the track does not close"),
    ],
}


def test_the_corpus_covers_every_broken_file():
    assert sorted(p.name for p in BROKEN.glob("*.xml")) == sorted(EXPECTED)
    assert len(EXPECTED) >= 15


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


def test_a_100_mb_file_is_rejected_before_parsing(tmp_path):
    big = tmp_path / "big.xml"
    with big.open("wb") as f:
        f.write(b"<scenario>")
        f.truncate(100 * 2**20)
    with pytest.raises(sc.ScenarioError, match="the limit is"):
        sc.load(big)


def test_dataclass_defaults_equal_the_schema_defaults():
    minimal = (
        b'<scenario version="1" name="m" backend="highway"><track>'
        b'<segments><straight length="100"/></segments></track></scenario>'
    )
    parsed = sc.parse(minimal, check=False)
    built = sc.Scenario("m", "highway", sc.SegmentTrack((Straight(100.0),)))
    assert parsed == built


def test_validate_command_over_bundled_and_broken_files():
    bundled = sorted(str(p) for p in sc.bundled_dir().glob("*.xml"))
    ok = invoke("scenario", "validate", *bundled)
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.count(": valid") == len(bundled)
    broken = sorted(str(p) for p in BROKEN.glob("*.xml"))
    # One process for the whole corpus: a hang or a crash on any file fails here.
    bad = invoke("scenario", "validate", *broken)
    assert bad.returncode == 2
    assert "Traceback" not in bad.stderr
    reported = {line.split(":", 1)[0] for line in bad.stderr.splitlines()}
    assert reported == set(broken)


def test_missing_file_and_unknown_name():
    with pytest.raises(sc.ScenarioError, match="no such scenario file"):
        sc.load("does/not/exist.xml")
    with pytest.raises(sc.ScenarioError, match="not a scenario file nor a bundled scenario"):
        sc.load("nurburgring")


def test_cli_reports_a_broken_file_in_one_line_and_exits_2():
    path = BROKEN / "unknown-attribute.xml"
    proc = invoke("drive", str(path), "--steps", "5")
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines and all(line.startswith(f"{path}:") for line in lines)
    assert f"{path}:6:" in lines[0]


def test_show_and_render_from_the_cli(tmp_path):
    shown = invoke("scenario", "show", "hairpin")
    assert shown.returncode == 0 and "tightest radius" in shown.stdout
    png = tmp_path / "hairpin.png"
    drawn = invoke("scenario", "render", "hairpin", "-o", str(png))
    assert drawn.returncode == 0, drawn.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _format_page_examples() -> list[str]:
    page = (Path(__file__).parents[2] / "docs" / "scenario-format.md").read_text()
    return [block.split("```")[0].strip() for block in page.split("```xml")[1:]]


@pytest.mark.parametrize("example", _format_page_examples())
def test_every_xml_example_of_the_format_page_validates(example):
    """What the page shows is what the schema and the checks accept."""
    if example.startswith("<track>"):  # a fragment: the track element of a scenario
        backend = "sumo" if "<sumo " in example else "highway"
        example = f'<scenario version="1" name="example" backend="{backend}">{example}</scenario>'
        # A <sumo> track's files are not beside this example: check the schema only.
        sc.parse(example.encode(), "example.xml", check=backend != "sumo")
    else:
        sc.parse(example.encode(), "example.xml")
