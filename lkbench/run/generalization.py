"""A trained policy on a set of tracks it has not seen: how far it transfers.

``lkbench eval RUN --scenario gen-medium[0:50]`` drives the run's policy on every track
of the set by the fixed evaluation protocol (scheme none, the fixed evaluation seeds,
each track's own step limit) and, on the same episodes, the centerline reference
driver. A track's score is the policy's laps over the reference driver's: tracks of
different lengths and difficulty then pool, as Atari's scores are normalised by a
human's before they are averaged (a score of 1 laps as many times as the reference
driver; a generated track is one the reference driver laps, so the ratio is defined).
The set's score is the mean over its tracks, with the median and the share of tracks
on which the policy completed a lap; per track, the lane-keeping numbers as every
evaluation records them.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lkbench.agents.scripted import make_policy
from lkbench.core.jsonio import write_json
from lkbench.run.evaluation import EVAL_TERMINATION, evaluate
from lkbench.run.train import load_run
from lkbench.scenario.tracksets import track_set

#: What a track's row keeps of its evaluation means.
TRACK_METRICS = (
    "laps", "off_track_share", "mean_abs_track_pos", "rms_offset_m", "min_edge_distance_m",
    "admissibility",
)  # fmt: skip
#: The file a set's evaluation is written to.
TRACKS_FILE = "tracks.json"


def set_directory_name(spec: str) -> str:
    """``eval-gen-medium-0-50`` for ``gen-medium[0:50]`` (no brackets in paths)."""
    return "eval-" + spec.replace("[", "-").replace(":", "-").rstrip("]")


def evaluate_on_tracks(
    run_dir: Path,
    spec: str,
    episodes: int = 1,
    out: Path | None = None,
    on_track: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The run's policy and the reference driver on every track of ``spec``; the result
    (written to ``out/tracks.json`` when given). ``on_track(name)`` after each track."""
    rows = []
    for name in track_set(spec):
        _cfg, agent, env = load_run(
            run_dir, name, termination=EVAL_TERMINATION, own_step_limit=True
        )
        try:
            policy = evaluate(env, agent, episodes=episodes)["mean"]
            pilot = make_policy("centerline", env.track, env.scenario.vehicle, 0)
            reference = evaluate(env, pilot, episodes=episodes)["mean"]
        finally:
            env.close()
        row = {"track": name, "reference_laps": reference["laps"]}
        row |= {m: policy.get(m) for m in TRACK_METRICS}
        row["score"] = policy["laps"] / max(reference["laps"], 1e-9)
        rows.append(row)
        if on_track is not None:
            on_track(name)
    scores = [row["score"] for row in rows]
    result = {
        "scenario": spec,
        "tracks": len(rows),
        "episodes_per_track": episodes,
        "termination": EVAL_TERMINATION,
        "score_mean": float(np.mean(scores)),
        "score_median": float(np.median(scores)),
        "lapped_share": float(np.mean([row["laps"] >= 1 for row in rows])),
        "per_track": rows,
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / TRACKS_FILE, result)
    return result
