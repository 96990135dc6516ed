"""A policy on a set of tracks, and how far a trained policy transfers to tracks it has
not seen (docs/generalization.md).

Every track of a set is driven by the fixed evaluation protocol (scheme none, the fixed
evaluation seeds, the run's step limit); a track's row keeps its evaluation means
(:data:`TRACK_METRICS`). A track's **score** is the policy's distance on the road
(``distance_on_road_m``: raced before its first step off the road) over the centerline
reference driver's on the same episodes: route completion, as MetaDrive and
Learn-to-Race score generalisation, normalised by a reference driver as Atari's scores
are normalised by a human's, so that tracks of different lengths and difficulty pool
(1: as far on the road as the reference driver; it can exceed 1, a faster driver
covering more road in the same steps). A set's score is the mean over its tracks.

``lkbench eval RUN --scenario gen-medium[0:50]`` drives both here; a suite with
``test_tracks`` records the policy's rows in each cell and the reference driver's in
its reference cells, and the leaderboard divides them (publishing never simulates).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lkbench.agents.scripted import Policy, make_policy
from lkbench.core.jsonio import read_json, write_json
from lkbench.run.evaluation import EVAL_TERMINATION, evaluate
from lkbench.run.rundir import RunDir
from lkbench.run.train import load_run, make_env
from lkbench.scenario.tracksets import set_slug, track_set

#: What a track's row keeps of its evaluation means.
TRACK_METRICS = (
    "laps", "distance_m", "distance_on_road_m", "off_track_share", "mean_abs_track_pos",
    "rms_offset_m", "min_edge_distance_m", "admissibility",
)  # fmt: skip
#: The file a set's evaluation is written to.
TRACKS_FILE = "tracks.json"
#: The scripted driver whose distance on the road a track's score divides by.
REFERENCE_DRIVER = "centerline"

#: A function making the env of one track (by name).
EnvMaker = Callable[[str], Any]


def set_directory_name(spec: str) -> str:
    """``eval-gen-medium-0-50`` for ``gen-medium[0:50]`` (no brackets in paths)."""
    return "eval-" + set_slug(spec)


def drive_tracks(
    policy_for: Callable[[Any], Policy],
    tracks: Sequence[str],
    make: EnvMaker,
    episodes: int = 1,
    on_track: Callable[[str], None] | None = None,
) -> list[tuple[str, dict[str, Any]]]:
    """``policy_for(env)`` evaluated on each track's env (``make(name)``): (track, the
    evaluation's result) per track; ``on_track(name)`` after each."""
    results = []
    for name in tracks:
        env = make(name)
        try:
            results.append((name, evaluate(env, policy_for(env), episodes=episodes)))
        finally:
            env.close()
        if on_track is not None:
            on_track(name)
    return results


def track_rows(results: Sequence[tuple[str, dict[str, Any]]]) -> list[dict[str, Any]]:
    """A row per track: its name and its evaluation means of :data:`TRACK_METRICS`."""
    return [{"track": name} | {m: r["mean"].get(m) for m in TRACK_METRICS} for name, r in results]


def reference_policy(driver: str = REFERENCE_DRIVER, seed: int = 0) -> Callable[[Any], Policy]:
    """A scripted driver, built for each track's env (it plans on the track)."""
    return lambda env: make_policy(driver, env.track, env.scenario.vehicle, seed)


def scores(rows: Sequence[dict[str, Any]], reference: Sequence[dict[str, Any]]) -> list[float]:
    """Each track's score: the policy's distance on the road over the reference
    driver's (rows and reference rows of the same tracks, in the same order)."""
    names, ref_names = [r["track"] for r in rows], [r["track"] for r in reference]
    if names != ref_names:
        raise ValueError(f"reference rows of other tracks ({ref_names[:2]}..., not {names[:2]}...)")
    return [
        float(row["distance_on_road_m"]) / max(float(ref["distance_on_road_m"]), 1e-9)
        for row, ref in zip(rows, reference, strict=True)
    ]


def run_on_tracks(
    run_dir: Path,
    spec: str,
    episodes: int = 1,
    grip_band: tuple[float, float] | None = None,
    noise_band: tuple[float, float] | None = None,
    on_track: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """A finished run's rows on every track of ``spec``: the agent is loaded once (on
    the first track's env, which then drives that track), each other track gets its
    own env (the run's features, scheme none, the run's step limit)."""
    tracks = track_set(spec)
    cfg, agent, first = load_run(
        run_dir, tracks[0], termination=EVAL_TERMINATION, grip_band=grip_band,
        noise_band=noise_band,
    )  # fmt: skip
    driven = cfg | {"termination": EVAL_TERMINATION, "grip_band": grip_band}
    driven |= {"noise_band": noise_band}
    built = {tracks[0]: first}
    make = lambda track: built.pop(track, None) or make_env(driven, track)  # noqa: E731
    return track_rows(drive_tracks(lambda env: agent, tracks, make, episodes, on_track))


def evaluate_on_tracks(
    run_dir: Path,
    spec: str,
    episodes: int = 1,
    out: Path | None = None,
    on_track: Callable[[str], None] | None = None,
    grip_band: tuple[float, float] | None = None,
    noise_band: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """The run's policy and the reference driver on every track of ``spec`` (the same
    envs, the nominal conditions for the reference driver); the result, written to
    ``out/tracks.json`` when given. ``on_track(name)`` after each of the run's tracks."""
    rows = run_on_tracks(run_dir, spec, episodes, grip_band, noise_band, on_track)
    cfg = read_json(RunDir(run_dir).config)
    nominal = cfg | {"termination": EVAL_TERMINATION, "grip_band": None, "noise_band": None}
    names = [r["track"] for r in rows]
    reference = track_rows(
        drive_tracks(reference_policy(), names, lambda t: make_env(nominal, t), episodes)
    )
    per_track = [
        row | {"reference_distance_on_road_m": ref["distance_on_road_m"], "score": score}
        for row, ref, score in zip(rows, reference, scores(rows, reference), strict=True)
    ]
    result = {
        "scenario": spec,
        "tracks": len(rows),
        "episodes_per_track": episodes,
        "termination": EVAL_TERMINATION,
        "reference_driver": REFERENCE_DRIVER,
        **summary([row["score"] for row in per_track]),
        "per_track": per_track,
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / TRACKS_FILE, result)
    return result


def summary(track_scores: Sequence[float]) -> dict[str, float]:
    """A set's score: the mean of its tracks' scores, their median, and the share of
    tracks on which the policy went at least half as far on the road as the reference."""
    values = np.asarray(track_scores, float)
    return {
        "score_mean": float(np.mean(values)),
        "score_median": float(np.median(values)),
        "half_share": float(np.mean(values >= 0.5)),
    }
