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

With ``--against RESULTS/TWIN`` (the twin suite on the other path: its committed
records are enough), each algorithm and scenario also gets the leaderboard's
statistics (IQM and its 95% stratified-bootstrap interval, probability of
improvement) of three samples: this suite's agents on their own path, the same agents
on the other path, and the twin's own agents.

    python benchmarks/cross_evaluation.py RESULTS/SUITE [--against RESULTS/TWIN]
        [--algo A] [--scenario S] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from lkbench.agents import one_thread_per_process
from lkbench.bench.cells import run_dir
from lkbench.bench.results import Run, run_of
from lkbench.core.jsonio import read_json
from lkbench.report.claims import keeps_the_lane
from lkbench.report.stats import probability_of_improvement, stratified_bootstrap_ci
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
    crossed = record | {"eval": {"mean": result["mean"], "per_episode": result["per_episode"]}}
    return {
        "cell": cell,
        "runs": (run_of(record, cell_dir), run_of(crossed, cell_dir)),
        "own": {m: record["eval"]["mean"][m] for m in MEASURES},
        "other": {m: result["mean"][m] for m in MEASURES},
        "own_ends": causes(record["eval"]["per_episode"]),
        "other_ends": causes(result["per_episode"]),
        "other_path": other,
    }


def twin_runs(twin_dir: Path) -> list[Run]:
    """The twin suite's learning cells, read once, by seed (the leaderboard's order: a
    bootstrap's interval depends on it)."""
    records = {p.parent: read_json(p) for p in twin_dir.glob("*/record.json")}
    runs = [run_of(r, d) for d, r in records.items() if "algo" in r["cell"]]  # not the drivers
    return sorted(runs, key=lambda run: run.seed)


def interval(values: list[float], scale: float) -> str:
    point, low, high = stratified_bootstrap_ci([[v * scale for v in values]])
    return f"{point:.1f} [{low:.1f}, {high:.1f}]"


def statistics_lines(rows: list[dict], twin: list[Run]) -> list[str]:
    """Per algorithm, scenario and measure: IQM [95% CI] of the agents on their own
    path, on the other, and of the twin's agents; P(other path > twin)."""
    header = ["algorithm", "scenario", "measure", "own path", "other path", "twin's agents",
              "P(other path > twin)"]  # fmt: skip
    lines = ["", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for algo, scenario in sorted({(r["cell"]["algo"], r["cell"]["scenario"]) for r in rows}):
        mine = [r for r in rows if (r["cell"]["algo"], r["cell"]["scenario"]) == (algo, scenario)]
        for m in MEASURES:
            scale = 100.0 if m == "off_track_share" else 1.0
            own, other = [r["own"][m] for r in mine], [r["other"][m] for r in mine]
            theirs = [
                run.evaluation[m] for run in twin if (run.algo, run.scenario) == (algo, scenario)
            ]
            if not theirs:
                continue
            p = probability_of_improvement([other], [theirs])
            lines.append(
                f"| {algo} | {scenario} | {m} | {interval(own, scale)} | "
                f"{interval(other, scale)} | {interval(theirs, scale)} | {p:.2f} |"
            )
    return lines


def verdict_lines(rows: list[dict], twin: list[Run]) -> list[str]:
    """Claim d (keeps the lane) by the leaderboard's own rule, pooled over the
    scenarios, for the agents on their own path, on the other, and the twin's."""
    scenarios = {r["cell"]["scenario"] for r in rows}
    lines = ["", "| claim | own path | other path | twin's agents |", "|---|---|---|---|"]
    for algo in sorted({r["cell"]["algo"] for r in rows}):
        samples: list[list[Run]] = [
            [r["runs"][k] for r in rows if r["cell"]["algo"] == algo] for k in (0, 1)
        ]
        samples.append([run for run in twin if run.algo == algo and run.scenario in scenarios])
        verdicts = [keeps_the_lane(runs, algo) for runs in samples]
        cells = [f"{v.verdict} ({v.measured})" for v in verdicts]
        lines.append(f"| {verdicts[0].claim} | " + " | ".join(cells) + " |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("suite_dir", type=Path, help="RESULTS/SUITE, models on disk")
    parser.add_argument("--against", type=Path, help="RESULTS/TWIN: the other path's suite")
    parser.add_argument("--algo", help="only this algorithm's cells")
    parser.add_argument("--scenario", help="only this scenario's cells")
    parser.add_argument("--markdown", type=Path, help="also write the table here")
    args = parser.parse_args()
    one_thread_per_process()  # the compiled env step is parallel: one thread, as a worker
    rows = []
    cells = {p.parent: read_json(p)["cell"] for p in args.suite_dir.glob("*/record.json")}
    for cell_dir, cell in sorted(cells.items(), key=lambda item: item[1].get("seed", -1)):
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
    if args.against is not None:
        twin = twin_runs(args.against)
        lines += statistics_lines(rows, twin) + verdict_lines(rows, twin)
    text = "\n".join(lines)
    print(f"\n{rows[0]['cell']['path']} path's agents, driven on the {rows[0]['other_path']} path:")
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n")


if __name__ == "__main__":
    main()
