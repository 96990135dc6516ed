"""Track geometry: the closed centerline every backend is reduced to.

A :class:`Track` knows nothing of simulators. It is a closed polyline (the road's
axis, as TORCS's track axis), a road width per point and the derived quantities the
SCR adapter needs: arc length, heading, signed curvature, a straight/curve label, a
projection ``(x, y) -> (s, r)`` and the two edge polylines for the rangefinders.

Coordinates are mathematical: x to the right, y up, angles counter-clockwise. ``r``
(lateral offset) is positive to the LEFT of the driving direction, as SCR's trackPos.

The projection is on the hot path of every env step, so it walks from the index of
the previous call (amortised O(1): a car moves a few points per step) using scalar
math on Python lists, and only falls back to a global numpy search when the walk
ends far from the road (after a reset or a teleport).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from typing import NamedTuple

import numpy as np

from lkbench.world.rays import cast_rays

#: Points of the centerline are at most this far apart (metres).
MAX_SPACING = 0.5
#: |curvature| above this (1/m, i.e. radius below 500 m) labels a point as a curve.
CURVE_THRESHOLD = 1.0 / 500.0
#: Half the arc (metres) over which the signed curvature is measured.
CURVATURE_BASELINE = 2.0
#: Edge polylines are simplified for ray casting to within this error (metres).
EDGE_TOLERANCE = 0.02


def wrap_angle(angle: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class Projection(NamedTuple):
    """Where a point lies relative to the track axis (a tuple: built every step)."""

    s: float
    """Arc length of the closest axis point from the start line, in [0, length)."""
    r: float
    """Signed lateral offset in metres, positive to the left of the driving direction."""
    index: int  # type: ignore[assignment]  # the field shadows tuple.index, on purpose
    """Index of the centerline segment the point projects onto (the next search hint)."""
    heading: float
    """Track tangent direction at s (radians, counter-clockwise from +x)."""
    half_width: float
    """Half the road width at s (metres)."""


class Track:
    """A closed track: centerline polyline, widths, arc length, curvature, edges."""

    def __init__(self, points: np.ndarray, widths: np.ndarray | float) -> None:
        """Build from a closed centerline (first point not repeated at the end).

        The polyline is resampled so that no two consecutive points are more than
        ``MAX_SPACING`` apart; ``widths`` (full road width, all lanes) is a scalar or
        one value per input point.
        """
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise ValueError("a track needs at least 3 centerline points of (x, y)")
        if np.linalg.norm(pts[0] - pts[-1]) < 1e-9:
            pts = pts[:-1]
        w = np.broadcast_to(np.asarray(widths, dtype=float), (len(pts),)).copy()
        pts, w, source = _resample_closed(pts, w, MAX_SPACING)
        self.points = pts
        #: For each centerline point, the index of the input point it was resampled from.
        self.source_index = source
        self.widths = w
        nxt = np.roll(pts, -1, axis=0)
        seg = nxt - pts
        seg_len = np.hypot(seg[:, 0], seg[:, 1])
        if np.any(seg_len < 1e-9):
            raise ValueError("the track centerline has repeated points")
        self.segment_lengths = seg_len
        self.s = np.concatenate(([0.0], np.cumsum(seg_len)[:-1]))
        self.length = float(seg_len.sum())
        # Vertex tangent: direction of the chord from the previous to the next point.
        chord = nxt - np.roll(pts, 1, axis=0)
        self.headings = np.arctan2(chord[:, 1], chord[:, 0])
        # Curvature: turning of the tangent over +-CURVATURE_BASELINE of arc, so that the
        # small kinks where highway-env's lanes meet do not read as hairpins.
        k = max(1, round(CURVATURE_BASELINE / MAX_SPACING))
        unwrapped = np.unwrap(self.headings)
        turn = np.roll(unwrapped, -k) - np.roll(unwrapped, k)
        turn = (turn + np.pi) % (2 * np.pi) - np.pi
        arc = np.roll(self.s, -k) - np.roll(self.s, k)
        arc = np.where(arc <= 0, arc + self.length, arc)
        self.curvature = turn / arc
        self.is_curve = np.abs(self.curvature) > CURVE_THRESHOLD
        normal = np.stack([-np.sin(self.headings), np.cos(self.headings)], axis=1)
        half = (w / 2.0)[:, None]
        self.left_edge = pts + normal * half
        self.right_edge = pts - normal * half
        # Scalar copies for the per-step projection (list indexing beats numpy there).
        self._x = pts[:, 0].tolist()
        self._y = pts[:, 1].tolist()
        self._dx = seg[:, 0].tolist()
        self._dy = seg[:, 1].tolist()
        self._len = seg_len.tolist()
        self._s = self.s.tolist()
        self._psi = self.headings.tolist()
        self._half = (w / 2.0).tolist()
        self._n = len(pts)
        self.rays = EdgeSegments(self)

    def __len__(self) -> int:
        return self._n

    def index_at(self, s: float) -> int:
        """Index of the segment containing arc length ``s`` (taken modulo length)."""
        return bisect_right(self._s, s % self.length) - 1

    def pose_at(self, s: float, r: float = 0.0) -> tuple[float, float, float]:
        """Position (x, y) and tangent heading at arc length s and lateral offset r."""
        i = self.index_at(s)
        t = (s % self.length - self._s[i]) / self._len[i]
        x = self._x[i] + t * self._dx[i]
        y = self._y[i] + t * self._dy[i]
        psi = self._heading_between(i, t)
        return x - r * math.sin(psi), y + r * math.cos(psi), psi

    def curvature_at(self, s: float) -> float:
        return float(self.curvature[self.index_at(s)])

    def _heading_between(self, i: int, t: float) -> float:
        j = i + 1 if i + 1 < self._n else 0
        a = self._psi[i]
        return wrap_angle(a + t * wrap_angle(self._psi[j] - a))

    def _dist2(self, i: int, x: float, y: float) -> float:
        dx = x - self._x[i]
        dy = y - self._y[i]
        return dx * dx + dy * dy

    def project(self, x: float, y: float, hint: int | None = None) -> Projection:
        """Project (x, y) onto the axis, searching from ``hint`` (a previous index)."""
        n = self._n
        if hint is None:
            i = self._global_nearest(x, y)
        else:
            i = self._walk(hint % n, x, y)
            # A walk that ends far from the road may sit in a local minimum of a
            # hairpin: confirm with the global search (rare: only far off the track).
            if self._dist2(i, x, y) > (3.0 * self._half[i] + 10.0) ** 2:
                i = self._global_nearest(x, y)
        best = None
        for k in (i - 1 if i > 0 else n - 1, i):
            dx, dy, seg_len = self._dx[k], self._dy[k], self._len[k]
            px, py = x - self._x[k], y - self._y[k]
            t = (px * dx + py * dy) / (seg_len * seg_len)
            t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
            ex, ey = px - t * dx, py - t * dy
            d2 = ex * ex + ey * ey
            if best is None or d2 < best[0]:
                best = (d2, k, t, (dx * py - dy * px) / seg_len)
        assert best is not None  # the track has segments
        _, k, t, r = best
        s = self._s[k] + t * self._len[k]
        if s >= self.length:
            s -= self.length
        j = k + 1 if k + 1 < n else 0
        half = self._half[k] + t * (self._half[j] - self._half[k])
        return Projection(s, r, k, self._heading_between(k, t), half)

    def _walk(self, i: int, x: float, y: float) -> int:
        n = self._n
        d = self._dist2(i, x, y)
        for step in (1, -1):
            while True:
                j = (i + step) % n
                dj = self._dist2(j, x, y)
                if dj >= d:
                    break
                i, d = j, dj
        return i

    def _global_nearest(self, x: float, y: float) -> int:
        d = (self.points[:, 0] - x) ** 2 + (self.points[:, 1] - y) ** 2
        return int(np.argmin(d))

    def progress(self, s_from: float, s_to: float) -> float:
        """Signed arc length driven from s_from to s_to, across the start line."""
        d = s_to - s_from
        half = self.length / 2.0
        if d > half:
            d -= self.length
        elif d < -half:
            d += self.length
        return d

    def summary(self) -> dict[str, float]:
        """Length, curvature extremes and share of curves, for listings."""
        radii = 1.0 / np.abs(self.curvature[self.is_curve]) if self.is_curve.any() else []
        return {
            "length_m": self.length,
            "width_m": float(self.widths.mean()),
            "curve_share": float(self.segment_lengths[self.is_curve].sum() / self.length),
            "min_radius_m": float(np.min(radii)) if len(radii) else math.inf,
        }


class EdgeSegments:
    """The two road edges as simplified segments, for ray casting.

    Edges are simplified (Douglas-Peucker, ``EDGE_TOLERANCE``) so that a straight edge
    is one segment: a curve of radius R needs one segment every ~2*sqrt(2*R*tol) m.
    Segments keep the order of their edge, and ``first_segment`` maps a centerline
    index to the segment beside it, so a cast starts next to the car and can skip
    every segment farther than the nearest hit found so far.
    """

    def __init__(self, track: Track) -> None:
        starts: list[np.ndarray] = []
        ends: list[np.ndarray] = []
        firsts: list[np.ndarray] = []
        for edge in (track.left_edge, track.right_edge):
            keep = _simplify_closed(edge, EDGE_TOLERANCE)
            offset = len(starts)
            for a, b in zip(keep, keep[1:] + keep[:1], strict=True):
                starts.append(edge[a])
                ends.append(edge[b])
            seg = np.searchsorted(np.asarray(keep), np.arange(len(edge)), side="right") - 1
            firsts.append(offset + seg)
            if offset == 0:
                self._n_left = len(starts)
        start = np.asarray(starts)
        delta = np.asarray(ends) - start
        self.start = start
        self.delta = delta
        self._sx = np.ascontiguousarray(start[:, 0])
        self._sy = np.ascontiguousarray(start[:, 1])
        self._dx = np.ascontiguousarray(delta[:, 0])
        self._dy = np.ascontiguousarray(delta[:, 1])
        self._half = 0.5 * np.hypot(self._dx, self._dy)
        self._first_left = firsts[0].tolist()
        self._first_right = firsts[1].tolist()

    def __len__(self) -> int:
        return len(self.start)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """The segments for compiled code (:mod:`lkbench.fast`): a (5, m) array of
        start x, start y, delta x, delta y and half length; the segment beside each
        centerline index on the left and on the right edge; the left edge's count."""
        edges = np.ascontiguousarray(np.stack([self._sx, self._sy, self._dx, self._dy, self._half]))
        first = (np.asarray(self._first_left), np.asarray(self._first_right))
        return edges, first[0].astype(np.int64), first[1].astype(np.int64), self._n_left

    def cast(
        self,
        x: float,
        y: float,
        index: int,
        ux: np.ndarray,
        uy: np.ndarray,
        max_range: float,
        out: np.ndarray,
    ) -> np.ndarray:
        """Fill ``out`` with the distance along each unit direction to the first edge.

        ``index`` is the centerline index the car projects onto.
        """
        cast_rays(
            x,
            y,
            ux,
            uy,
            self._sx,
            self._sy,
            self._dx,
            self._dy,
            self._half,
            self._n_left,
            self._first_left[index],
            self._first_right[index],
            max_range,
            out,
        )
        return out


