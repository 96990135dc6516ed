"""Training on a set of generated tracks and scoring on held-out ones, end to end (real
highway-env, the real generator, the CLI)."""

from __future__ import annotations

import json

import pytest

from lkbench.testing import invoke


@pytest.mark.slow
def test_train_on_a_track_set_then_score_on_held_out_tracks(tmp_path, monkeypatch):
    monkeypatch.setenv("LKBENCH_CACHE", str(tmp_path / "cache"))
    run = tmp_path / "run"
    trained = invoke(
        "train", "--algo", "qlearn", "--scenario", "gen-easy[1000:1002]", "--steps", "400",
        "--max-episode-steps", "100", "--out", str(run),
    )  # fmt: skip
    assert trained.returncode == 0, trained.stderr
    summary = json.loads((run / "summary.json").read_text())
    assert summary["scenario"] == "gen-easy[1000:1002]" and summary["episodes"] == 4
    scored = invoke("eval", str(run), "--scenario", "gen-easy[0:2]")
    assert scored.returncode == 0, scored.stderr
    result = json.loads((run / "eval-gen-easy-0-2" / "tracks.json").read_text())
    assert [row["track"] for row in result["per_track"]] == ["gen-easy-0", "gen-easy-1"]
    for row in result["per_track"]:
        reference = row["reference_distance_on_road_m"]
        assert reference > 100.0  # the reference driver stays on a generated track
        assert row["score"] == pytest.approx(row["distance_on_road_m"] / reference)
    assert result["score_mean"] == pytest.approx(
        sum(row["score"] for row in result["per_track"]) / 2
    )
    refused = invoke("eval", str(run), "--scenario", "gen-easy[3:3]")
    assert refused.returncode == 2 and "FIRST < END" in refused.stderr
    no_video = invoke("eval", str(run), "--scenario", "gen-easy[0:2]", "--video", str(tmp_path))
    assert no_video.returncode == 2 and "--video" in no_video.stderr


@pytest.mark.slow
def test_train_on_grip_and_noise_bands_and_evaluate_on_held_out_ones(tmp_path):
    """--grip / --noise LO:HI train with each episode's grip and noise factor drawn
    from the bands (recorded); eval drives the scenario's unless told other bands."""
    run = tmp_path / "run"
    trained = invoke(
        "train", "--algo", "qlearn", "--scenario", "racetrack", "--steps", "300",
        "--max-episode-steps", "100", "--grip", "0.8:1.0", "--noise", "0:1", "--out", str(run),
    )  # fmt: skip
    assert trained.returncode == 0, trained.stderr
    config = json.loads((run / "config.json").read_text())
    assert config["grip_band"] == [0.8, 1.0] and config["noise_band"] == [0.0, 1.0]
    nominal = invoke("eval", str(run), "--episodes", "1")
    held_out = invoke("eval", str(run), "--episodes", "1", "--grip", "0.6:0.7", "--noise",
                      "1.5:2", "--out", str(tmp_path / "held-out"))  # fmt: skip
    assert nominal.returncode == 0 and held_out.returncode == 0, held_out.stderr
    bad = invoke("eval", str(run), "--grip", "slippery")
    assert bad.returncode == 2 and "--grip slippery" in bad.stderr


def test_a_run_on_a_track_rotation_takes_no_checkpoints(tmp_path, monkeypatch):
    """A checkpoint keeps one generator, not the rotation's place and its tracks'
    generators: a resumed rotation would not be the uninterrupted run, so none is taken
    (a killed run on a set starts again); a single track's run takes them."""
    from lkbench.run.checkpoints import Checkpointer
    from lkbench.task.env import LaneKeepingEnv
    from lkbench.task.rotation import TrackRotation

    monkeypatch.setenv("LKBENCH_CACHE", str(tmp_path / "cache"))

    class Checkpointable:
        def save_checkpoint(self, path): ...

        def restore_checkpoint(self, path): ...

    rotation = TrackRotation(["gen-easy-1000", "gen-easy-1001"])
    single = LaneKeepingEnv("racetrack")
    try:
        assert not Checkpointer(tmp_path, Checkpointable(), rotation, 0.0).enabled
        assert Checkpointer(tmp_path, Checkpointable(), single, 0.0).enabled
    finally:
        rotation.close()
        single.close()


def test_evaluations_drive_the_scenario_s_conditions_not_the_training_bands():
    """The learning curve's evaluations are the final evaluation's kind: scheme none
    and the scenario's own grip and sensors, whatever bands a run trains on."""
    from lkbench.run.train import TrainConfig, evaluation_config

    config = TrainConfig("qlearn", "racetrack", "out", termination="stuck",
                         grip_band=(0.8, 1.0), noise_band=(0.0, 1.0))  # fmt: skip
    evaluated = evaluation_config(config)
    assert (evaluated.termination, evaluated.grip_band, evaluated.noise_band) == (
        "none",
        None,
        None,
    )
