"""The paper's claims (shared/SCR.md), measured on a suite's runs, with computed verdicts.

Every comparison is a difference of interquartile means with a 95% stratified
bootstrap interval (strata: scenario x scheme x reward, or as each claim says), plus
the probability of improvement where two methods are compared. Before runs of
different tasks are pooled into one IQM, each run's value is divided by its task's
scale (:func:`normalized`: the mean over both sides' runs of that task), so a task
whose numbers are large (episodes under scheme ``none``) does not decide the
trimming alone; differences are then in units of a task's typical value. Every
comparison is shown pooled over the suite's schemes and, when it has several, per
scheme (``b1 [none]``). Claims on the evaluation use only cells that trained their
whole budget (a suite with ``stop_when_learned`` gives them no verdict), and claim c
is measured in episodes (the paper's unit) and in environment steps. The verdict
rules are fixed here and in docs/leaderboards.md, never typed by hand:

- a "better" claim is **supported** when the interval of the difference excludes 0
  in the claimed direction, **contradicted** when it excludes 0 the other way, and
  **inconclusive** otherwise, and whenever either side of a comparison has fewer than 5
  runs (a bootstrap over 2 or 3 runs says little: the suites report 5 seeds);
- "about the same" (DDAC vs tiled on straights) is **supported** when the whole
  interval lies within +-25% of the tiled methods' IQM, **contradicted** when the
  whole interval lies outside that band, **inconclusive** otherwise;
- an ordering (the termination schemes) is **supported** when every adjacent pair is
  supported, **contradicted** when any pair is contradicted;
- "keeps the lane" is **supported** when the evaluation's off-track share has its
  interval below 5% and its laps above 1 (a car that stands still keeps no lane),
  **contradicted** when the off-track interval lies above 5% or the laps below 1.

Smoothness is compared over runs that drive: cells whose evaluation completed at
least one lap (a car standing still never moves its wheel).
"""

from __future__ import annotations

import dataclasses
import itertools
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass

from lkbench.report.leaderboard import Run
from lkbench.report.stats import difference_ci, probability_of_improvement, stratified_bootstrap_ci

SUPPORTED, CONTRADICTED, INCONCLUSIVE = "supported", "contradicted", "inconclusive"
TILED = ("qlearn", "dqn", "dqn-noreplay")
SCHEME_ORDER = ("none", "stuck", "out-of-track", "out-of-track+stuck")
EQUIVALENCE_MARGIN = 0.25
OFF_TRACK_LIMIT = 0.05
MIN_RUNS = 5


@dataclass(frozen=True)
class ClaimResult:
    claim: str
    statement: str
    measured: str
    verdict: str


Stratum = Callable[[Run], tuple]


def _by_stratum(runs: list[Run], value: Callable[[Run], float | None], stratum: Stratum):
    groups: dict[tuple, list[float]] = defaultdict(list)
    for run in runs:
        v = value(run)
        if v is not None:
            groups[stratum(run)].append(v)
    return groups


def _paired_strata(x: list[Run], y: list[Run], value, stratum: Stratum):
    """Per-stratum values of both sides, on the strata both sides have."""
    gx, gy = _by_stratum(x, value, stratum), _by_stratum(y, value, stratum)
    common = sorted(set(gx) & set(gy))
    return [gx[k] for k in common], [gy[k] for k in common]


def _task(run: Run) -> tuple:
    return (run.scenario, run.termination, run.reward)


def normalized(
    x_tasks: list[list[float]], y_tasks: list[list[float]]
) -> tuple[list[list[float]], list[list[float]]]:
    """Both sides' values divided, task by task, by the task's scale: the mean of |value|
    over both sides' runs of the task (1 where that is 0). Within a task the order of
    the runs is unchanged; across tasks every task has a typical value of 1."""
    scales = []
    for x, y in zip(x_tasks, y_tasks, strict=True):
        values = [abs(v) for v in (*x, *y)]
        mean = sum(values) / len(values) if values else 0.0
        scales.append(mean if mean > 0 else 1.0)
    return (
        [[v / k for v in x] for x, k in zip(x_tasks, scales, strict=True)],
        [[v / k for v in y] for y, k in zip(y_tasks, scales, strict=True)],
    )


