"""Compiled inner loops (numba) for the per-step sensors.

Ray casting 19 beams against a few hundred edge segments is ~8,000 segment tests per
step: ~80 us as numpy array expressions (temporaries dominate), ~30 us compiled in
array order, and a few us when segments are visited outwards from the car, so that a
beam stops as soon as nothing left to visit can be nearer than its hit. Compiled
once per machine and cached beside this file.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def cast_rays(
    x: float,
    y: float,
    ux: np.ndarray,
    uy: np.ndarray,
    sx: np.ndarray,
    sy: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    half: np.ndarray,
    n_left: int,
    first_left: int,
    first_right: int,
    max_range: float,
    out: np.ndarray,
) -> None:
    """Distance from (x, y) along each unit direction to the nearest segment.

    Segment j runs from (sx[j], sy[j]) to (sx[j] + dx[j], sy[j] + dy[j]) and has half
    length half[j]; segments [0, n_left) are the left edge, the rest the right edge,
    each in driving order; ``first_*`` are the segments beside the car. Beams that hit
    nothing within ``max_range`` read it.
    """
    m = sx.shape[0]
    # Lower bound of the distance from the car to each segment (centre minus half).
    near = np.empty(m)
    for j in range(m):
        cx = sx[j] + 0.5 * dx[j] - x
        cy = sy[j] + 0.5 * dy[j] - y
        near[j] = math.sqrt(cx * cx + cy * cy) - half[j]
    # Visit order: both edges at once, outwards from the car in both directions
    # (offsets 0, -1, +1, -2, +2...), so the far side of the lap comes last; and the
    # smallest lower bound of everything still to visit, to stop a beam early.
    n_right = m - n_left
    order = np.empty(m, dtype=np.int64)
    p = 0
    for i in range(max(n_left, n_right)):
        offset = (i + 1) // 2 if i % 2 == 0 else -((i + 1) // 2)
        if i < n_left:
            order[p] = (first_left + offset) % n_left
            p += 1
        if i < n_right:
            order[p] = n_left + (first_right - n_left + offset) % n_right
            p += 1
    rest = np.empty(m)
    low = np.inf
    for q in range(m - 1, -1, -1):
        low = min(low, near[order[q]])
        rest[q] = low
    for k in range(ux.shape[0]):
        best = max_range
        a = ux[k]
        b = uy[k]
        for q in range(m):
            if rest[q] >= best:
                break  # nothing left to visit can be nearer than the hit found
            j = order[q]
            if near[j] >= best:
                continue
            den = a * dy[j] - b * dx[j]
            if den == 0.0:
                continue
            qx = sx[j] - x
            qy = sy[j] - y
            t = (qx * dy[j] - qy * dx[j]) / den
            if t <= 0.0 or t >= best:
                continue
            u = (qx * b - qy * a) / den
            if 0.0 <= u <= 1.0:
                best = t
        out[k] = best
