"""The scripted drivers' equivalence of two paths, from reference records (unit tests
of lkbench's own report; the records are made up, no simulator runs)."""

from __future__ import annotations

import copy

from lkbench.report.driver_equivalence import TOLERANCES, compare_drivers, drivers_markdown


def _record(scenario: str, driver: str, laps: float, lap: float | None, pos: float) -> dict:
    episode = {"laps": laps, "last_lap_time_s": lap, "mean_abs_track_pos": pos,
               "off_track_share": 0.0}  # fmt: skip
    return {
        "cell": {"scenario": scenario, "driver": driver},
        "eval": {"mean": dict(episode), "per_episode": [episode]},
    }


def test_each_tolerance_is_a_bound_on_the_difference_of_the_means():
    laps, lap_time, track_pos, off_track = TOLERANCES
    assert laps.agrees(19.0, 18.0) and not laps.agrees(19.0, 17.5)
    assert lap_time.agrees(31.5, 30.0) and not lap_time.agrees(31.6, 30.0)  # 5% of 30 s
    assert track_pos.agrees(0.15, 0.11) and not track_pos.agrees(0.17, 0.11)
    assert off_track.agrees(0.01, 0.0) and not off_track.agrees(0.02, 0.0)
    assert lap_time.agrees(None, None) and not lap_time.agrees(None, 30.0)  # no lap driven
    assert off_track.text(0.012, 0.0) == "1.200 / 0.000"


def test_drivers_pair_by_scenario_and_driver_and_say_whether_they_agree():
    fast = [
        _record("oval", "centerline", 19, 30.0, 0.10),
        _record("oval", "scr-simple", 8, 70, 0.05),
        _record("ring", "centerline", 12, 40.0, 0.10),
    ]
    reference = [copy.deepcopy(fast[1]), _record("oval", "centerline", 17, 30.0, 0.10)]
    rows = compare_drivers(fast, reference)
    assert [(r.scenario, r.driver) for r in rows] == [
        ("oval", "centerline"),
        ("oval", "scr-simple"),
    ]
    parted, same = rows
    assert not parted.equal and not parted.within  # two laps apart
    assert same.equal and same.within
    text = "\n".join(drivers_markdown(rows, "a", "b"))
    assert "The scripted drivers' evaluation means, a / b:" in text
    assert "| oval | centerline | 19.000 / 17.000 | 30.000 / 30.000 |" in text
    assert text.count("**no**") == 1
    assert drivers_markdown([], "a", "b") == []


def test_a_pair_of_drivers_only_suites_shows_their_drivers_and_no_claims():
    from lkbench.report.equivalence import compared, equivalence_page
    from lkbench.report.leaderboard import SuiteResults

    rec = [_record("oval", "centerline", 19, 30.0, 0.1)]
    fast, ref = (SuiteResults(name, {}, [], 0, references=rec) for name in ("f", "r"))
    pair = compared(fast, ref)
    assert pair.verdicts == [] and len(pair.drivers) == 1
    page = equivalence_page([pair])
    assert page is not None
    assert "## f against r (the scripted drivers only: 1 and 1 reference cells)" in page
    assert "| claim |" not in page and "| oval | centerline |" in page
