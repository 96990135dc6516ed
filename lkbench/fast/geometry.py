"""The Track's geometry for compiled code: its ``index_at``, ``pose_at`` and lane
centres as functions of the arrays :class:`lkbench.fast.env.FastVecEnv` compiles it to
(rows of ``tr``: points x, y, segment dx, dy, segment lengths, arc lengths, headings,
half widths, curvature, curve flags, the road edge's start and length)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def wrap_angle(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, nogil=True)
def index_at(ts: np.ndarray, length: float, s: float) -> int:
    """The Track's ``index_at``: the segment containing arc length s."""
    return int(np.searchsorted(ts, s % length, side="right")) - 1


@njit(cache=True, nogil=True)
def heading_between(psi: np.ndarray, i: int, t: float) -> float:
    j = i + 1 if i + 1 < psi.shape[0] else 0
    a = psi[i]
    return wrap_angle(a + t * wrap_angle(psi[j] - a))


@njit(cache=True, nogil=True)
def pose_at(tx, ty, tdx, tdy, tlen, ts, psi, length, s, r):
    """The Track's ``pose_at``: (x, y, heading) at arc length s and offset r."""
    i = index_at(ts, length, s)
    t = (s % length - ts[i]) / tlen[i]
    x = tx[i] + t * tdx[i]
    y = ty[i] + t * tdy[i]
    h = heading_between(psi, i, t)
    return x - r * math.sin(h), y + r * math.cos(h), h


@njit(cache=True, nogil=True)
def lane_offset(ts, widths, length, lanes, s, lane):
    """``BackendBase.lane_offset``: the centre of lane ``lane`` at s, left of the axis."""
    hw = widths[index_at(ts, length, s)] / 2.0
    return -hw + (lane + 0.5) * (2.0 * hw / lanes)


@njit(cache=True, nogil=True)
def _dist2(tx, ty, i, x, y):
    dx = x - tx[i]
    dy = y - ty[i]
    return dx * dx + dy * dy


@njit(cache=True, nogil=True)
def project(tx, ty, tdx, tdy, tlen, ts, psi, half, length, x, y, hint):
    """The Track's ``project`` (hint < 0: the global search): (s, r, k, heading, half)."""
    n = tx.shape[0]
    if hint < 0:
        i = _global_nearest(tx, ty, x, y)
    else:
        i = hint % n
        d = _dist2(tx, ty, i, x, y)
        for step in (1, -1):
            while True:
                j = (i + step) % n
                dj = _dist2(tx, ty, j, x, y)
                if dj >= d:
                    break
                i, d = j, dj
        if _dist2(tx, ty, i, x, y) > (3.0 * half[i] + 10.0) ** 2:
            i = _global_nearest(tx, ty, x, y)
    best_d2, best_k, best_t, best_r = math.inf, 0, 0.0, 0.0
    for k in (i - 1 if i > 0 else n - 1, i):
        dx, dy, seg = tdx[k], tdy[k], tlen[k]
        px, py = x - tx[k], y - ty[k]
        t = (px * dx + py * dy) / (seg * seg)
        t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
        ex, ey = px - t * dx, py - t * dy
        d2 = ex * ex + ey * ey
        if d2 < best_d2:
            best_d2, best_k, best_t, best_r = d2, k, t, (dx * py - dy * px) / seg
    k, t = best_k, best_t
    s = ts[k] + t * tlen[k]
    if s >= length:
        s -= length
    j = k + 1 if k + 1 < n else 0
    hw = half[k] + t * (half[j] - half[k])
    return s, best_r, k, heading_between(psi, k, t), hw


@njit(cache=True, nogil=True)
def _global_nearest(tx, ty, x, y):
    best, best_d = 0, math.inf
    for i in range(tx.shape[0]):
        d = (tx[i] - x) ** 2 + (ty[i] - y) ** 2
        if d < best_d:
            best, best_d = i, d
    return best
