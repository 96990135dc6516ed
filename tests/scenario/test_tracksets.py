"""Generated tracks by name, track sets and their splits (lkbench.scenario.tracksets)."""

from __future__ import annotations

import pytest

from lkbench import scenario as scenario_io
from lkbench.core.errors import InputError
from lkbench.scenario.generate import generate
from lkbench.scenario.tracksets import check_split, track_set
from lkbench.scenario.xml import to_xml


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("LKBENCH_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache" / "tracks"


def test_a_generated_name_is_the_generators_track_written_once_into_the_cache(cache):
    scenario = scenario_io.load("gen-easy-5")
    assert scenario.name == "gen-easy-5" and scenario.backend == "highway"
    path = cache / "gen-easy-5.xml"
    assert scenario.source == str(path)
    assert path.read_bytes() == to_xml(generate(5, "easy"))  # scenario generate's track
    written = path.stat().st_mtime_ns
    assert scenario_io.load("gen-easy-5") == scenario
    assert path.stat().st_mtime_ns == written  # not written again
    sumo = scenario_io.load("gen-easy-5-sumo")
    assert sumo.backend == "sumo" and sumo.name == "gen-easy-5-sumo"
    assert sumo.track == scenario.track  # the same track on the other simulator


def test_a_track_set_is_a_slice_of_seeds_and_bad_ones_are_one_line_errors():
    assert track_set("gen-medium[1000:1003]") == [f"gen-medium-{s}" for s in (1000, 1001, 1002)]
    assert track_set("gen-hard-sumo[0:1]") == ["gen-hard-0-sumo"]
    for bad in ("gen-medium[5:5]", "gen-medium[0:2000]", "gen-extreme[0:5]", "medium[0:5]"):
        with pytest.raises(InputError) as err:
            track_set(bad)
        assert "\n" not in str(err.value)


def test_training_and_test_sets_must_not_share_a_track():
    check_split("gen-medium[1000:1100]", "gen-medium[0:50]")  # MetaDrive's split
    check_split("gen-medium[0:50]", "gen-hard[0:50]")  # other difficulties: other tracks
    with pytest.raises(InputError, match="share 10 tracks"):
        check_split("gen-medium[1000:1100]", "gen-medium[1090:1110]")
