"""Two suites of the same cells on different paths, compared with the leaderboard's
statistics: ``lkbench compare``.

For each task (scenario x scheme x reward) and algorithm both suites have: the IQM
with its 95% stratified bootstrap interval of episodes to converge, of environment
steps to converge (both censored at the budget, as the leaderboard's), of evaluation
laps and of the evaluation's off-track share (claim d's input) on each path, whether
the intervals overlap, and the probability that a run of the first suite has the
larger value (0.5: neither path is ahead). Then each claim's verdict on each suite,
and whether they agree. The rule of docs/fast-path.md: a suite's fast-path numbers
may be reported once, on its tasks, the intervals overlap, the probabilities are near
0.5, and the verdicts agree.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from lkbench.bench.results import Run
from lkbench.core.errors import InputError
from lkbench.report.claims import evaluate_claims
from lkbench.report.driver_equivalence import (
    TOLERANCES_NOTE,
    DriverComparison,
    compare_drivers,
    drivers_markdown,
)
from lkbench.report.leaderboard import SuiteResults, load_suite_results
from lkbench.report.stats import probability_of_improvement, stratified_bootstrap_ci


def _off_track_percent(run: Run) -> float | None:
    """The evaluation's off-track share in percent (None in records without it), so
    that the tables' one decimal shows it."""
    share = run.evaluation.get("off_track_share")
    return None if share is None else 100.0 * share


#: The measures compared: name -> the value of a run. The off-track share is claim d's
#: input: without it d's verdicts could part while every compared measure agreed.
MEASURES: dict[str, Callable[[Run], float | None]] = {
    "episodes to converge": lambda r: float(r.episodes),
    "steps to converge": lambda r: float(r.steps),
    "evaluation laps": lambda r: r.evaluation["laps"],
    "evaluation off-track share (%)": _off_track_percent,
}


@dataclass(frozen=True)
class Comparison:
    """One measure of one algorithm on one task, on both suites."""

    task: str
    algo: str
    measure: str
    first: tuple[float, float, float]
    second: tuple[float, float, float]
    probability: float
    """P(a run of the first suite > a run of the second)."""

    @property
    def overlap(self) -> bool:
        return self.first[1] <= self.second[2] and self.second[1] <= self.first[2]

    @property
    def scenario(self) -> str:
        return self.task.split(" ", 1)[0]


def _groups(suite: SuiteResults) -> dict[tuple[str, str], list[Run]]:
    groups: dict[tuple[str, str], list[Run]] = defaultdict(list)
    for run in suite.runs:
        groups[(f"{run.scenario} {run.termination} {run.reward}", run.contestant)].append(run)
    return groups


def compare(first: SuiteResults, second: SuiteResults) -> list[Comparison]:
    """Every measure of every (task, algorithm) both suites have."""
    a, b = _groups(first), _groups(second)
    out = []
    for key in sorted(set(a) & set(b)):
        for measure, value in MEASURES.items():
            x = [v for v in map(value, a[key]) if v is not None]
            y = [v for v in map(value, b[key]) if v is not None]
            if not x or not y:
                continue
            ci_x, ci_y = stratified_bootstrap_ci([x]), stratified_bootstrap_ci([y])
            poi = probability_of_improvement([x], [y])
            out.append(Comparison(key[0], key[1], measure, ci_x, ci_y, poi))
    return out


def load_pair(results: Path, first: str, second: str) -> tuple[SuiteResults, SuiteResults]:
    """Two suites' results (InputError naming the one that is not there)."""
    for name in (first, second):
        if not (results / name / "suite.json").is_file():
            raise InputError(f"{results / name}: no suite results here")
    return load_suite_results(results / first), load_suite_results(results / second)


@dataclass(frozen=True)
class PairComparison:
    """Two suites compared once: every measure's intervals and probability, and each
    claim's verdict on both (their bootstraps are the costly part, so each page that
    shows or uses a pair reads this rather than computing them again)."""

    first: SuiteResults
    second: SuiteResults
    comparisons: list[Comparison]
    verdicts: list[tuple[str, str, str | None]]
    """(claim, verdict on the first, verdict on the second or None), the first's order."""
    drivers: list[DriverComparison]
    """The scripted drivers of both suites' reference cells, side by side."""


def compared(first: SuiteResults, second: SuiteResults) -> PairComparison:
    """``compare``, both suites' claims and their scripted drivers, computed once; a
    pair of the drivers alone (no learning agent) has no claims."""
    verdicts: list[tuple[str, str, str | None]] = []
    if first.runs and second.runs:
        theirs = {c.claim: c.verdict for c in evaluate_claims(second.runs)}
        verdicts = [(c.claim, c.verdict, theirs.get(c.claim)) for c in evaluate_claims(first.runs)]
    drivers = compare_drivers(first.references, second.references)
    return PairComparison(first, second, compare(first, second), verdicts, drivers)


