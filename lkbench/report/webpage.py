"""``leaderboards/index.html``: one self-contained page (no network: inline CSS and
script, figures embedded as data URIs) with every suite's table, claims and figures.

For people: the headline (the largest complete reported suite: its table and claims)
comes first, then a table of contents, the reported suites, the other suites, and
the tuning suites last, folded, without claims (they chose settings; they claim
nothing). Numbers are formatted as the Markdown formats them (off-track share in %,
steps as whole numbers); each results table sits in its own horizontal scroll box
with the first column frozen, so a page of 1,400 px never scrolls sideways. Columns
sort on a click (numbers as numbers); censored rows are marked."""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Any

from lkbench.report.equivalence import (
    DISAGREEMENTS_NOTE,
    GAPS_NOTE,
    UNCOMPARED_NOTE,
    disagreement_text,
    gap_text,
    uncompared_text,
)
from lkbench.report.generalization import interval_text, shown_columns
from lkbench.report.leaderboard import LANE_TABLE, lane_rows

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2rem; color: #222; max-width: 1320px; }
.scroll { overflow-x: auto; max-width: 100%; border: 1px solid #eee; }
table.results td:first-child, table.results th:first-child {
  position: sticky; left: 0; background: #fff; z-index: 1; }
table.results th:first-child { background: #f2f2f2; }
nav ul { columns: 3; font-size: 0.9rem; }
details > summary { cursor: pointer; font-size: 1.2rem; margin-top: 1.5rem; }
.headline { border: 2px solid #0969da; padding: 0 1rem 1rem; border-radius: 6px; }
h1 { font-size: 1.6rem; } h2 { margin-top: 2.5rem; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.85rem; margin: 1rem 0; }
th, td { border: 1px solid #ddd; padding: 0.3rem 0.5rem; text-align: left; }
th { background: #f2f2f2; cursor: pointer; user-select: none; white-space: nowrap; }
th.sorted-asc::after { content: " \\25B2"; } th.sorted-desc::after { content: " \\25BC"; }
tr.censored td.episodes { background: #fff3cd; }
tr.reference td { color: #555; font-style: italic; }
td.supported { color: #1a7f37; font-weight: bold; }
td.contradicted { color: #cf222e; font-weight: bold; }
td.inconclusive { color: #9a6700; font-weight: bold; }
img { max-width: 100%; border: 1px solid #eee; margin: 0.5rem 0; }
.note { color: #555; font-size: 0.85rem; }
"""

SCRIPT = """
function sortTable(th) {
  const table = th.closest('table');
  const index = Array.from(th.parentNode.children).indexOf(th);
  const asc = !th.classList.contains('sorted-asc');
  table.querySelectorAll('th').forEach(h => h.classList.remove('sorted-asc', 'sorted-desc'));
  th.classList.add(asc ? 'sorted-asc' : 'sorted-desc');
  const body = table.tBodies[0];
  const key = row => {
    const text = row.children[index].textContent.trim();
    const number = parseFloat(text.replace(/,/g, ''));
    return isNaN(number) ? text : number;
  };
  const rows = Array.from(body.rows);
  rows.sort((a, b) => {
    const x = key(a), y = key(b);
    if (typeof x === typeof y) { return (x < y ? -1 : x > y ? 1 : 0) * (asc ? 1 : -1); }
    return typeof x === 'number' ? -1 : 1;
  });
  rows.forEach(r => body.appendChild(r));
}
document.querySelectorAll('th').forEach(th => th.addEventListener('click', () => sortTable(th)));
"""

#: (row key, header, format): the Markdown table's formats (lkbench.report.leaderboard).
TABLE_COLUMNS = (
    ("scenario", "scenario", "text"), ("algorithm", "algorithm", "text"),
    ("termination", "termination", "text"), ("reward", "reward", "text"),
    ("overrides", "overrides", "text"), ("seeds", "seeds", "text"),
    ("converged", "converged", "text"), ("episodes_iqm", "episodes (IQM)", ".1f"),
    ("episodes_ci_low", "CI low", ".1f"), ("episodes_ci_high", "CI high", ".1f"),
    ("steps_iqm", "steps (IQM)", ".0f"), ("wall_time_s", "wall time (s)", ".0f"),
    ("eval_laps", "eval laps", ".1f"), ("eval_lap_time_s", "lap time (s)", ".1f"),
    ("eval_mean_abs_track_pos", "mean |trackPos|", ".3f"),
    ("eval_off_track_share", "off track", "%"), ("eval_collisions_per_km", "collisions/km", ".2f"),
    ("eval_steer_rate_straight", "steer rate straight", ".2f"),
    ("eval_steer_rate_curve", "steer rate curve", ".2f"),
)  # fmt: skip
#: The lane-keeping table's columns: the Markdown's (lkbench.report.leaderboard).
LANE_COLUMNS = (
    ("scenario", "scenario", "text"), ("algorithm", "algorithm", "text"),
    ("termination", "termination", "text"),
    *((column, header, form) for header, column, form in LANE_TABLE),
)  # fmt: skip


def _value(value: Any, form: str = "text") -> str:
    if value is None:
        return "-"
    if form == "%":
        return f"{value:.1%}"
    if form != "text" and isinstance(value, int | float):
        return f"{value:,{form}}"
    return html.escape(str(value))


def results_table(
    rows: list[dict[str, Any]], columns: tuple[tuple[str, str, str], ...] = TABLE_COLUMNS
) -> str:
    head = "".join(f"<th>{html.escape(label)}</th>" for _, label, _ in columns)
    body = []
    for row in rows:
        classes = []
        if row.get("censored"):
            classes.append("censored")
        if row.get("seeds") is None:
            classes.append("reference")
        cells = "".join(
            f'<td class="{"episodes" if key.startswith("episodes") else ""}">'
            f"{_value(_shown(row, key), form)}</td>"
            for key, _, form in columns
        )
        body.append(f'<tr class="{" ".join(classes)}">{cells}</tr>')
    return (
        f'<div class="scroll"><table class="results"><thead><tr>{head}</tr></thead>'
        f"<tbody>{''.join(body)}</tbody></table></div>"
    )


def generalization_html(rows: list[dict[str, Any]]) -> str:
    """The generalization table (lkbench.report.generalization's rows), intervals as
    the Markdown writes them."""
    scores = shown_columns(rows)
    columns = (
        ("agent", "agent", "text"), ("training_tracks", "training tracks", "text"),
        ("termination", "scheme", "text"), ("seeds", "seeds", "text"),
        *((key, heading, "text") for heading, key in scores),
    )  # fmt: skip
    shown = [
        {k: row[k] for k in ("agent", "termination", "seeds")}
        | {"training_tracks": row["training_tracks"] or "-"}
        | {key: interval_text(row[key]) for _, key in scores}
        for row in rows
    ]
    return results_table(shown, columns)


def _shown(row: dict[str, Any], key: str) -> Any:
    """A cell of the table: the scenario with its backend, converged as n/seeds."""
    if key == "scenario":
        return f"{row['scenario']} ({row['backend']})"
    if key == "converged" and row.get("seeds") is not None:
        return f"{row['converged']}/{row['seeds']}"
    return row[key]


def claims_table(claims: list[Any]) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(c.claim)}</td><td>{html.escape(c.statement)}</td>"
        f"<td>{html.escape(c.measured)}</td>"
        f'<td class="{c.verdict}">{c.verdict}</td></tr>'
        for c in claims
    )
    return (
        '<table class="claims"><thead><tr><th>claim</th><th>statement</th><th>measured</th>'
        f"<th>verdict</th></tr></thead><tbody>{rows}</tbody></table>"
    )


def image(path: Path, alt: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def headline(sections: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The suite the page opens with: the largest complete reported suite."""
    complete = [s for s in sections if s["kind"] == "reported" and s["complete"]]
    return max(complete, key=lambda s: (s["cells"], s["name"]), default=None)


#: The order of the page's groups, and their headings.
GROUPS = (
    ("reported", "Reported suites"),
    ("submitted", "Submitted policies (trained elsewhere, evaluated by lkbench's protocol)"),
    ("other", "Other suites"),
    ("tuning", "Tuning suites (seeds 0-4: how settings were chosen)"),
)


def _section(s: dict[str, Any], anchor: str, whole: bool = True) -> list[str]:
    """A suite's heading, table and claims; ``whole``: also its figures and provenance
    (the headline shows the table and claims, and links to the whole section)."""
    parts = [f'<h2 id="{html.escape(anchor)}">{html.escape(s["name"])}</h2>']
    parts.append(f"<p>{html.escape(s['description'])}</p>")
    parts.append(f'<p class="note">{html.escape(s["coverage"])}</p>')
    parts.append(results_table(s["rows"]))
    if s.get("gaps"):
        parts.append(f'<p class="note">{html.escape(GAPS_NOTE)}</p><ul class="note">')
        parts.extend(f"<li>{html.escape(gap_text(g))}</li>" for g in s["gaps"])
        parts.append("</ul>")
    if s.get("uncompared"):
        parts.append(f'<p class="note">{html.escape(UNCOMPARED_NOTE)}</p><ul class="note">')
        parts.extend(f"<li>{html.escape(uncompared_text(p))}</li>" for p in s["uncompared"])
        parts.append("</ul>")
    if s.get("disagreements"):
        parts.append(f'<p class="note">{html.escape(DISAGREEMENTS_NOTE)}</p><ul class="note">')
        parts.extend(f"<li>{html.escape(disagreement_text(d))}</li>" for d in s["disagreements"])
        parts.append("</ul>")
    if s["claims"]:
        parts.append("<h3>The paper's claims</h3>")
        parts.append(claims_table(s["claims"]))
    if not whole:
        name = html.escape(s["name"])
        parts.append(f'<p><a href="#{name}">{name}: figures and provenance</a></p>')
        return parts
    measured = lane_rows(s["rows"])
    if measured:
        parts.append("<h3>Lane keeping</h3>")
        parts.append(results_table(measured, LANE_COLUMNS))
    if s.get("generalization"):
        parts.append("<h3>Generalization</h3>")
        parts.append(generalization_html(s["generalization"]))
    for fig in s["figures"]:
        parts.append(image(fig, f"{s['name']}: {fig.stem}"))
    parts.append('<h3>Provenance</h3><ul class="note">')
    parts.extend(
        f"<li>{html.escape(k)}: {html.escape(', '.join(v))}</li>"
        for k, v in sorted(s["provenance"].items())
    )
    parts.append("</ul>")
    return parts


def page(sections: list[dict[str, Any]]) -> str:
    """The whole page; each section: name, description, coverage, provenance, rows,
    claims, figures, kind (reported, submitted, other, tuning), complete, cells."""
    top = headline(sections)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>lkbench leaderboards</title>",
        f"<style>{STYLE}</style></head><body>",
        "<h1>lkbench leaderboards</h1>",
        '<p class="note">Generated by <code>lkbench leaderboard</code> from the cell records. '
        "Click a column to sort. Highlighted episode cells: some seeds never converged and "
        "count at their budget (censored), so the IQM is a lower bound.</p>",
    ]
    if top is not None:
        parts.append('<div class="headline">')
        parts.extend(_section(top, "headline", whole=False))
        parts.append("</div>")
    parts.append("<nav><h2>Contents</h2>")
    for kind, title in GROUPS:
        names = [s["name"] for s in sections if s["kind"] == kind]
        if names:
            links = "".join(
                f'<li><a href="#{html.escape(n)}">{html.escape(n)}</a></li>' for n in names
            )
            parts.append(f"<h3>{html.escape(title)}</h3><ul>{links}</ul>")
    parts.append("</nav>")
    for kind, title in GROUPS:
        group = [s for s in sections if s["kind"] == kind]
        if not group:
            continue
        if kind == "tuning":
            parts.append(f'<details id="tuning"><summary>{html.escape(title)}</summary>')
        else:
            parts.append(f"<h2>{html.escape(title)}</h2>")
        for s in group:
            parts.extend(_section(s, s["name"]))
        if kind == "tuning":
            parts.append("</details>")
    parts.append(f"<script>{SCRIPT}</script></body></html>")
    return "\n".join(parts) + "\n"
