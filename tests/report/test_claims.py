"""Claims that can fail: d on the fixed protocol, c in two units, normalized pooling."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from lkbench.bench.results import Run
from lkbench.report.claims import (
    CONTRADICTED,
    INCONCLUSIVE,
    NOT_AT_BUDGET,
    SUPPORTED,
    evaluate_claims,
    normalized,
    scheme_order,
)

SCHEMES = ("none", "stuck", "out-of-track", "out-of-track+stuck")


def _run(algo: str, termination: str, seed: int, episodes: int = 5, steps: int = 500, **ev) -> Run:
    evaluation = {
        "laps": 3.0, "lap_time_s": 60.0, "mean_abs_track_pos": 0.1, "off_track_share": 0.0,
        "collisions_per_km": 0.0, "steer_rate_straight": 0.1, "steer_rate_curve": 0.3,
    } | ev  # fmt: skip
    return Run(
        "oval", "highway", algo, termination, "penalised", "-", seed, True, episodes, steps,
        10_000, 3000, 1.0, evaluation, Path("."), protocol=2,
    )  # fmt: skip


def _claim(results, name):
    return next(c for c in results if c.claim == name)


def test_d_is_contradicted_when_an_agent_trained_under_an_ending_scheme_leaves_the_road():
    """Under protocol 2 a cell trained under out-of-track is evaluated under scheme
    none: leaving the road shows as off-track share, and d can fail."""
    runs = [_run("dqn", "out-of-track", s, off_track_share=0.25 + 0.02 * s) for s in range(5)]
    runs += [_run("dqn", "none", s, off_track_share=0.3) for s in range(5)]
    assert _claim(evaluate_claims(runs), "d (dqn)").verdict == CONTRADICTED
    keeps = [
        dataclasses.replace(r, evaluation=r.evaluation | {"off_track_share": 0.0}) for r in runs
    ]
    assert _claim(evaluate_claims(keeps), "d (dqn)").verdict == SUPPORTED


def test_c_gives_a_verdict_per_unit_and_they_can_disagree():
    """Fewer episodes under none (they are long) but more steps: the paper's order
    holds in episodes and is reversed in steps."""
    runs = []
    for k, scheme in enumerate(SCHEMES):
        for seed in range(5):
            episodes = 10 + 10 * k + seed  # none < stuck < out-of-track < both
            steps = 50_000 - 10_000 * k + 100 * seed  # none the slowest in steps
            runs.append(_run("qlearn", scheme, seed, episodes, steps))
    results = evaluate_claims(runs)
    assert _claim(results, "c (qlearn, episodes)").verdict == SUPPORTED
    assert _claim(results, "c (qlearn, steps)").verdict == CONTRADICTED
    assert scheme_order(runs, "qlearn", "steps").measured.startswith("none < stuck: contradicted")


def test_every_comparison_is_also_shown_per_scheme():
    runs = [_run(a, t, s) for a in ("dqn", "dqn-noreplay") for t in SCHEMES[:2] for s in range(5)]
    names = {c.claim for c in evaluate_claims(runs)}
    assert {"b1", "b1 [none]", "b1 [stuck]", "a2 [stuck]"} <= names


def test_a_suite_that_stops_when_learned_has_no_verdict_on_the_evaluation():
    runs = [
        dataclasses.replace(_run(a, "none", s, off_track_share=0.5), whole_budget=False)
        for a in ("dqn", "dqn-noreplay", "ddac")
        for s in range(5)
    ]
    results = evaluate_claims(runs)
    for name in ("a1", "a2", "b2", "d (dqn)"):
        claim = _claim(results, name)
        assert (claim.verdict, claim.measured) == (INCONCLUSIVE, NOT_AT_BUDGET)
    assert _claim(results, "b1").measured != NOT_AT_BUDGET  # convergence is measured


def test_normalizing_gives_every_task_a_typical_value_of_one():
    x, y = normalized([[10.0, 30.0], [0.0]], [[20.0], [0.0]])
    assert x == [[0.5, 1.5], [0.0]] and y == [[1.0], [0.0]]


def test_a_task_with_large_numbers_no_longer_decides_the_pooled_comparison():
    """Scheme none's episodes are 10x the others': unnormalized, the trim over pooled
    runs keeps mostly them; normalized, the three ending schemes where x is faster
    carry the verdict, as three of four tasks should."""
    runs = []
    for seed in range(5):
        runs.append(_run("dqn-noreplay", "none", seed, episodes=300 + seed))
        runs.append(_run("dqn", "none", seed, episodes=290 + seed))  # dqn a bit faster here
        for scheme in SCHEMES[1:]:
            runs.append(_run("dqn-noreplay", scheme, seed, episodes=10 + seed))
            runs.append(_run("dqn", scheme, seed, episodes=20 + seed))
    b1 = _claim(evaluate_claims(runs), "b1")
    assert b1.verdict == SUPPORTED and "normalized difference over 4 tasks" in b1.measured


def test_two_paths_compare_by_intervals_probabilities_and_verdicts():
    from lkbench.report.equivalence import compare, compared, markdown
    from lkbench.report.leaderboard import SuiteResults

    same = [_run("dqn", "none", s, episodes=10 + s) for s in range(5)]
    later = [_run("dqn", "none", s, episodes=100 + s) for s in range(5)]
    a, b, c = (SuiteResults(name, {}, runs, 5) for name, runs in
               (("fast", same), ("reference", same), ("slow", later)))  # fmt: skip
    (episodes, steps, laps, off_track) = compare(a, b)
    assert episodes.overlap and episodes.probability == 0.5 and steps.overlap and laps.overlap
    assert off_track.measure == "evaluation off-track share (%)" and off_track.overlap
    (apart, _, _, _) = compare(c, a)
    assert not apart.overlap and apart.probability == 1.0
    text = markdown(compared(a, c))
    assert "| oval none penalised | dqn | episodes to converge |" in text and "**no**" in text


def test_the_equivalence_page_pairs_each_fast_suite_with_its_reference_twin(tmp_path):
    import shutil

    from lkbench.report.equivalence import equivalence_page, equivalence_pairs, tuning_pairs

    root = Path(__file__).resolve().parents[2] / "results"
    for name in ("tune-path-fast", "tune-path-reference", "quick"):
        shutil.copytree(root / name, tmp_path / name)
    shutil.copytree(root / "tune-path-fast", tmp_path / "tune-path-fast-alone")  # no twin
    assert equivalence_pairs(tmp_path) == [("tune-path-fast", "tune-path-reference")]
    page = equivalence_page(tuning_pairs(tmp_path))
    assert page is not None and "## tune-path-fast against tune-path-reference" in page
    assert page.count("| racetrack none penalised |") == 12  # 3 agents x 4 measures
    assert equivalence_page(tuning_pairs(tmp_path / "quick")) is None


def test_a_fast_path_page_lists_the_measures_whose_equivalence_failed():
    """Only a fast-path suite's page, only its (scenario, algorithm) pairs: a reference
    suite of the same cells, or a fast suite of other agents, lists nothing."""
    from lkbench.report.equivalence import Comparison, gaps_markdown, suite_gaps
    from lkbench.report.leaderboard import SuiteResults

    gap = Comparison("oval none penalised", "dqn", "episodes to converge",
                     (30.0, 16.0, 47.0), (96.0, 53.0, 362.0), 0.04)  # fmt: skip
    other = dataclasses.replace(gap, algo="ddac")
    runs = [_run("dqn", "none", s) for s in range(5)]
    fast = SuiteResults("fast", {"path": "fast"}, runs, 5)
    assert suite_gaps(fast, [gap, other]) == [gap]
    assert suite_gaps(SuiteResults("reference", {"path": "reference"}, runs, 5), [gap]) == []
    assert suite_gaps(SuiteResults("fast", {"path": "fast"}, [], 5), [gap]) == []
    text = "\n".join(gaps_markdown([gap]))
    assert "## Not shown equivalent to the reference path" in text
    assert "- dqn on oval, episodes to converge: fast path 30.0 [16.0, 47.0]" in text
    assert gaps_markdown([]) == []
    from lkbench.report.webpage import page

    section = {"name": "fast", "description": "", "coverage": "", "rows": [], "claims": [],
               "figures": [], "provenance": {}, "gaps": [gap], "kind": "reported",
               "complete": True, "cells": 5}  # fmt: skip
    assert "<li>dqn on oval, episodes to converge: fast path 30.0" in page([section])


def test_a_fast_path_page_lists_the_pairs_no_comparison_covers():
    """A fast-path suite's (scenario, algorithm) pairs that no tuning pair compares are
    listed; a compared pair, a reference suite, or a comparison's own fast half lists
    nothing."""
    from lkbench.report.equivalence import Comparison, suite_uncompared, uncompared_markdown
    from lkbench.report.leaderboard import SuiteResults
    from lkbench.report.webpage import page

    compared = Comparison("oval none penalised", "dqn", "episodes to converge",
                          (30.0, 16.0, 47.0), (31.0, 15.0, 50.0), 0.5)  # fmt: skip
    runs = [_run(a, t, s) for a in ("dqn", "ddac") for t in SCHEMES[:2] for s in range(5)]
    fast = SuiteResults("paper", {"path": "fast"}, runs, 20)
    assert suite_uncompared(fast, [compared]) == [("oval", "ddac")]
    assert suite_uncompared(fast, []) == [("oval", "ddac"), ("oval", "dqn")]
    assert suite_uncompared(SuiteResults("paper", {"path": "reference"}, runs, 20), []) == []
    assert suite_uncompared(SuiteResults("tune-path-fast-x", {"path": "fast"}, runs, 20), []) == []
    text = "\n".join(uncompared_markdown([("oval", "ddac")]))
    assert "## Not compared with the reference path" in text and "- ddac on oval" in text
    assert uncompared_markdown([]) == []
    section = {"name": "paper", "description": "", "coverage": "", "rows": [], "claims": [],
               "figures": [], "provenance": {}, "gaps": [], "uncompared": [("oval", "ddac")],
               "kind": "reported", "complete": True, "cells": 20}  # fmt: skip
    assert "<li>ddac on oval</li>" in page([section])


def test_a_fast_path_page_lists_its_claims_whose_verdicts_part_between_the_paths():
    """Only the suite's own claims, only pairs on its tracks, only fast-path suites."""
    from lkbench.report.equivalence import (
        Disagreement,
        disagreements_markdown,
        suite_disagreements,
    )
    from lkbench.report.leaderboard import SuiteResults
    from lkbench.report.webpage import page

    parted = Disagreement("tune-path-fast-x", "tune-path-reference-x", "d (dqn)",
                          CONTRADICTED, INCONCLUSIVE, frozenset({"oval"}))  # fmt: skip
    elsewhere = dataclasses.replace(parted, scenarios=frozenset({"ring"}))
    other_claim = dataclasses.replace(parted, claim="d (ddac)")
    runs = [_run("dqn", "none", s) for s in range(5)]
    fast = SuiteResults("paper", {"path": "fast"}, runs, 5)
    assert suite_disagreements(fast, ["d (dqn)"], [parted, elsewhere, other_claim]) == [parted]
    reference = SuiteResults("paper", {"path": "reference"}, runs, 5)
    assert suite_disagreements(reference, ["d (dqn)"], [parted]) == []
    text = "\n".join(disagreements_markdown([parted]))
    assert "## Verdicts not shown equivalent" in text
    assert "- d (dqn): contradicted on the fast path, inconclusive on the reference path" in text
    assert disagreements_markdown([]) == []
    section = {"name": "paper", "description": "", "coverage": "", "rows": [], "claims": [],
               "figures": [], "provenance": {}, "gaps": [], "disagreements": [parted],
               "kind": "reported", "complete": True, "cells": 5}  # fmt: skip
    assert "<li>d (dqn): contradicted on the fast path" in page([section])
