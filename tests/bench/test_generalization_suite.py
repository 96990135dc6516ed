"""Suites that train on track sets and score on held-out tracks: the suite keys, the
cells and reference cells they make, a run through ``lkbench bench`` on the fast path
(real highway-env geometry, the real generator) and the generalization leaderboard."""

from __future__ import annotations

from pathlib import Path

import pytest

from lkbench.bench.cells import expand, reference_cells
from lkbench.bench.results import finished_runs
from lkbench.bench.suites import SuiteError, load_suite
from lkbench.core.jsonio import read_json
from lkbench.report.generalization import cell_scores, generalization_rows, generalization_table
from lkbench.testing import run_cli

SUITE = """\
algorithms: [qlearn]
terminations: [out-of-track]
scenarios: ["gen-easy[1000:1001]", "gen-easy[1000:1003]"]
test_tracks: "gen-easy[0:2]"
grip_band: [0.8, 1.0]
test_grip_band: [0.6, 0.7]
seeds: [100, 101]
max_episode_steps: 150
steps: {qlearn: 600}
eval_episodes: 1
curve_points: 2
path: fast
"""


@pytest.fixture(autouse=True)
def _track_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("LKBENCH_CACHE", str(tmp_path / "cache"))


def _suite(tmp_path: Path, text: str = SUITE) -> Path:
    path = tmp_path / "gen.yml"
    path.write_text(text)
    return path


def test_cells_of_track_sets_hash_every_track_and_the_held_out_set(tmp_path):
    suite = load_suite(_suite(tmp_path))
    cells = expand(suite)
    assert [c.scenario_name for c in cells[::2]] == ["gen-easy-1000-1001", "gen-easy-1000-1003"]
    assert all(
        c.test_tracks == "gen-easy[0:2]" and "test_tracks_sha256" in c.identity for c in cells
    )
    one, three = cells[0].identity["scenario_sha256"], cells[2].identity["scenario_sha256"]
    assert one != three  # the hash covers every track of the set
    refs = reference_cells(suite)
    # the scored training tracks of each set (as many as the held-out set has) and the
    # held-out set, for each scripted driver
    assert sorted({r.scenario for r in refs}) == [
        "gen-easy[0:2]", "gen-easy[1000:1001]", "gen-easy[1000:1002]"
    ]  # fmt: skip
    assert all(r.eval_episodes == suite.test_episodes for r in refs)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("max_episode_steps: 150\n", ""), "gives max_episode_steps"),
        (('"gen-easy[0:2]"', '"gen-easy[1000:1002]"'), "share 2 tracks"),
        (('"gen-easy[0:2]"', "racetrack"), "test_tracks must be a track set"),
        (('"gen-easy[1000:1001]", ', "racetrack, "), "trains on track sets only"),
        (('"gen-easy[1000:1001]"', '"gen-easy[1001:1000]"'), "FIRST < END"),
        (("[0.6, 0.7]", "[0.7, 0.6]"), "LO <= HI"),
        (("[0.8, 1.0]", "slippery"), "grip_band must be [LO, HI]"),
        (('test_tracks: "gen-easy[0:2]"\n', ""), "give test_tracks"),
    ],
)
def test_bad_track_keys_are_refused_with_the_file_and_line(tmp_path, change, message):
    text = SUITE.replace(*change)
    with pytest.raises(SuiteError) as info:
        load_suite(_suite(tmp_path, text))
    assert message in str(info.value) and "gen.yml:" in str(info.value)


