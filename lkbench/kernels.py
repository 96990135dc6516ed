"""Compiled inner loops (numba) for the per-step sensors.

Ray casting 19 beams against a few hundred edge segments is ~8,000 segment tests per
step: ~80 us as numpy array expressions (temporaries dominate), ~30 us compiled, and
less when both edges are walked from the car outwards so that, once a beam has hit,
every farther segment is skipped by one comparison. Compiled once per machine and
cached beside this file.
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
    each in driving order. Both edges are walked circularly from ``first_*`` (the
    segments beside the car). Beams that hit nothing within ``max_range`` read it.
    """
    m = sx.shape[0]
    # Lower bound of the distance from the car to each segment (centre minus half).
    near = np.empty(m)
    for j in range(m):
        cx = sx[j] + 0.5 * dx[j] - x
        cy = sy[j] + 0.5 * dy[j] - y
        near[j] = math.sqrt(cx * cx + cy * cy) - half[j]
    n_right = m - n_left
    steps = max(n_left, n_right)
    for k in range(ux.shape[0]):
        best = max_range
        a = ux[k]
        b = uy[k]
        # Walk both edges outwards from the car at once: the nearest hit, on either
        # side, is found in the first few segments, and the rest are then skipped.
        for step in range(steps):
            for edge in range(2):
                if edge == 0:
                    if step >= n_left:
                        continue
                    j = (first_left + step) % n_left
                else:
                    if step >= n_right:
                        continue
                    j = n_left + (first_right - n_left + step) % n_right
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
