"""Leaderboards from cell records: fixed columns, censoring visible, the same bytes on
every regeneration, the claims' verdicts computed, and the page renders in Chromium.

``tests/data/results-smoke`` holds the small records (no model weights) of a real run
of the smoke suite: ``lkbench bench --suite smoke --results R`` then a copy of R
without ``model.*`` and ``worker.log``.
"""

from __future__ import annotations

import csv
import io
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from lkbench.bench.cells import references_of
from lkbench.core.jsonio import read_json, write_json
from lkbench.report.claims import INCONCLUSIVE, evaluate_claims, keeps_the_lane, scheme_order
from lkbench.report.figures import curve_length, share_learned
from lkbench.report.leaderboard import (
    COLUMNS,
    TRAINING,
    Run,
    contestant,
    load_suite_results,
    reference_rows,
)
from lkbench.report.publish import claims_of, write_leaderboards
from lkbench.testing import invoke

DATA = Path(__file__).parent.parent / "data"
FIXTURE = DATA / "results-smoke"
ROOT = Path(__file__).parents[2]


@pytest.fixture(scope="module")
def board(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("board")
    write_leaderboards(FIXTURE, out)
    return out


@pytest.mark.slow
def test_csv_has_the_documented_columns_and_a_row_per_cell_group(board):
    with (board / "smoke.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == COLUMNS
    learned = [r for r in rows if r["seeds"]]
    assert len(learned) == 8  # 2 algorithms x 2 schemes x 2 scenarios, one seed each
    reference = [r for r in rows if not r["seeds"]]
    assert {r["algorithm"] for r in reference} == {"centerline (scripted)", "scr-simple (scripted)"}
    for r in reference:
        assert float(r["eval_off_track_share"]) == 0.0


def test_censored_runs_are_counted_at_their_budget_and_flagged(board):
    with (board / "smoke.csv").open() as f:
        rows = [r for r in csv.DictReader(f) if r["seeds"]]
    for r in rows:  # nothing learns in 300 steps: every seed is censored
        assert r["censored"] == "1" and r["converged"] == "0"
        assert float(r["steps_iqm"]) == float(r["budget_steps"]) == 300.0
    text = (board / "smoke.md").read_text()
    assert "0/1" in text and "]*" in text and "censored" in text


def test_regenerating_gives_the_same_bytes(board, tmp_path):
    write_leaderboards(FIXTURE, tmp_path)
    names = sorted(p.name for p in board.iterdir())
    assert names == sorted(p.name for p in tmp_path.iterdir())
    assert {"smoke.csv", "smoke.md", "index.html", "smoke-convergence.png"} <= set(names)
    for name in names:
        assert (board / name).read_bytes() == (tmp_path / name).read_bytes(), name


def test_a_figure_the_runs_no_longer_give_is_removed(board, tmp_path):
    assert not (board / "smoke-paths.png").exists()  # no smoke run drives a lap
    stale = tmp_path / "smoke-paths.png"
    stale.write_bytes(b"an old figure")
    write_leaderboards(FIXTURE, tmp_path)
    assert not stale.exists()
    assert (tmp_path / "smoke-convergence.png").exists()


def test_the_records_are_only_read(tmp_path):
    copy = tmp_path / "results"
    shutil.copytree(FIXTURE, copy)
    before = {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()}
    write_leaderboards(copy, tmp_path / "out")
    assert {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()} == before


def test_markdown_carries_provenance_and_claims(board):
    text = (board / "smoke.md").read_text()
    for needle in ("## Provenance", "git commit", "stable-baselines3", "python", "machine",
                   "## The paper's claims", "| a1 |", "inconclusive"):  # fmt: skip
        assert needle in text, needle


def test_provenance_says_when_training_stopped_at_the_first_learned_episode(tmp_path):
    copy = tmp_path / "results"
    shutil.copytree(FIXTURE, copy)
    assert "training" not in load_suite_results(copy / "smoke").provenance  # whole budgets
    record_path = sorted((copy / "smoke").glob("*/record.json"))[0]
    record = read_json(record_path)
    record["cell"]["stop_when_learned"] = True
    write_json(record_path, record)
    assert load_suite_results(copy / "smoke").provenance["training"] == sorted(TRAINING.values())


def test_provenance_names_the_cpu_a_record_names(tmp_path):
    copy = tmp_path / "results"
    shutil.copytree(FIXTURE, copy)
    records = sorted((copy / "smoke").glob("*/record.json"))
    record = read_json(records[0])
    record["run"]["machine"]["cpu_model"] = "Example CPU @ 1.00GHz"
    write_json(records[0], record)
    machines = load_suite_results(copy / "smoke").provenance["machine"]
    platform = record["run"]["machine"]["platform"]
    assert f"{platform} (Example CPU @ 1.00GHz, 2 cpus)" in machines
    # the fixture's other records predate cpu_model: they name the architecture
    assert all(m.endswith("(x86_64, 2 cpus)") for m in machines if "Example" not in m)
    assert len(machines) > 1


def test_a_learning_curve_ends_where_a_seed_stopped_at_its_learned_episode():
    whole = [(np.zeros(n), False) for n in (30, 40, 50)]
    assert curve_length(whole) == (40, False)  # the median seed's episodes
    stopped = [*whole[:2], (np.zeros(12), True)]
    assert curve_length(stopped) == (12, True)  # no survivors-only tail after a stop
    late = [*whole[:2], (np.zeros(45), True)]
    assert curve_length(late) == (40, False)  # a stop past the median cuts nothing


def test_the_share_of_seeds_learned_counts_censored_seeds_and_never_falls():
    # Seeds learned in episodes 2 and 4; a third never did (censored: stays below).
    assert share_learned([4, None, 2], horizon=5).tolist() == [0, 1 / 3, 1 / 3, 2 / 3, 2 / 3]
    assert share_learned([None, None], horizon=3).tolist() == [0, 0, 0]


def test_a_contestant_names_its_overrides_only_when_it_has_some():
    assert contestant("dqn", "-") == "dqn"
    assert contestant("dqn", "lr=0.001") == "dqn [lr=0.001]"
    assert contestant("dqn", "lr=0.001", separator="\n") == "dqn\n[lr=0.001]"  # a tick label


def _run(algo: str, termination: str, episodes: int, seed: int, **evaluation) -> Run:
    metrics = {
        "laps": 3.0, "lap_time_s": 60.0, "mean_abs_track_pos": 0.1, "off_track_share": 0.0,
        "collisions_per_km": 0.0, "steer_rate_straight": 0.1, "steer_rate_curve": 0.3,
    } | evaluation  # fmt: skip
    return Run("oval", "highway", algo, termination, "progress", "-", seed, True, episodes,
               episodes * 100, 10_000, 3000, 1.0, metrics, Path("."))  # fmt: skip


@pytest.mark.slow
def test_reference_cells_take_the_cap_the_cells_ran():
    """Results whose cells ran 50-step episodes get reference cells of 50 steps (another
    id than today's default cap gives), whatever the scenario's default is now."""
    (default,) = references_of("s", ["racetrack"], None, 1)[:1]
    short = references_of("s", ["racetrack"], None, 1, caps={"racetrack": 50})[0]
    assert default.max_episode_steps == 3000 and short.max_episode_steps == 50
    assert short.cell_id != default.cell_id and short.cell_id.startswith("ref-centerline-")


@pytest.mark.slow
def test_reference_rows_come_from_reference_records(tmp_path, monkeypatch):
    """A reference cell runs through the worker like any cell; its record is the row,
    and publishing never builds an env."""
    from lkbench.bench.worker import run_cell

    cells = references_of("s", ["racetrack"], None, 1, caps={"racetrack": 50})
    for cell in cells:
        (tmp_path / cell.cell_id).mkdir()
        write_json(tmp_path / cell.cell_id / "cell.json", cell.as_dict())
        run_cell(tmp_path / cell.cell_id)
    write_json(
        tmp_path / "suite.json",
        {
            "suite": {"scenarios": ["racetrack"]},
            "cells": [],
            "references": [c.cell_id for c in cells],
        },
    )
    monkeypatch.setattr("lkbench.task.env.LaneKeepingEnv.__init__", _no_simulation)
    rows = reference_rows(load_suite_results(tmp_path))
    assert [row["algorithm"] for row in rows] == ["centerline (scripted)", "scr-simple (scripted)"]
    assert {row["eval_laps"] for row in rows} == {0.0}  # 10 s of driving: no lap
    assert all(row["eval_off_track_share"] is not None for row in rows)


def _no_simulation(*args, **kwargs):
    raise AssertionError("publishing built an env")


def test_scheme_order_verdicts_follow_the_rule():
    order = ("none", "stuck", "out-of-track", "out-of-track+stuck")
    claimed = [_run("ddac", t, 10 + 10 * k + s, s) for k, t in enumerate(order) for s in range(5)]
    assert scheme_order(claimed, "ddac").verdict == "supported"
    reversed_ = [_run("ddac", t, 50 - 10 * k + s, s) for k, t in enumerate(order) for s in range(5)]
    assert scheme_order(reversed_, "ddac").verdict == "contradicted"
    flat = [_run("ddac", t, 10 + (s + k) % 5, s) for k, t in enumerate(order) for s in range(5)]
    assert scheme_order(flat, "ddac").verdict == INCONCLUSIVE


def test_keeping_the_lane_needs_laps_and_no_off_track():
    good = [_run("dqn", "none", 5, s) for s in range(5)]
    assert keeps_the_lane(good, "dqn").verdict == "supported"
    standing = [_run("dqn", "none", 5, s, laps=0.0) for s in range(5)]
    assert keeps_the_lane(standing, "dqn").verdict == "contradicted"
    off = [_run("dqn", "none", 5, s, off_track_share=0.3) for s in range(5)]
    assert keeps_the_lane(off, "dqn").verdict == "contradicted"


def test_every_claim_has_a_computed_verdict_on_the_fixture():
    runs = load_suite_results(FIXTURE / "smoke").runs
    results = evaluate_claims(runs)
    assert {r.claim for r in results} >= {"a1", "a2", "b1", "b2"}
    assert all(r.verdict in ("supported", "contradicted", "inconclusive") for r in results)


def test_cli_leaderboard_and_claims(tmp_path):
    made = invoke("leaderboard", "--results", str(FIXTURE), "--out", str(tmp_path))
    assert made.returncode == 0, made.stderr
    assert (tmp_path / "index.html").is_file()
    claims = invoke("claims", "--results", str(FIXTURE))
    assert claims.returncode == 0 and "a1" in claims.stdout
    empty = invoke("leaderboard", "--results", str(tmp_path / "none"), "--out", str(tmp_path))
    assert empty.returncode == 2 and "no suite results" in empty.stderr


@pytest.mark.slow
def test_committed_leaderboards_regenerate_byte_for_byte(tmp_path):
    """The working tree's code regenerates leaderboards/ from results/ byte for byte:
    exactly what a developer who changed lkbench/ needs to know. Skipped only while
    the records themselves differ from the commit (a suite finishing cells)."""
    committed = ROOT / "leaderboards"
    if not (ROOT / "results").is_dir() or not committed.is_dir():
        pytest.skip("no committed results in this checkout")
    changed = subprocess.run(
        ["git", "status", "--porcelain", "--untracked-files=all", "--", "results"],
        cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    records = [
        line for line in changed.stdout.splitlines()
        if line.endswith(("record.json", "suite.json"))
    ]  # fmt: skip
    if changed.returncode != 0 or records:
        pytest.skip(f"results/ holds records the commit does not ({records[:3]}...)")
    write_leaderboards(ROOT / "results", tmp_path)
    for path in sorted(committed.iterdir()):
        assert path.read_bytes() == (tmp_path / path.name).read_bytes(), path.name
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in committed.iterdir())


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (.ci/run installs it)")
def test_the_page_renders_and_sorts_in_headless_chromium(board, tmp_path):
    flags = [
        "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
    ]  # fmt: skip
    page = (board / "index.html").as_uri()
    shot = tmp_path / "page.png"
    subprocess.run(
        [CHROMIUM, *flags, f"--screenshot={shot}", "--window-size=1400,2000", page],
        capture_output=True, timeout=120, check=True,
    )  # fmt: skip
    assert shot.stat().st_size > 20_000  # a blank page is a few kB
    # After a click on the "episodes (IQM)" header the rows are in ascending order.
    probe = tmp_path / "probe.html"
    probe.write_text(
        (board / "index.html")
        .read_text()
        .replace(
            "</body>",
            "<script>const th=[...document.querySelectorAll('table.results th')]"
            ".find(h=>h.textContent==='episodes (IQM)');th.click();"
            "const col=[...th.parentNode.children].indexOf(th);"
            "const v=[...th.closest('table').tBodies[0].rows].map(r=>r.children[col]"
            ".textContent).filter(t=>t!=='-').map(Number);"
            "document.title='sorted:'+v.every((x,i)=>i===0||v[i-1]<=x)+':'+v.length+':'"
            "+document.querySelectorAll('img').length;</script></body>",
        )
    )
    dom = subprocess.run(
        [CHROMIUM, *flags, "--dump-dom", probe.as_uri()],
        capture_output=True, text=True, timeout=120, check=True,
    ).stdout  # fmt: skip
    assert "<title>sorted:true:8:" in dom
    assert "sorted:true:8:0" not in dom  # the figures are there


def test_plot_commands_draw_pngs(tmp_path):
    cell = sorted((FIXTURE / "smoke").glob("ddac-racetrack-none-*"))[0]
    out = tmp_path / "deep" / "trajectory.png"
    drawn = invoke("plot", "trajectory", str(cell), "-o", str(out))
    assert drawn.returncode == 0, drawn.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    nothing = invoke("plot", "trajectory", str(tmp_path))
    assert nothing.returncode == 2 and "no trajectory and config.json" in nothing.stderr
    other = invoke("plot", "trajectory", str(cell), "--scenario", "paper-track")
    assert other.returncode == 2  # not evaluated there
    assert "no trajectory and config.json" in other.stderr
    figures = invoke("plot", "figures", "--results", str(FIXTURE), "--out", str(tmp_path / "f"))
    assert figures.returncode == 0, figures.stderr
    assert (tmp_path / "f" / "smoke-convergence.png").is_file()


def test_a_partial_suite_s_claims_give_no_verdict(tmp_path):
    """Claims are measured on a partial suite, but its verdict waits for the rest."""
    copy = tmp_path / "results"
    shutil.copytree(FIXTURE, copy)
    record = next(p for p in sorted((copy / "smoke").glob("*/record.json")) if "ref-" not in str(p))
    record.unlink()
    suite = load_suite_results(copy / "smoke")
    assert len(suite.runs) == suite.cells - 1
    claims = claims_of(suite)
    assert claims and {c.verdict for c in claims} == {f"partial: {suite.cells - 1} of 8 cells"}
    complete = claims_of(load_suite_results(FIXTURE / "smoke"))
    assert all(not c.verdict.startswith("partial") for c in complete)


@pytest.fixture(scope="module")
def three_kinds(tmp_path_factory) -> Path:
    """The fixture suite three times: reported, as it is, and as a tuning suite."""
    results = tmp_path_factory.mktemp("kinds") / "results"
    for name in ("headline-suite", "smoke", "tune-smoke"):
        shutil.copytree(FIXTURE / "smoke", results / name)
        meta = read_json(results / name / "suite.json")
        meta["suite"] |= {"name": name, "reported": name == "headline-suite"}
        write_json(results / name / "suite.json", meta)
    shutil.copytree(FIXTURE / "smoke", results / "smoke-archive")  # the records of "smoke"
    out = results.parent / "boards"
    write_leaderboards(results, out)
    return out


def test_the_page_opens_with_the_headline_and_folds_the_tuning_suites(three_kinds):
    text = (three_kinds / "index.html").read_text()
    order = [
        text.index(n)
        for n in (
            'class="headline"',
            "<nav>",
            'id="headline-suite"',
            'id="smoke"',
            '<details id="tuning">',
            'id="tune-smoke"',
        )
    ]
    assert order == sorted(order)  # fmt: skip
    tuning = text[text.index('<details id="tuning">') :]
    assert "The paper's claims" not in tuning  # tuning suites claim nothing
    assert "## The paper's claims" not in (three_kinds / "tune-smoke.md").read_text()
    assert "## The paper's claims" in (three_kinds / "smoke.md").read_text()
    assert '<div class="scroll"><table class="results">' in text
    assert "0.0%" in text and "33,554.667" not in text  # formatted as the Markdown
    archive = text.index('id="smoke-archive"')
    assert text.index("Other suites") < archive < text.index('<details id="tuning">')
    assert (
        "An archive: the records of suite `smoke`" in (three_kinds / "smoke-archive.md").read_text()
    )


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (.ci/run installs it)")
def test_the_page_fits_1400_pixels(three_kinds, tmp_path):
    """At a 1,400 px window the page never scrolls sideways (tables scroll in their box)."""
    probe = tmp_path / "probe.html"
    probe.write_text(
        (three_kinds / "index.html")
        .read_text()
        .replace(
            "</body>",
            "<script>document.title='width:'+document.documentElement.scrollWidth;</script></body>",
        )
    )
    flags = ["--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp_path / 'p'}",
             "--window-size=1400,2000"]  # fmt: skip
    dom = subprocess.run(
        [CHROMIUM, *flags, "--dump-dom", probe.as_uri()],
        capture_output=True, text=True, timeout=120, check=True,
    ).stdout  # fmt: skip
    width = int(dom.split("<title>width:")[1].split("<")[0])
    assert width <= 1400, width


def test_the_lane_keeping_table_shows_where_every_seeds_record_has_the_metrics(tmp_path):
    """Records that carry the lane-keeping means get a Lane keeping table (Markdown and
    page) and lane_* CSV values, an IQM over seeds; a row where one seed's record
    predates a metric shows '-' for it, never an IQM of the newer seeds alone; records
    without any (the fixture's) get no table."""
    assert "## Lane keeping" not in _board_text(FIXTURE, tmp_path / "plain", "smoke.md")
    copy = tmp_path / "results"
    shutil.copytree(FIXTURE, copy)
    records = sorted((copy / "smoke").glob("*/record.json"))
    for k, path in enumerate(records):
        record = read_json(path)
        record["eval"]["mean"] |= {"rms_offset_m": 0.5 + k, "admissibility": 0.9}
        if k == 0:
            del record["eval"]["mean"]["admissibility"]  # an older record, say
        write_json(path, record)
    out = tmp_path / "boards"
    write_leaderboards(copy, out)
    markdown = (out / "smoke.md").read_text()
    assert "## Lane keeping" in markdown and "RMS offset (m)" in markdown
    assert "<h3>Lane keeping</h3>" in (out / "index.html").read_text()
    rows = list(csv.DictReader(io.StringIO((out / "smoke.csv").read_text())))
    assert all(row["lane_rms_offset_m"] for row in rows)
    # the first record (ddac, racetrack, none, seed 100) lacks admissibility
    for row in rows:
        first = (row["algorithm"], row["scenario"], row["termination"]) == (
            "ddac", "racetrack", "none"
        )  # fmt: skip
        assert (row["lane_admissibility"] == "") == first


def _board_text(results: Path, out: Path, name: str) -> str:
    write_leaderboards(results, out)
    return (out / name).read_text()
