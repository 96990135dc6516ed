"""The scripted drivers of a pair of suites on the two paths: each reference cell's
evaluation (scheme none, the fixed seeds, the same episode cap) set beside its twin's,
within stated tolerances.

Issue 26 asks that the centerline driver's trajectory agree on both paths for every
bundled scenario. Per step, the tests check it (``tests/fast/``: without opponents
every SCR state is equal, bit for bit); this is the same question asked of the
committed records, as the leaderboard's other numbers are. The tolerances are a
driver's, fixed before any comparison: a lap (one brake for an opponent near the line
moves a lap across the episode's cap), 5% of the reference path's last lap time, 0.05
of the half-width in mean ``|trackPos|``, one point of off-track share. With opponents
on SUMO's tracks the traffic models differ by design (docs/fast-path.md,
"Equivalence"), so those rows are expected outside them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Tolerance:
    """How far one evaluation mean may differ between the two paths."""

    key: str
    """The evaluation's mean (``eval.mean``) compared."""
    label: str
    bound: float
    relative: bool = False
    """The bound is a share of the reference path's value."""
    scale: float = 1.0
    """Shown multiplied by this (a share in percent)."""

    def agrees(self, fast: float | None, reference: float | None) -> bool:
        if fast is None or reference is None:
            return fast is None and reference is None  # neither drove a lap
        bound = self.bound * abs(reference) if self.relative else self.bound
        return abs(fast - reference) <= bound

    def text(self, fast: float | None, reference: float | None) -> str:
        def shown(v: float | None) -> str:
            return "-" if v is None else f"{self.scale * v:.3f}"

        return f"{shown(fast)} / {shown(reference)}"


#: The measures compared and their tolerances (the module docstring says why these).
TOLERANCES = (
    Tolerance("laps", "laps", 1.0),
    Tolerance("last_lap_time_s", "last lap (s)", 0.05, relative=True),
    Tolerance("mean_abs_track_pos", "mean abs(trackPos)", 0.05),
    Tolerance("off_track_share", "off track (%)", 0.01, scale=100.0),
)


@dataclass(frozen=True)
class DriverComparison:
    """One scripted driver on one scenario (or track set), on both paths."""

    scenario: str
    driver: str
    fast: dict[str, Any]
    reference: dict[str, Any]
    """The two reference cells' ``eval`` (``mean`` and ``per_episode``)."""

    @property
    def equal(self) -> bool:
        """Every episode's every number the same on both paths."""
        return self.fast["per_episode"] == self.reference["per_episode"]

    def means(self, key: str) -> tuple[float | None, float | None]:
        """One evaluation mean on each path (None where no episode measured it)."""
        return self.fast["mean"].get(key), self.reference["mean"].get(key)

    @property
    def within(self) -> bool:
        return all(t.agrees(*self.means(t.key)) for t in TOLERANCES)


def _by_cell(records: list[dict[str, Any]]) -> dict[tuple[str, str], dict[str, Any]]:
    return {(r["cell"]["scenario"], r["cell"]["driver"]): r["eval"] for r in records}


def compare_drivers(
    fast: list[dict[str, Any]], reference: list[dict[str, Any]]
) -> list[DriverComparison]:
    """The drivers both suites' reference records have, in the first suite's order."""
    theirs = _by_cell(reference)
    return [
        DriverComparison(scenario, driver, ours, theirs[(scenario, driver)])
        for (scenario, driver), ours in _by_cell(fast).items()
        if (scenario, driver) in theirs
    ]


def drivers_markdown(rows: list[DriverComparison], first: str, second: str) -> list[str]:
    """A pair's table of its scripted drivers (nothing when it has none)."""
    if not rows:
        return []
    head = " | ".join(t.label for t in TOLERANCES)
    lines = [
        f"The scripted drivers' evaluation means, {first} / {second}:",
        "",
        f"| scenario | driver | {head} | equal to the bit | within tolerances |",
        "|---|---|" + "---|" * len(TOLERANCES) + "---|---|",
    ]
    for row in rows:
        cells = " | ".join(t.text(*row.means(t.key)) for t in TOLERANCES)
        lines.append(
            f"| {row.scenario} | {row.driver} | {cells} | {'yes' if row.equal else 'no'} | "
            f"{'yes' if row.within else '**no**'} |"
        )
    return [*lines, ""]


#: What equivalence.md says above the pairs (the tolerances, in a sentence).
TOLERANCES_NOTE = (
    "Each pair's scripted drivers (its reference cells: scheme none, the fixed "
    "evaluation seeds) are within tolerances when their evaluation means differ by at "
    "most a lap, 5% of the reference path's last lap time, 0.05 in mean abs(trackPos) "
    "and one point of off-track share; without opponents the two paths are equal to "
    "the bit, and with opponents on SUMO's tracks the traffic models differ by design "
    '(docs/fast-path.md, "Equivalence").'
)