def _better(x_tasks, y_tasks, higher_is_claimed: bool) -> tuple[str, str]:
    """Verdict and text for "x - y is positive" (or negative when not higher), on
    task-normalized values when there are several tasks."""
    if sum(map(len, x_tasks)) < MIN_RUNS or sum(map(len, y_tasks)) < MIN_RUNS:
        return INCONCLUSIVE, "too few runs"
    poi = probability_of_improvement(x_tasks, y_tasks)
    what = "difference"
    if len(x_tasks) > 1:
        x_tasks, y_tasks = normalized(x_tasks, y_tasks)
        what = f"normalized difference over {len(x_tasks)} tasks"
    point, low, high = difference_ci(x_tasks, y_tasks)
    text = f"{what} {point:+.3g} [95% CI {low:+.3g}, {high:+.3g}], P(x > y) = {poi:.2f}"
    if (low > 0) if higher_is_claimed else (high < 0):
        return SUPPORTED, text
    if (high < 0) if higher_is_claimed else (low > 0):
        return CONTRADICTED, text
    return INCONCLUSIVE, text


def _drives(run: Run) -> bool:
    return (run.evaluation["laps"] or 0) >= 1


def _compare(
    runs: list[Run],
    x_algos: tuple[str, ...],
    y_algos: tuple[str, ...],
    value: Callable[[Run], float | None],
    drives_only: bool = False,
):
    """Per-task values of the x and the y algorithms, on the tasks both have."""

    def pick(algos: tuple[str, ...]) -> list[Run]:
        return [r for r in runs if r.algo in algos and (_drives(r) or not drives_only)]

    return _paired_strata(pick(x_algos), pick(y_algos), value, _task)


@dataclass(frozen=True)
class BetterClaim:
    """A claim that the x algorithms beat the y algorithms on a measure: x - y > 0."""

    claim: str
    statement: str
    measure: str
    x_algos: tuple[str, ...]
    y_algos: tuple[str, ...]
    value: Callable[[Run], float | None]
    drives_only: bool = False

    def evaluate(self, runs: list[Run]) -> ClaimResult:
        x, y = _compare(runs, self.x_algos, self.y_algos, self.value, self.drives_only)
        verdict, text = _better(x, y, higher_is_claimed=True)
        return ClaimResult(self.claim, self.statement, f"{self.measure}: {text}", verdict)


BETTER_CLAIMS = (
    BetterClaim(
        "a1",
        "DDAC steers more smoothly than the tiled methods on curves",
        "steer rate on curves (1/s), tiled - DDAC",
        TILED,
        ("ddac",),
        lambda r: r.evaluation["steer_rate_curve"],
        drives_only=True,
    ),
    BetterClaim(
        "b1",
        "DQN without replay converges in fewer episodes than with replay",
        "episodes to converge (censored at budget), DQN - DQN without replay",
        ("dqn",),
        ("dqn-noreplay",),
        lambda r: float(r.episodes),
    ),
    BetterClaim(
        "b2",
        "DQN without replay performs better than with replay",
        "evaluation laps, DQN without replay - DQN",
        ("dqn-noreplay",),
        ("dqn",),
        lambda r: r.evaluation["laps"],
    ),
)


def same_on_straights(runs: list[Run]) -> ClaimResult:
    x, y = _compare(runs, TILED, ("ddac",), lambda r: r.evaluation["steer_rate_straight"], True)
    statement = "DDAC steers about as smoothly as the tiled methods on straights"
    if sum(map(len, x)) < MIN_RUNS or sum(map(len, y)) < MIN_RUNS:
        return ClaimResult("a2", statement, "too few runs that drive", INCONCLUSIVE)
    if len(x) > 1:
        x, y = normalized(x, y)
    point, low, high = difference_ci(x, y)
    margin = EQUIVALENCE_MARGIN * abs(stratified_bootstrap_ci(x)[0])
    if -margin <= low and high <= margin:
        verdict = SUPPORTED
    elif low > margin or high < -margin:
        verdict = CONTRADICTED
    else:
        verdict = INCONCLUSIVE
    return ClaimResult(
        "a2",
        statement,
        f"steer rate on straights (1/s), tiled - DDAC: {point:+.3g} [95% CI {low:+.3g}, "
        f"{high:+.3g}], equivalence band +-{margin:.3g}",
        verdict,
    )


#: The units of claim c: the paper's (training episodes) and environment steps, which
#: weigh a 3,000-step episode of scheme ``none`` as what it costs.
CONVERGENCE_UNITS: dict[str, Callable[[Run], float]] = {
    "episodes": lambda r: float(r.episodes),
    "steps": lambda r: float(r.steps),
}


