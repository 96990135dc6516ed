"""Generated tracks: closed, valid, deterministic in their seed, of the difficulty
they say, and lapped by the centerline reference driver on both backends."""

from __future__ import annotations

import math

import pytest

from lkbench.agents.scripted import make_policy
from lkbench.run.evaluation import run_episode
from lkbench.scenario import load, to_xml
from lkbench.scenario.checks import check_meaning
from lkbench.scenario.generate import DIFFICULTIES, generate, track_properties
from lkbench.task.env import LaneKeepingEnv
from lkbench.testing import invoke
from lkbench.world.segments import Arc, Clothoid, closing_gap


def _check(seed: int, difficulty: str) -> None:
    scenario = generate(seed, difficulty)
    segments = scenario.track.segments
    gap_m, gap_deg = closing_gap(segments)
    assert gap_m < 0.05 and gap_deg < 0.05
    assert check_meaning(scenario) == []
    band = DIFFICULTIES[difficulty]
    props = track_properties(segments)
    assert band.radius[0] - 1e-6 <= props.tightest_radius_m <= band.radius[1]
    assert any(isinstance(s, Clothoid) for s in segments) == (band.clothoid > 0)


@pytest.mark.parametrize("difficulty", sorted(DIFFICULTIES))
def test_fifty_tracks_of_each_difficulty_close_and_validate(difficulty):
    for seed in range(50):
        _check(seed, difficulty)


@pytest.mark.slow
@pytest.mark.parametrize("difficulty", sorted(DIFFICULTIES))
def test_a_thousand_tracks_of_each_difficulty_close_and_validate(difficulty):
    for seed in range(1000, 2000):
        _check(seed, difficulty)


def test_a_track_is_its_seed_s_on_every_call_and_another_seed_s_is_another():
    assert to_xml(generate(3, "hard")) == to_xml(generate(3, "hard"))
    assert to_xml(generate(3, "hard")) != to_xml(generate(4, "hard"))
    assert generate(3, "hard").track != generate(3, "medium").track


def test_the_difficulties_are_ordered_by_what_they_measure():
    def median(difficulty, key):
        values = sorted(key(track_properties(generate(s, difficulty).track.segments))
                        for s in range(20))  # fmt: skip
        return values[10]

    radius = [median(d, lambda p: p.tightest_radius_m) for d in ("easy", "medium", "hard")]
    change = [median(d, lambda p: p.max_curvature_change) for d in ("easy", "medium", "hard")]
    assert radius == sorted(radius, reverse=True) and change == sorted(change)


def test_track_properties_of_a_circle_are_known():
    circle = (Arc(50.0, 360.0, "left"),)
    props = track_properties(circle)
    assert props.length_m == pytest.approx(2 * math.pi * 50)
    assert props.curve_share == 1.0 and props.tightest_radius_m == 50.0
    assert props.max_curvature_change == 0.0


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["highway", "sumo"])
@pytest.mark.parametrize("difficulty", sorted(DIFFICULTIES))
def test_the_centerline_driver_laps_generated_tracks_on_both_backends(difficulty, backend):
    for seed in (11, 12):
        env = LaneKeepingEnv(generate(seed, difficulty, backend=backend), termination="none")
        try:
            policy = make_policy("centerline", env.track, env.scenario.vehicle, 0)
            summary = run_episode(env, policy, 1_000_000, max_steps=2000).summary
        finally:
            env.close()
        assert summary["laps"] >= 1 and summary["off_track_share"] == 0.0, (seed, summary)


def test_the_cli_writes_a_valid_file_and_refuses_a_bad_difficulty(tmp_path):
    out = tmp_path / "t.xml"
    done = invoke("scenario", "generate", "--seed", "5", "--difficulty", "easy", "-o", str(out))
    assert done.returncode == 0, done.stderr
    assert "tightest radius" in done.stdout
    scenario = load(out)
    assert scenario.name == "gen-easy-5"
    assert "Lap times (scheme none, highway): centerline " in scenario.description
    bad = invoke("scenario", "generate", "--seed", "5", "--difficulty", "brutal")
    assert bad.returncode == 2 and "choose one of easy, medium, hard" in bad.stderr
