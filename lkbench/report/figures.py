"""The leaderboard's figures (matplotlib, Agg), the paper's redrawn:

- ``paths.png`` (its Fig. 2): the path through the tightest curve of a tiled agent
  and of DDAC in evaluation, coloured by the steering command;
- ``convergence.png`` (its Fig. 3): episodes to converge per termination scheme, IQM
  with 95% intervals, hatched where some seeds never converged (censored);
- ``learning.png``: laps per training episode, IQM over seeds with a 95% band, per
  scenario and algorithm (scheme ``none``);
- ``efficiency.png`` (protocol 2): the learning curves' evaluation laps (fixed
  protocol, scheme ``none``) against environment steps, IQM over seeds with a 95%
  band, a panel per scenario x reward (rows) and training scheme (columns);
- ``generalization.png`` (suites with held-out tracks): the held-out score against
  the number of training tracks, IQM with a 95% interval per agent.

Which runs are drawn is a rule, not a choice: for the paths, the lowest seed under
scheme ``none`` whose evaluation completed a lap (tiled: the first of dqn, dqn-noreplay,
qlearn that has one).
"""

from __future__ import annotations

import io
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from lkbench.bench.cells import CELL, eval_dir, run_dir
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_atomic
from lkbench.report.leaderboard import Run, contestant
from lkbench.report.stats import stratified_bootstrap_ci
from lkbench.run.rundir import read_rows
from lkbench.scenario.tracks import compiled_track
from lkbench.scenario.tracksets import is_track_set

SCHEMES = ("none", "stuck", "out-of-track", "out-of-track+stuck")
#: Arc length (m) shown either side of the tightest curve's apex in paths.png.
PATH_WINDOW_M = 45.0
#: Bootstrap resamples per point of the learning curves' bands.
CURVE_REPS = 1000
#: PNG metadata left out, so that the same data give the same bytes.
PNG_METADATA = {"Software": None}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _whole_numbers() -> Any:
    """A tick locator for episode axes (matplotlib loads with the first figure)."""
    from matplotlib.ticker import MaxNLocator

    return MaxNLocator(integer=True)


def _save(plt, fig, out: Path) -> Path:
    """PNG bytes without metadata that varies, written atomically."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata=PNG_METADATA)
    plt.close(fig)
    write_atomic(out, buffer.getvalue())
    return out


def _read_csv(path: Path) -> list[dict[str, str]]:
    return read_rows(path)


def _path_run(runs: list[Run], algos: tuple[str, ...], scenario: str) -> Run | None:
    for algo in algos:
        candidates = [
            r
            for r in runs
            if r.algo == algo
            and r.scenario == scenario
            and r.termination == "none"
            and (r.evaluation["laps"] or 0) >= 1
        ]
        if candidates:
            return min(candidates, key=lambda r: (r.seed, r.reward))
    return None


def paths_figure(runs: list[Run], out: Path) -> Path | None:
    """Fig. 2: tiled agent and DDAC through the tightest curve, coloured by steer (not
    of a track set: its runs' evaluations drove one of many tracks)."""
    runs = [r for r in runs if not is_track_set(r.scenario)]
    scenarios = sorted({r.scenario for r in runs})
    pairs = [
        (s, _path_run(runs, ("dqn", "dqn-noreplay", "qlearn"), s), _path_run(runs, ("ddac",), s))
        for s in scenarios
    ]
    found = [(s, tiled, ddac) for s, tiled, ddac in pairs if tiled and ddac]
    if not found:
        return None
    scenario, tiled, ddac = found[0]
    track, _ = compiled_track(_scenario_of(tiled))
    apex = _tightest_curve_s(track)
    plt = _pyplot()
    fig, axes = plt.subplots(
        1, 2, figsize=(12, 5.5), dpi=100, sharex=True, sharey=True, layout="constrained"
    )
    extent = []
    for ax, run, title in ((axes[0], tiled, "tiled"), (axes[1], ddac, "DDAC")):
        rows = _read_csv(eval_dir(run.directory).trajectory)
        s = np.array([float(r["s"]) for r in rows])
        near = np.abs((s - apex + track.length / 2) % track.length - track.length / 2)
        keep = near < PATH_WINDOW_M
        if not keep.any():  # the car never got there: draw where it went
            keep = np.ones(len(rows), dtype=bool)
        points, box = _draw_path(plt, ax, track, rows, keep)
        ax.set_title(f"{title}: {run.algo}, seed {run.seed}, {run.reward}")
        extent.append(box)
    x0, x1 = min(e[0] for e in extent) - 12, max(e[1] for e in extent) + 12
    y0, y1 = min(e[2] for e in extent) - 12, max(e[3] for e in extent) + 12
    axes[0].set_xlim(x0, x1)
    axes[0].set_ylim(y0, y1)
    axes[0].set_ylabel("y (m)")
    fig.colorbar(points, ax=axes, label="steer (-1 full right, +1 full left)")
    fig.suptitle(f"{scenario}: evaluation path through the tightest curve (scheme none)")
    return _save(plt, fig, out)


def _draw_path(plt, ax, track, rows: list[dict[str, str]], keep: np.ndarray):
    """The road's edges and the kept trajectory rows, coloured by steer; returns the
    scatter (for a colour bar) and the path's bounding box."""
    for edge in (track.left_edge, track.right_edge):
        ax.plot(edge[:, 0], edge[:, 1], color="0.35", lw=1.2)
    x = np.array([float(r["x"]) for r in rows])[keep]
    y = np.array([float(r["y"]) for r in rows])[keep]
    steer = np.array([float(r["steer"]) for r in rows])[keep]
    points = ax.scatter(
        x, y, c=steer, cmap="coolwarm", norm=plt.Normalize(-1.0, 1.0), s=14, zorder=3
    )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    return points, (x.min(), x.max(), y.min(), y.max())


def trajectory_figure(trajectory: Path, scenario: str, title: str, out: Path) -> Path:
    """A whole evaluation episode (its trajectory file) on the track, coloured by steer."""
    track, _ = compiled_track(scenario)
    rows = _read_csv(trajectory)
    if not rows:
        raise InputError(f"{trajectory}: no trajectory rows to draw")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 7), dpi=100, layout="constrained")
    points, _ = _draw_path(plt, ax, track, rows, np.ones(len(rows), dtype=bool))
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    fig.colorbar(points, ax=ax, label="steer (-1 full right, +1 full left)")
    return _save(plt, fig, out)


