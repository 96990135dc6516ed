"""A suite's trained agents driven on both paths: do two paths part in training or in
their evaluation's traffic?

For every finished learning cell of a suite directory whose model is on disk (models
are not committed: run the suite into a results directory of your own), the
evaluation its record holds (on the path it trained on) and the evaluation of the same
model on the other path's simulator (``lkbench eval RUN --path OTHER``'s: the same
fixed seeds, scheme none, the cell's episode count). Without opponents the two paths'
envs are the same bit for bit, so the two columns differ only through the traffic
(docs/fast-path.md): when the fast path's agents, driven on the reference simulator,
score what the reference path's own agents score, the gap is the evaluation's
traffic; when they keep their fast-path score, it was learned.

    python benchmarks/cross_evaluation.py RESULTS/SUITE [--algo A] [--scenario S]
        [--markdown FILE]
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from lkbench.agents import one_thread_per_process
from lkbench.bench.cells import run_dir
from lkbench.core.jsonio import read_json
from lkbench.run.evaluation import EVAL_TERMINATION, evaluate
from lkbench.run.train import load_run

#: What is compared: the evaluation's laps and off-track share (claim d's inputs).
MEASURES = ("laps", "off_track_share")
OTHER = {"fast": "reference", "reference": "fast"}


def causes(per_episode: list[dict]) -> str:
    """Each episode's end, as ``laps/cause`` (cause none: the step limit)."""
    return " ".join(f"{e['laps']}/{e.get('cause') or 'limit'}" for e in per_episode)


def cross(cell_dir: Path) -> dict | None:
    """The cell's own evaluation and its model's on the other path (None: no model)."""
    record = read_json(cell_dir / "record.json")
    cell = record["cell"]
    run = run_dir(cell_dir)
    if "algo" not in cell or not any(run.path.glob("model.*")):  # a reference driver
        return None
    other = OTHER[cell.get("path", "reference")]
    _cfg, agent, env = load_run(run.path, termination=EVAL_TERMINATION, path=other)
    result = evaluate(env, agent, episodes=cell["eval_episodes"])
    env.close()
    return {
        "cell": cell,
        "own": {m: record["eval"]["mean"][m] for m in MEASURES},
        "other": {m: result["mean"][m] for m in MEASURES},
        "own_ends": causes(record["eval"]["per_episode"]),
        "other_ends": causes(result["per_episode"]),
        "other_path": other,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("suite_dir", type=Path, help="RESULTS/SUITE, models on disk")
    parser.add_argument("--algo", help="only this algorithm's cells")
    parser.add_argument("--scenario", help="only this scenario's cells")
    parser.add_argument("--markdown", type=Path, help="also write the table here")
    args = parser.parse_args()
    one_thread_per_process()  # the compiled env step is parallel: one thread, as a worker
    rows = []
    for cell_dir in sorted(p.parent for p in args.suite_dir.glob("*/record.json")):
        cell = read_json(cell_dir / "record.json")["cell"]
        wanted = (args.algo, cell.get("algo")), (args.scenario, cell.get("scenario"))
        if any(asked not in (None, value) for asked, value in wanted):
            continue
        if (row := cross(cell_dir)) is not None:
            rows.append(row)
            print(f"{cell_dir.name}: {row['own']} -> {row['other']}", flush=True)
    if not rows:
        raise SystemExit(f"{args.suite_dir}: no finished learning cell with its model on disk")
    header = ["algorithm", "scenario", "seed", "laps (own / other)",
              "off-track % (own / other)", "episodes: laps/end (own)", "(other)"]  # fmt: skip
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        c, own, other = r["cell"], r["own"], r["other"]
        lines.append(
            f"| {c['algo']} | {c['scenario']} | {c['seed']} | {own['laps']:.1f} / "
            f"{other['laps']:.1f} | {100 * own['off_track_share']:.1f} / "
            f"{100 * other['off_track_share']:.1f} | {r['own_ends']} | {r['other_ends']} |"
        )
    for m in MEASURES:
        own_mean = statistics.fmean(r["own"][m] for r in rows)
        other_mean = statistics.fmean(r["other"][m] for r in rows)
        lines.append(f"\nmean {m}: own path {own_mean:.3f}, other path {other_mean:.3f}")
    text = "\n".join(lines)
    print(f"\n{rows[0]['cell']['path']} path's agents, driven on the {rows[0]['other_path']} path:")
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n")


if __name__ == "__main__":
    main()