def markdown(pair: PairComparison) -> str:
    """The comparison table, the claims' verdicts and the scripted drivers side by side
    (the first two only where the pair has learning agents)."""

    def iqm(v: tuple[float, float, float]) -> str:
        return f"{v[0]:.1f} [{v[1]:.1f}, {v[2]:.1f}]"

    first, second = pair.first.name, pair.second.name
    drivers = drivers_markdown(pair.drivers, first, second)
    if not pair.comparisons:
        return "\n".join(drivers)
    lines = [
        f"| task | algorithm | measure | {first} | {second} | intervals overlap "
        f"| P({first} > {second}) |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in pair.comparisons:
        lines.append(
            f"| {c.task} | {c.algo} | {c.measure} | {iqm(c.first)} | {iqm(c.second)} | "
            f"{'yes' if c.overlap else '**no**'} | {c.probability:.2f} |"
        )
    lines += ["", f"| claim | {first} | {second} | agree |", "|---|---|---|---|"]
    for claim, verdict, other in pair.verdicts:
        same = "yes" if other == verdict else "**no**"
        lines.append(f"| {claim} | {verdict} | {other or '-'} | {same} |")
    return "\n".join([*lines, "", *drivers]) if drivers else "\n".join(lines) + "\n"


#: Suites of the fast path and their twins on the reference path: the tuning-seed
#: comparisons docs/fast-path.md reports (``tune-path-fast[-X]`` / ``tune-path-reference[-X]``).
FAST_PREFIX, REFERENCE_PREFIX = "tune-path-fast", "tune-path-reference"


def equivalence_pairs(results: Path) -> list[tuple[str, str]]:
    """The (fast, reference) suite pairs of a results directory, both present."""
    return [
        (p.parent.name, p.parent.name.replace(FAST_PREFIX, REFERENCE_PREFIX, 1))
        for p in sorted(results.glob(f"{FAST_PREFIX}*/suite.json"))
        if (
            results / p.parent.name.replace(FAST_PREFIX, REFERENCE_PREFIX, 1) / "suite.json"
        ).is_file()
    ]


def tuning_pairs(results: Path) -> list[PairComparison]:
    """Every pair of tuning suites in a results directory, each loaded and compared
    once (the leaderboard's lists and equivalence.md all read these)."""
    return [compared(*load_pair(results, fast, ref)) for fast, ref in equivalence_pairs(results)]


def equivalence_comparisons(pairs: list[PairComparison]) -> list[Comparison]:
    """Every comparison of these pairs of tuning suites."""
    return [c for pair in pairs for c in pair.comparisons]


def equivalence_gaps(comparisons: list[Comparison]) -> list[Comparison]:
    """The measures whose fast-path interval misses the reference path's: what a
    fast-path suite's page must not pass off as the reference's."""
    return [c for c in comparisons if not c.overlap]


def suite_gaps(suite: SuiteResults, gaps: list[Comparison]) -> list[Comparison]:
    """The failed equivalences that concern a fast-path suite: those of its (scenario,
    algorithm) pairs; none for a suite of the reference path."""
    if suite.suite.get("path") != "fast":
        return []
    present = {(run.scenario, run.contestant) for run in suite.runs}
    return [g for g in gaps if (g.scenario, g.algo) in present]


@dataclass(frozen=True)
class Disagreement:
    """A claim whose verdict on tuning seeds differs between a pair's two paths."""

    fast: str
    reference: str
    claim: str
    fast_verdict: str
    reference_verdict: str
    scenarios: frozenset[str]
    """The tracks the pair ran on."""


def verdict_disagreements(pairs: list[PairComparison]) -> list[Disagreement]:
    """Every claim whose verdicts part on one of these pairs of tuning suites."""
    return [
        Disagreement(
            pair.first.name,
            pair.second.name,
            claim,
            verdict,
            other,
            frozenset(run.scenario for run in pair.first.runs),
        )
        for pair in pairs
        for claim, verdict, other in pair.verdicts
        if other is not None and other != verdict
    ]


def reported_on_fast_path(suite: SuiteResults) -> bool:
    """A suite whose numbers the fast path made and that is not a comparison's own
    fast-path half: what the equivalence rule's lists concern."""
    return suite.suite.get("path") == "fast" and not suite.name.startswith(FAST_PREFIX)


def suite_disagreements(
    suite: SuiteResults, claims: list[str], disagreements: list[Disagreement]
) -> list[Disagreement]:
    """The disagreements that concern a fast-path suite: of its claims (by name), on
    pairs that ran on its tracks; none for a suite of the reference path, or for a
    comparison's own fast-path half."""
    if not reported_on_fast_path(suite):
        return []
    tracks = {run.scenario for run in suite.runs}
    return [d for d in disagreements if d.claim in claims and d.scenarios & tracks]


def disagreements_markdown(disagreements: list[Disagreement]) -> list[str]:
    """A suite page's section of its claims whose verdicts part (nothing when none)."""
    if not disagreements:
        return []
    items = [f"- {disagreement_text(d)}" for d in disagreements]
    return ["## Verdicts not shown equivalent", "", DISAGREEMENTS_NOTE, "", *items, ""]


def disagreement_text(d: Disagreement) -> str:
    """One claim whose verdicts part, in a line."""
    return (
        f"{d.claim}: {d.fast_verdict} on the fast path, {d.reference_verdict} on the "
        f"reference path ({d.fast} against {d.reference}, {', '.join(sorted(d.scenarios))})"
    )


#: What a suite page says above its list of claims whose verdicts part.
DISAGREEMENTS_NOTE = (
    "This suite ran on the fast path. On tuning seeds these claims' verdicts differ "
    "between the two paths (leaderboards/equivalence.md), so this page's verdicts of "
    "them are the fast path's, not shown to be the reference path's; docs/fast-path.md "
    "says what is known of why."
)


def suite_uncompared(suite: SuiteResults, comparisons: list[Comparison]) -> list[tuple[str, str]]:
    """A fast-path suite's (scenario, algorithm) pairs that no pair of tuning suites
    compares yet: numbers the rule has not covered. None for a suite of the reference
    path, or for a comparison's own fast-path half."""
    if not reported_on_fast_path(suite):
        return []
    compared = {(c.scenario, c.algo) for c in comparisons}
    return sorted({(run.scenario, run.contestant) for run in suite.runs} - compared)


#: What a suite page says above its list of failed equivalences.
GAPS_NOTE = (
    "This suite ran on the fast path. On tuning seeds these measures' intervals missed "
    "the reference path's (leaderboards/equivalence.md), so under the same names they "
    "describe the fast path's task only; docs/fast-path.md says why they differ."
)


def gap_text(gap: Comparison) -> str:
    """One failed equivalence in a line."""

    def iqm(v: tuple[float, float, float]) -> str:
        return f"{v[0]:,.1f} [{v[1]:,.1f}, {v[2]:,.1f}]"

    return (
        f"{gap.algo} on {gap.scenario}, {gap.measure}: fast path {iqm(gap.first)}, "
        f"reference path {iqm(gap.second)}, P(fast > reference) {gap.probability:.2f}"
    )


def gaps_markdown(gaps: list[Comparison]) -> list[str]:
    """A suite page's section of its failed equivalences (nothing when there are none)."""
    if not gaps:
        return []
    heading = "## Not shown equivalent to the reference path"
    return [heading, "", GAPS_NOTE, "", *[f"- {gap_text(g)}" for g in gaps], ""]


#: What a suite page says above its list of pairs without a comparison.
UNCOMPARED_NOTE = (
    "This suite ran on the fast path, and no pair of tuning suites "
    "(leaderboards/equivalence.md) compares these algorithms on these tracks with the "
    "reference path yet: their numbers here are the fast path's, not yet shown to be "
    "the reference path's (docs/fast-path.md, the tuning-seed comparison)."
)


def uncompared_text(pair: tuple[str, str]) -> str:
    """One (scenario, algorithm) pair without a comparison, in a line."""
    scenario, algo = pair
    return f"{algo} on {scenario}"


def uncompared_markdown(pairs: list[tuple[str, str]]) -> list[str]:
    """A suite page's section of its pairs without a comparison (nothing when none)."""
    if not pairs:
        return []
    items = [f"- {uncompared_text(pair)}" for pair in pairs]
    return ["## Not compared with the reference path", "", UNCOMPARED_NOTE, "", *items, ""]


def equivalence_page(pairs: list[PairComparison]) -> str | None:
    """``equivalence.md``: every pair's comparison (None when there is no pair)."""
    if not pairs:
        return None
    lines = [
        "# lkbench: the fast path against the reference path",
        "",
        "Generated by `lkbench leaderboard` from the committed records of each pair of "
        "tuning suites that run the same cells on the two paths (tuning seeds; a pair "
        "without learning agents runs the scripted drivers only). The rule "
        "(docs/fast-path.md): a suite's fast-path numbers may be reported on tasks where "
        "the intervals overlap, the probabilities are near 0.5 and the claims' verdicts "
        "agree; where they do not, docs/fast-path.md says why. " + TOLERANCES_NOTE,
        "",
    ]
    for pair in pairs:
        coverage = f"{len(pair.first.runs)} and {len(pair.second.runs)} cells"
        if not pair.first.runs and not pair.second.runs:
            references = (len(pair.first.references), len(pair.second.references))
            coverage = "the scripted drivers only: {} and {} reference cells".format(*references)
        heading = f"## {pair.first.name} against {pair.second.name} ({coverage})"
        lines += [heading, "", markdown(pair)]
    return "\n".join(lines)