def polyline_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length at each vertex of an open polyline (starts at 0)."""
    seg = np.hypot(*np.diff(points, axis=0).T)
    return np.concatenate(([0.0], np.cumsum(seg)))


def sample_polyline(points: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Points at fractions (0..1) of an open polyline's length."""
    s = polyline_length(points)
    at = np.asarray(fractions) * s[-1]
    return np.stack([np.interp(at, s, points[:, 0]), np.interp(at, s, points[:, 1])], axis=1)


def offset_polyline(points: np.ndarray, distance: float) -> np.ndarray:
    """An open polyline shifted ``distance`` metres to its left (negative: right).

    Each vertex moves along the mean of its neighbouring segments' left normals.
    """
    d = np.diff(points, axis=0)
    d /= np.hypot(d[:, 0], d[:, 1])[:, None]
    normals = np.stack([-d[:, 1], d[:, 0]], axis=1)
    vertex = np.vstack([normals[:1], (normals[:-1] + normals[1:]) / 2.0, normals[-1:]])
    vertex /= np.hypot(vertex[:, 0], vertex[:, 1])[:, None]
    return points + distance * vertex


def track_from_edges(
    edges: list[tuple[np.ndarray, np.ndarray]], sample_step: float = 0.5
) -> tuple[Track, np.ndarray]:
    """A closed Track from the right and left boundaries of the pieces of a loop.

    Every simulator describes a lap as consecutive pieces (highway-env edges, SUMO
    edges), each with a right and a left road boundary (open polylines in driving
    order). Both boundaries are sampled at the same fractions of their lengths (inner
    and outer lanes of a curve differ in length) and the axis is their midpoint.
    Samples that would step backwards, where consecutive pieces overlap or leave a
    junction's gap, are dropped. Returns the Track and, per centerline point, the
    index of the piece it lies on.
    """
    points: list[np.ndarray] = []
    widths: list[float] = []
    piece: list[int] = []
    for k, (right, left) in enumerate(edges):
        length = max(polyline_length(right)[-1], polyline_length(left)[-1])
        n = max(2, math.ceil(length / sample_step))
        fractions = np.arange(n) / n
        rs, ls = sample_polyline(right, fractions), sample_polyline(left, fractions)
        ahead = sample_polyline(right, np.minimum(fractions + 0.5 / n, 1.0)) - rs
        for r, lft, a in zip(rs, ls, ahead, strict=True):
            mid = (r + lft) / 2.0
            if points and _behind(points[-1], mid, a):
                continue
            points.append(mid)
            widths.append(float(np.hypot(*(lft - r))))
            piece.append(k)
    first_dir = points[1] - points[0]
    while len(points) > 2 and _behind(points[-1], points[0], first_dir):
        points.pop()
        widths.pop()
        piece.pop()
    track = Track(np.array(points), np.array(widths))
    return track, np.asarray(piece)[track.source_index]


