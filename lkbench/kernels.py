"""Compiled inner loops (numba) for the per-step sensors.

Ray casting 19 beams against a few hundred edge segments is ~8,000 segment tests per
step: ~80 us as numpy array expressions (temporaries dominate), ~10 us compiled. The
kernels are compiled once per machine and cached beside this file.
"""

from __future__ import annotations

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
    max_range: float,
    out: np.ndarray,
) -> None:
    """Distance from (x, y) along each unit direction to the nearest segment.

    Segment j runs from (sx[j], sy[j]) to (sx[j] + dx[j], sy[j] + dy[j]); beams that
    hit nothing within ``max_range`` read ``max_range``.
    """
    for k in range(ux.shape[0]):
        best = max_range
        a = ux[k]
        b = uy[k]
        for j in range(sx.shape[0]):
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