def _tightest_curve_s(track) -> float:
    """Arc length of the curve that stays tightest over the next 15 m (a lone kink
    where two lanes meet is not a curve)."""
    n = max(1, int(15.0 / (track.length / len(track))))
    kappa = np.abs(track.curvature)
    windows = np.lib.stride_tricks.sliding_window_view(np.concatenate((kappa, kappa)), n)
    start = int(np.argmax(windows[: len(track)].min(axis=1)))
    return float(track.s[(start + n // 2) % len(track)])


def _scenario_of(run: Run) -> str:
    return read_json(run.directory / CELL)["scenario"]


def convergence_figure(rows: list[dict[str, Any]], out: Path) -> Path | None:
    """Fig. 3: episodes to converge per scheme and algorithm, IQM with 95% CI."""
    rows = [r for r in rows if r["seeds"]]
    if not rows:
        return None
    scenarios = sorted({(r["scenario"], r["reward"]) for r in rows})
    algos = sorted({(r["algorithm"], r["overrides"]) for r in rows}, key=lambda a: contestant(*a))
    plt = _pyplot()
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(
        len(scenarios), 1, figsize=(11, 4.2 * len(scenarios)), dpi=100, squeeze=False
    )
    schemes = [s for s in SCHEMES if any(r["termination"] == s for r in rows)]
    width = 0.8 / len(schemes)
    colors = plt.get_cmap("viridis")(np.linspace(0.1, 0.9, len(schemes)))
    # Proxy patches: a bar's own patch would carry its hatch into the legend.
    legend = [
        Patch(facecolor=colors[k], edgecolor="black", lw=0.5, label=scheme)
        for k, scheme in enumerate(schemes)
    ] + [Patch(facecolor="white", edgecolor="black", hatch="//", label="some seeds censored")]
    for ax, (scenario, reward) in zip(axes[:, 0], scenarios, strict=True):
        for k, scheme in enumerate(schemes):
            for i, algo in enumerate(algos):
                row = next(
                    (
                        r
                        for r in rows
                        if (
                            r["scenario"],
                            r["reward"],
                            (r["algorithm"], r["overrides"]),
                            r["termination"],
                        )
                        == (scenario, reward, algo, scheme)
                    ),
                    None,
                )
                if row is None:
                    continue
                x = i + (k - (len(schemes) - 1) / 2) * width
                err = [[row["episodes_iqm"] - row["episodes_ci_low"]],
                       [row["episodes_ci_high"] - row["episodes_iqm"]]]  # fmt: skip
                ax.bar(
                    x, row["episodes_iqm"], width, color=colors[k], yerr=err, capsize=3,
                    hatch="//" if row["censored"] else None, edgecolor="black", lw=0.5,
                )  # fmt: skip
        # An algorithm's hyperparameter overrides go on a second line: on one line
        # "dqn-noreplay [exploration_fraction=0.15]" runs into its neighbours' labels.
        ax.set_xticks(range(len(algos)), [contestant(*a, separator="\n") for a in algos])
        ax.set_ylabel("episodes to converge (IQM, 95% CI)")
        ax.set_title(f"{scenario}, reward {reward}  (hatched: some seeds censored at budget)")
        ax.legend(handles=legend, title="termination", fontsize=8)
    fig.tight_layout()
    return _save(plt, fig, out)


#: A learning panel's episode axis is logarithmic when its longest curve is this many
#: times its shortest.
LOG_AXIS_RATIO = 10


def curve_length(runs_of: list[tuple[np.ndarray, bool]]) -> tuple[int, bool]:
    """Episodes a learning curve covers, and whether a stopped seed cut it short.

    ``runs_of``: each seed's laps per episode and whether it stopped at its learned
    episode. The curve runs to the median seed's length; but a seed that stopped has no
    later episodes, and beyond its stop the others' IQM would describe only the seeds
    still learning (the slower ones), so the curve ends with the first stop."""
    length = sorted(len(c) for c, _ in runs_of)[len(runs_of) // 2]
    stops = [len(c) for c, stopped in runs_of if stopped]
    if stops and min(stops) < length:
        return min(stops), True
    return length, False


def share_learned(converged_episodes: list[int | None], horizon: int) -> np.ndarray:
    """Share of seeds that had learned by each training episode 1..horizon.

    ``converged_episodes``: each seed's episode of convergence, None for a seed that
    never converged (censored: it counts in the denominator and never rises). Unlike
    the laps curve this needs no episodes after a seed's stop, so it covers a suite
    that stops cells at their learned episode to the end."""
    episodes = np.arange(1, horizon + 1)
    learned = [e for e in converged_episodes if e is not None]
    counts = np.array([sum(e <= k for e in learned) for k in episodes], dtype=float)
    return counts / len(converged_episodes)


def learning_figure(runs: list[Run], out: Path) -> Path | None:
    """Scheme none: laps per training episode, IQM over seeds with a 95% band (left),
    and the share of seeds that had learned by each episode (right)."""
    curves: dict[tuple[str, str], dict[str, list[tuple[np.ndarray, bool]]]] = defaultdict(
        lambda: defaultdict(list)
    )
    learned_at: dict[tuple[str, str], dict[str, list[int | None]]] = defaultdict(
        lambda: defaultdict(list)
    )
    for run in runs:
        if run.termination != "none":
            continue
        rows = _read_csv(run_dir(run.directory).episodes)
        panel = (run.scenario, run.reward)
        curves[panel][run.contestant].append(
            (np.array([float(r["laps"]) for r in rows]), run.stopped_when_learned)
        )
        learned_at[panel][run.contestant].append(run.episodes if run.converged else None)
    if not curves:
        return None
    plt = _pyplot()
    panels = sorted(curves)
    fig, axes = plt.subplots(
        len(panels),
        2,
        figsize=(15, 3.8 * len(panels)),
        dpi=100,
        squeeze=False,
        gridspec_kw={"width_ratios": [2, 1]},
    )
    for row, panel in zip(axes, panels, strict=True):
        longest = max(len(c) for runs_of in curves[panel].values() for c, _ in runs_of)
        _share_learned_panel(row[1], learned_at[panel], longest)
        ax = row[0]
        ends = []
        cut = False
        for algo, runs_of in sorted(curves[panel].items()):
            seeds = [c for c, _ in runs_of]
            length, stopped = curve_length(runs_of)
            cut = cut or stopped
            xs, mid, low, high = [], [], [], []
            for k in range(length):  # while at least half of the seeds ran episode k
                values = [c[k] for c in seeds if len(c) > k]
                if 2 * len(values) < len(seeds):
                    break
                point, lo, hi = stratified_bootstrap_ci([values], reps=CURVE_REPS)
                xs.append(k + 1)
                mid.append(point)
                low.append(lo)
                high.append(hi)
            if xs:
                plural = "s" if len(seeds) != 1 else ""
                (line,) = ax.plot(xs, mid, label=f"{algo} ({len(seeds)} seed{plural})")
                ax.fill_between(xs, low, high, color=line.get_color(), alpha=0.2)
                ends.append(xs[-1])
        # Runs that end their episodes early (a spin-out trap: thousands of episodes)
        # would squeeze every other curve into the left edge: a log axis keeps both.
        log = bool(ends) and max(ends) > LOG_AXIS_RATIO * min(ends)
        if log:
            ax.set_xscale("log")
        else:  # episodes are whole: no 2.5 on a short run's axis
            ax.xaxis.set_major_locator(_whole_numbers())
        ax.set_xlabel("training episode" + (" (log scale)" if log else ""))
        ax.set_ylabel("laps in the episode (IQM)")
        ax.set_title(
            f"{panel[0]}, reward {panel[1]}, scheme none"
            + ("\n(a curve ends where its first seed stopped, having learned)" if cut else "")
        )
        ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(plt, fig, out)


def efficiency_figure(runs: list[Run], out: Path) -> Path | None:
    """Evaluation laps at each curve point against environment steps (the point's
    nominal step, ``k / points`` of the budget), IQM over seeds with a 95% band."""
    curves: dict[tuple[str, str], dict[str, dict[str, list[Run]]]] = defaultdict(
        lambda: defaultdict(lambda: defaultdict(list))
    )
    for run in runs:
        if run.curve:
            curves[(run.scenario, run.reward)][run.termination][run.contestant].append(run)
    if not curves:
        return None
    plt = _pyplot()
    panels = sorted(curves)
    schemes = [s for s in SCHEMES if any(s in curves[p] for p in panels)]
    fig, axes = plt.subplots(
        len(panels),
        len(schemes),
        figsize=(4.2 * len(schemes) + 1, 3.6 * len(panels)),
        dpi=100,
        squeeze=False,
        sharey=True,
    )
    for row, panel in zip(axes, panels, strict=True):
        for ax, scheme in zip(row, schemes, strict=True):
            for name, group in sorted(curves[panel].get(scheme, {}).items()):
                points = min(len(r.curve) for r in group)
                xs, mid, low, high = [], [], [], []
                for k in range(points):
                    values = [float(r.curve[k]["laps"]) for r in group]
                    point, lo, hi = stratified_bootstrap_ci([values], reps=CURVE_REPS)
                    first = group[0]
                    xs.append(first.budget * first.curve[k]["point"] / first.curve_points)
                    mid.append(point)
                    low.append(lo)
                    high.append(hi)
                (line,) = ax.plot(xs, mid, marker="o", ms=3, label=f"{name} ({len(group)})")
                ax.fill_between(xs, low, high, color=line.get_color(), alpha=0.2)
            ax.set_title(f"{panel[0]}, {panel[1]}, trained: {scheme}", fontsize=9)
            ax.set_xlabel("environment steps")
            ax.legend(fontsize=7)
        row[0].set_ylabel("evaluation laps (IQM)")
    fig.tight_layout()
    return _save(plt, fig, out)


#: Dash patterns of the share-learned panel's algorithms, in legend order.
SHARE_LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)))


def _share_learned_panel(
    ax: Any, learned_at: dict[str, list[int | None]], episodes_run: int
) -> None:
    """Step curves of :func:`share_learned` per algorithm, to the last seed's learned
    episode (to the longest run's end when no seed learned: a flat line, not a dot)."""
    learned = [e for seeds in learned_at.values() for e in seeds if e is not None]
    horizon = max(learned) if learned else episodes_run
    # Algorithms that learned on the same episodes draw the same steps: each its own
    # dash pattern and a thinner line than the last, so that one never hides another.
    for k, (algo, seeds) in enumerate(sorted(learned_at.items())):
        share = share_learned(seeds, horizon)
        ax.step(
            np.arange(1, horizon + 1), 100 * share, where="post", label=algo,
            linestyle=SHARE_LINESTYLES[k % len(SHARE_LINESTYLES)], lw=max(3.0 - 0.5 * k, 1.0),
        )  # fmt: skip
    ax.set_ylim(-3, 103)
    ax.xaxis.set_major_locator(_whole_numbers())
    ax.set_xlabel("training episode")
    ax.set_ylabel("seeds that had learned (%)")
    ax.set_title("seeds that had reached the suite's learned laps")
    ax.legend(fontsize=7)


def generalization_figure(rows: list[dict[str, Any]], out: Path) -> Path | None:
    """Held-out score against the number of training tracks (log axis), an IQM line
    with its interval per agent and scheme, the scripted driver as a dashed line."""
    trained = [r for r in rows if r["training_tracks"]]
    if not trained:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=100)
    lines: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in trained:
        lines[(r["agent"], r["termination"])].append(r)
    for (agent, termination), points in sorted(lines.items()):
        xs = [p["training_tracks"] for p in points]
        mid = np.array([p["test"][0] for p in points])
        low = np.array([p["test"][1] for p in points])
        high = np.array([p["test"][2] for p in points])
        label = agent if len(lines) == len({a for a, _ in lines}) else f"{agent}, {termination}"
        ax.errorbar(xs, mid, yerr=[mid - low, high - mid], marker="o", capsize=3, label=label)
    for r in rows:
        if not r["training_tracks"]:
            ax.axhline(r["test"][0], color="grey", linestyle="--", label=r["agent"])
    ax.set_xscale("log")
    ax.set_xlabel("training tracks")
    ax.set_ylabel("score on held-out tracks (IQM)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(plt, fig, out)