def _behind(last: np.ndarray, point: np.ndarray, direction: np.ndarray) -> bool:
    """Whether ``point`` is less than 5 cm ahead of ``last`` along ``direction``."""
    norm = math.hypot(direction[0], direction[1])
    d = point - last
    return (d[0] * direction[0] + d[1] * direction[1]) < 0.05 * norm


def _resample_closed(
    pts: np.ndarray, widths: np.ndarray, spacing: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Insert points so that consecutive points are at most ``spacing`` apart.

    Returns the points, their widths and the input index each one came from.
    """
    nxt = np.roll(pts, -1, axis=0)
    wnxt = np.roll(widths, -1)
    seg_len = np.linalg.norm(nxt - pts, axis=1)
    counts = np.maximum(1, np.ceil(seg_len / spacing).astype(int))
    source = np.repeat(np.arange(len(pts)), counts)
    t = (np.arange(len(source)) - np.repeat(np.cumsum(counts) - counts, counts)) / counts[source]
    out_p = pts[source] + t[:, None] * (nxt[source] - pts[source])
    out_w = widths[source] + t * (wnxt[source] - widths[source])
    return out_p, out_w, source


def _simplify_closed(points: np.ndarray, tol: float) -> list[int]:
    """Indices kept by Douglas-Peucker on a closed polyline (always keeps index 0)."""
    n = len(points)
    far = int(np.argmax(np.linalg.norm(points - points[0], axis=1)))
    keep = {0, far}
    stack = [(0, far), (far, n)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        p, q = points[a], points[b % n]
        idx = np.arange(a + 1, b)
        d = q - p
        norm = math.hypot(d[0], d[1])
        rel = points[idx % n] - p
        if norm < 1e-12:
            dist = np.hypot(rel[:, 0], rel[:, 1])
        else:
            dist = np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0]) / norm
        k = int(np.argmax(dist))
        if dist[k] > tol:
            m = int(idx[k])
            keep.add(m % n)
            stack.extend([(a, m), (m, b)])
    return sorted(keep)
