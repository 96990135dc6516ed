"""What a person watching ``lkbench bench`` sees: a live panel on a terminal, one line
per event in a log file, and the summary table at the end."""

from __future__ import annotations

import time
from typing import Any

from rich.console import Console, Group
from rich.live import Live
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from lkbench.bench.runner import BenchState, progress_of


def _clock(seconds: float) -> str:
    whole = round(seconds)
    hours, rest = divmod(whole, 3600)
    return f"{hours}:{rest // 60:02d}:{rest % 60:02d}" if hours else f"{rest // 60}:{rest % 60:02d}"


def headline(state: BenchState) -> str:
    return (
        f"cells: {len(state.done) + state.skipped} done ({state.skipped} from before), "
        f"{len(state.running)} running, {len(state.failed)} failed, {len(state.queue)} left"
        f"  |  ETA {_clock(state.eta_seconds())}"
    )


def panel(state: BenchState) -> Group:
    table = Table(show_header=True, header_style="bold", box=None, pad_edge=False)
    for column in ("running cell", "episode", "best laps", "steps", "elapsed"):
        table.add_column(column)
    now = time.monotonic()
    for cs in state.running:
        p = progress_of(cs)
        steps = f"{p['step']:,}/{p['steps']:,}" if p else "starting"
        table.add_row(
            escape(cs.cell.label),
            str(p.get("episode", "-")),
            str(p.get("best_laps", "-")),
            steps,
            _clock(now - (cs.started or now)),
        )
    notes = [Text(n, style="yellow") for n in state.notes[-5:]]
    return Group(Text(headline(state), style="bold"), table, *notes)


class BenchDisplay:
    """Live panel on a terminal; otherwise a line for each finished or failed cell."""

    def __init__(self, console: Console) -> None:
        self.console = console
        self.live = Live(console=console, refresh_per_second=4, transient=True)
        self._reported = 0
        self._notes = 0

    def __enter__(self) -> BenchDisplay:
        if self.console.is_terminal:
            self.live.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.console.is_terminal:
            self.live.__exit__(*exc)

    def __call__(self, state: BenchState) -> None:
        if self.console.is_terminal:
            self.live.update(panel(state))
            return
        finished = state.done + state.failed
        for cs in finished[self._reported :]:
            outcome = "failed" if cs in state.failed else "done"
            self.console.print(
                f"{outcome}: {escape(cs.cell.label)} in {_clock(cs.duration or 0)}  |  "
                f"{headline(state)}",
                soft_wrap=True,
            )
        self._reported = len(finished)
        for note in state.notes[self._notes :]:
            self.console.print(note, soft_wrap=True)
        self._notes = len(state.notes)


def summary_table(rows: list[dict[str, Any]], title: str) -> Table:
    table = Table(title=title)
    for column in (
        "scenario", "algorithm", "termination", "reward", "converged", "median episodes",
        "eval laps", "mean |trackPos|",
    ):  # fmt: skip
        table.add_column(column)
    for r in rows:
        table.add_row(
            r["scenario"],
            escape(r["algo"]),
            r["termination"],
            r["reward"],
            r["converged"],
            "-" if r["median_episodes"] is None else f"{r['median_episodes']:g}",
            f"{r['eval_laps']:.1f}",
            f"{r['mean_abs_track_pos']:.3f}",
        )
    return table


def summary_markdown(rows: list[dict[str, Any]]) -> str:
    """The same table in Markdown (``--markdown``: the tables of the README and docs)."""
    lines = [
        "| scenario | algorithm | termination | reward | converged | median episodes | eval laps "
        "| mean \\|trackPos\\| |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        median = "-" if r["median_episodes"] is None else f"{r['median_episodes']:g}"
        lines.append(
            f"| {r['scenario']} | {r['algo']} | {r['termination']} | {r['reward']} | "
            f"{r['converged']} | {median} | {r['eval_laps']:.1f} | {r['mean_abs_track_pos']:.3f} |"
        )
    return "\n".join(lines)