@pytest.mark.slow
def test_a_generalization_suite_runs_records_and_publishes(tmp_path):
    results, out = tmp_path / "results", tmp_path / "leaderboards"
    done = run_cli("bench", "--suite", str(_suite(tmp_path)), "--results", str(results),
                   "--workers", "2", "--allow-dirty")  # fmt: skip
    assert done.returncode == 0, done.stderr
    verified = run_cli("results", "verify", str(results))
    assert verified.returncode == 0, verified.stdout + verified.stderr
    suite_dir = results / "gen"
    meta = read_json(suite_dir / "suite.json")
    records = [read_json(suite_dir / c / "record.json") for c in meta["cells"]]
    for record in records:
        held_out = record["generalization"]
        assert [r["track"] for r in held_out["test"]["rows"]] == ["gen-easy-0", "gen-easy-1"]
        assert held_out["train"]["tracks"] in ("gen-easy[1000:1001]", "gen-easy[1000:1002]")
        assert record["summary"]["scenario"] in ("gen-easy[1000:1001]", "gen-easy[1000:1003]")
        assert record["cell"]["path"] == "fast"
        assert held_out["test_grip"]["grip_band"] == [0.6, 0.7]
        assert [r["track"] for r in held_out["test_grip"]["rows"]] == ["gen-easy-0", "gen-easy-1"]
        config = read_json(suite_dir / record["cell_id"] / "run" / "config.json")
        assert config["grip_band"] == [0.8, 1.0]
    references = [read_json(suite_dir / c / "record.json") for c in meta["references"]]
    centerline = [r for r in references if r["cell"]["driver"] == "centerline"]
    for record in centerline:  # a generated track is one the reference driver stays on
        assert all(row["off_track_share"] == 0.0 for row in record["tracks"])
    runs = finished_runs([suite_dir / c for c in meta["cells"]])
    for run in runs:
        scored = cell_scores(run, {r["cell"]["scenario"]: r["tracks"] for r in centerline})
        assert scored is not None
        assert scored["gap"] == pytest.approx(scored["train"] - scored["test"])
    published = run_cli("leaderboard", "--results", str(results), "--out", str(out))
    assert published.returncode == 0, published.stderr
    page = (out / "gen.md").read_text()
    assert "## Generalization" in page and "scr-simple (scripted)" in page
    assert "## The paper's claims" not in page  # not the paper's experiment
    assert "held-out tracks at a held-out grip" in page
    assert (out / "gen-generalization.png").is_file()
    html = (out / "index.html").read_text()
    assert "<h3>Generalization</h3>" in html and 'alt="gen: gen-generalization"' in html


def _run(scenario: str, seed: int, train: list[float], test: list[float]):
    """A finished run of a track set whose policy went ``train``/``test`` metres on the
    road on each track (a unit test of the table: no simulation)."""
    from lkbench.bench.results import Run

    def rows(prefix: str, metres: list[float]):
        return [
            {"track": f"{prefix}-{k}", "laps": 0, "distance_on_road_m": m}
            for k, m in enumerate(metres)
        ]

    return Run(
        scenario=scenario, backend="highway", algo="qlearn", termination="none",
        reward="penalised", overrides="-", seed=seed, converged=False, episodes=1, steps=1,
        budget=1, max_episode_steps=1, wall_time_s=0.0, evaluation={}, directory=Path("."),
        generalization={
            "train": {"tracks": "gen-easy[1000:1002]", "rows": rows("train", train)},
            "test": {"tracks": "gen-easy[0:2]", "rows": rows("test", test)},
        },
    )  # fmt: skip


def _reference(driver: str, scenario: str, prefix: str, metres: list[float]) -> dict:
    rows = [{"track": f"{prefix}-{k}", "distance_on_road_m": m} for k, m in enumerate(metres)]
    return {"cell": {"driver": driver, "scenario": scenario}, "tracks": rows}


def test_scores_divide_by_the_reference_driver_per_track_and_the_gap_subtracts():
    """The reference goes 100 and 200 m on the training tracks, 400 and 100 m on the
    held-out ones; a run going 100 and 100, then 100 and 50, scores (1 + 0.5) / 2 =
    0.75 on its training tracks and (0.25 + 0.5) / 2 = 0.375 held out: a gap of 0.375.
    SimpleDriver's 200 and 100 m held out score (0.5 + 1) / 2 = 0.75."""
    references = [
        _reference("centerline", "gen-easy[1000:1002]", "train", [100.0, 200.0]),
        _reference("centerline", "gen-easy[0:2]", "test", [400.0, 100.0]),
        _reference("scr-simple", "gen-easy[0:2]", "test", [200.0, 100.0]),
    ]
    runs = [_run("gen-easy[1000:1003]", s, [100.0, 100.0], [100.0, 50.0]) for s in (1, 2)]
    rows = generalization_rows(runs, references)
    agent, scripted = rows
    assert agent["training_tracks"] == 3 and agent["seeds"] == 2
    assert agent["train"][0] == pytest.approx(0.75)
    assert agent["test"][0] == pytest.approx(0.375)
    assert agent["gap"][0] == pytest.approx(0.375)
    assert scripted["agent"] == "scr-simple (scripted)" and scripted["test"][0] == 0.75
    assert agent["test_grip"] is None  # not scored at a held-out grip: no column
    assert "held-out grip" not in generalization_table(rows)
    assert generalization_rows(runs, references[1:]) == rows[1:]  # no reference: no row