def scheme_order(runs: list[Run], algo: str, unit: str = "episodes") -> ClaimResult:
    mine = [r for r in runs if r.algo == algo]
    verdicts, texts = [], []
    for earlier, later in itertools.pairwise(SCHEME_ORDER):
        x, y = _paired_strata(
            [r for r in mine if r.termination == later],
            [r for r in mine if r.termination == earlier],
            CONVERGENCE_UNITS[unit],
            lambda r: (r.scenario, r.reward),
        )
        verdict, text = _better(x, y, higher_is_claimed=True)
        verdicts.append(verdict)
        texts.append(f"{earlier} < {later}: {verdict} ({text})")
    if CONTRADICTED in verdicts:
        overall = CONTRADICTED
    elif all(v == SUPPORTED for v in verdicts):
        overall = SUPPORTED
    else:
        overall = INCONCLUSIVE
    return ClaimResult(
        f"c ({algo}, {unit})",
        f"{algo}: {unit} to converge order none < stuck < out-of-track < out-of-track+stuck",
        "; ".join(texts),
        overall,
    )


def keeps_the_lane(runs: list[Run], algo: str) -> ClaimResult:
    mine = [r for r in runs if r.algo == algo]
    claim, statement = f"d ({algo})", f"{algo} keeps the lane (evaluation)"
    off = list(_by_stratum(mine, lambda r: r.evaluation["off_track_share"], _task).values())
    laps = list(_by_stratum(mine, lambda r: r.evaluation["laps"], _task).values())
    if sum(map(len, off)) < MIN_RUNS:
        return ClaimResult(claim, statement, "too few runs", INCONCLUSIVE)
    o, olow, ohigh = stratified_bootstrap_ci(off)
    n, nlow, nhigh = stratified_bootstrap_ci(laps)
    if ohigh < OFF_TRACK_LIMIT and nlow >= 1.0:
        verdict = SUPPORTED
    elif olow > OFF_TRACK_LIMIT or nhigh < 1.0:
        verdict = CONTRADICTED
    else:
        verdict = INCONCLUSIVE
    return ClaimResult(
        claim,
        statement,
        f"off-track share {o:.1%} [95% CI {olow:.1%}, {ohigh:.1%}], laps {n:.1f} "
        f"[{nlow:.1f}, {nhigh:.1f}]",
        verdict,
    )


#: The claims measured on the evaluation (the others on training).
ON_EVALUATION = ("a1", "a2", "b2", "d")
NOT_AT_BUDGET = "no evaluation at the end of the budget (the suite stops when learned)"


def _comparisons(runs: list[Run], evaluated: list[Run]) -> list[ClaimResult]:
    """a1, a2, b1, b2 on these runs (the evaluation claims on ``evaluated``)."""
    results = [
        claim.evaluate(evaluated if claim.claim in ON_EVALUATION else runs)
        for claim in BETTER_CLAIMS
    ]
    results.insert(1, same_on_straights(evaluated))
    return results


def evaluate_claims(runs: list[Run]) -> list[ClaimResult]:
    """Every claim of the paper that the suite's runs can speak to: the comparisons
    pooled and per scheme, c in both units, d per agent."""
    algos = sorted({r.algo for r in runs})
    paper_algos = [a for a in (*TILED, "ddac") if a in algos]
    evaluated = [r for r in runs if r.whole_budget]
    results = _comparisons(runs, evaluated)
    schemes = [s for s in SCHEME_ORDER if any(r.termination == s for r in runs)]
    if len(schemes) > 1:
        for scheme in schemes:
            mine = [r for r in runs if r.termination == scheme]
            results += [
                dataclasses.replace(c, claim=f"{c.claim} [{scheme}]")
                for c in _comparisons(mine, [r for r in mine if r.whole_budget])
            ]
    results += [scheme_order(runs, a, unit) for a in paper_algos for unit in CONVERGENCE_UNITS]
    results += [keeps_the_lane(evaluated, a) for a in paper_algos]
    if runs and not evaluated:
        results = [
            dataclasses.replace(c, measured=NOT_AT_BUDGET, verdict=INCONCLUSIVE)
            if c.claim.split(" ")[0] in ON_EVALUATION
            else c
            for c in results
        ]
    return results


def withheld_while_partial(
    results: list[ClaimResult], finished: int, cells: int
) -> list[ClaimResult]:
    """The claims of a suite with ``finished`` of its ``cells`` done: measured as far as
    they go, but with no verdict until the suite is complete (a verdict on the cells
    that happened to finish first speaks for no definition of the suite)."""
    if finished >= cells:
        return results
    partial = f"partial: {finished} of {cells} cells"
    return [dataclasses.replace(c, verdict=partial) for c in results]


def markdown_claims(results: list[ClaimResult]) -> str:
    lines = ["| claim | statement | measured | verdict |", "|---|---|---|---|"]
    for c in results:
        lines.append(f"| {c.claim} | {c.statement} | {c.measured} | **{c.verdict}** |")
    return "\n".join(lines)
