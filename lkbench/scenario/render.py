"""Figures (matplotlib, Agg): the top view of a scenario's track.

Rendering needs the compiled track and the opponents' start positions, so it builds
the scenario's backend and resets it with a fixed seed: what is drawn is what an
episode with that seed starts from.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lkbench.scenario import Scenario

CURVE_COLOR = "#d95f02"
STRAIGHT_COLOR = "#1b9e77"


def render_scenario(scenario: Scenario, out: str | Path, seed: int = 0) -> Path:
    """Draw the road, lanes, start line, direction, curve labels and start positions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from lkbench.backends import make_backend

    backend = make_backend(scenario)
    backend.reset(np.random.default_rng(seed))
    track = backend.track
    ego = backend.ego()
    opponents = backend.opponents()
    backend.close()

    extent = np.ptp(track.left_edge, axis=0) + 20.0
    aspect = min(1.2, max(0.35, extent[1] / extent[0]))
    fig, ax = plt.subplots(figsize=(9, 2.0 + 9 * aspect), dpi=100)
    left = np.vstack([track.left_edge, track.left_edge[:1]])
    right = np.vstack([track.right_edge, track.right_edge[:1]])
    ax.fill(
        np.concatenate([left[:, 0], right[::-1, 0]]),
        np.concatenate([left[:, 1], right[::-1, 1]]),
        color="#bdbdbd",
        zorder=0,
    )
    ax.plot(left[:, 0], left[:, 1], color="black", lw=1.2)
    ax.plot(right[:, 0], right[:, 1], color="black", lw=1.2)
    _lane_lines(ax, track, backend.lane_count)
    _axis_by_label(ax, track)

    x0, y0, psi0 = track.pose_at(0.0)
    half = track.widths[0] / 2
    nx, ny = -np.sin(psi0), np.cos(psi0)
    ax.plot([x0 - half * nx, x0 + half * nx], [y0 - half * ny, y0 + half * ny], color="red", lw=3)
    span = max(np.ptp(track.points[:, 0]), np.ptp(track.points[:, 1]))
    ax.annotate(
        "",
        xy=(x0 + 0.06 * span * np.cos(psi0), y0 + 0.06 * span * np.sin(psi0)),
        xytext=(x0, y0),
        arrowprops={"arrowstyle": "->", "color": "red", "lw": 2},
    )
    ax.plot(ego.x, ego.y, marker="o", ms=9, color="#1f78b4", zorder=5)
    if opponents:
        xs, ys = zip(*opponents, strict=True)
        ax.plot(xs, ys, ls="", marker="s", ms=7, color="#6a3d9a", zorder=5)

    summary = track.summary()
    ax.set_title(
        f"{scenario.name}: {summary['length_m']:.0f} m a lap, "
        f"{summary['curve_share']:.0%} curves, min radius {summary['min_radius_m']:.0f} m"
    )
    ax.legend(
        handles=[
            Line2D([], [], color=STRAIGHT_COLOR, lw=2, label="axis: straight"),
            Line2D([], [], color=CURVE_COLOR, lw=2, label="axis: curve"),
            Line2D([], [], color="red", lw=3, label="start line, direction"),
            Line2D([], [], color="#1f78b4", marker="o", ls="", label="ego start"),
            Line2D([], [], color="#6a3d9a", marker="s", ls="", label="opponents (seed 0)"),
        ],
        loc="best",
        fontsize=8,
    )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out


def _axis_by_label(ax, track) -> None:
    """The track axis coloured by the straight/curve label of each point."""
    pts = np.vstack([track.points, track.points[:1]])
    labels = np.append(track.is_curve, track.is_curve[0])
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            seg = pts[start : min(i + 1, len(pts))]
            color = CURVE_COLOR if labels[start] else STRAIGHT_COLOR
            ax.plot(seg[:, 0], seg[:, 1], color=color, lw=1.5)
            start = i


def _lane_lines(ax, track, lanes: int) -> None:
    """Dashed lines between lanes (of equal width), offset from the axis."""
    normal = np.stack([-np.sin(track.headings), np.cos(track.headings)], axis=1)
    for k in range(1, lanes):
        offset = -track.widths / 2 + k * track.widths / lanes
        line = track.points + normal * offset[:, None]
        line = np.vstack([line, line[:1]])
        ax.plot(line[:, 0], line[:, 1], color="white", lw=1, ls=(0, (6, 6)))
