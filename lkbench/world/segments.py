"""Tracks built from segments: straights, arcs and clothoids (pure geometry).

The road axis starts at the origin heading +x; each segment continues it. A track is
closed when the last segment ends where the first began, heading the same way (the
scenario checks report the gap). ``lkbench.backends.highway_roads.compile_segments`` turns segments
into highway-env lanes; nothing here imports a simulator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from lkbench.core.errors import InputError

Turn = Literal["left", "right"]
#: Sampling step (m) of clothoids, for their pose and their highway-env polylines.
CLOTHOID_STEP = 0.5


def _check_turn(turn: str) -> None:
    """The Python API checks what the XSD checks in a file: a typo must not turn right."""
    if turn not in ("left", "right"):
        raise InputError(f"turn must be 'left' or 'right', got {turn!r}")


@dataclass(frozen=True)
class Straight:
    """A straight of ``length`` metres."""

    length: float


@dataclass(frozen=True)
class Arc:
    """A circular arc of ``radius`` metres (of the road axis) turning ``angle`` degrees."""

    radius: float
    angle: float
    turn: Turn

    def __post_init__(self) -> None:
        _check_turn(self.turn)


@dataclass(frozen=True)
class Clothoid:
    """A transition whose curvature changes linearly over ``length`` metres.

    Radii are of the road axis; ``math.inf`` is a straight (zero curvature), so a
    clothoid from inf to 50 eases a straight into a 50 m arc.
    """

    length: float
    start_radius: float
    end_radius: float
    turn: Turn

    def __post_init__(self) -> None:
        _check_turn(self.turn)


Segment = Straight | Arc | Clothoid


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    heading: float


def turn_sign(turn: Turn) -> float:
    return 1.0 if turn == "left" else -1.0


def _curvature(radius: float) -> float:
    return 0.0 if math.isinf(radius) else 1.0 / radius


def clothoid_points(seg: Clothoid, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
    """Axis points and headings along a clothoid (midpoint integration)."""
    n = max(2, math.ceil(seg.length / CLOTHOID_STEP))
    ds = seg.length / n
    k0, k1 = _curvature(seg.start_radius), _curvature(seg.end_radius)
    sign = turn_sign(seg.turn)
    x, y, psi = pose.x, pose.y, pose.heading
    pts, heads = [(x, y)], [psi]
    for i in range(n):
        k_mid = k0 + (k1 - k0) * (i + 0.5) / n
        psi_mid = psi + 0.5 * sign * k_mid * ds
        x += ds * math.cos(psi_mid)
        y += ds * math.sin(psi_mid)
        psi += sign * k_mid * ds
        pts.append((x, y))
        heads.append(psi)
    return np.array(pts), np.array(heads)


def arc_centre(seg: Arc, pose: Pose) -> tuple[float, float]:
    """The centre of an arc that starts at ``pose``: ``radius`` to the left of the
    heading for a left turn, to the right for a right one. Every compilation of a
    segment track (highway-env lanes, SUMO shapes) places arcs by this one formula."""
    sign = turn_sign(seg.turn)
    return (
        pose.x - sign * seg.radius * math.sin(pose.heading),
        pose.y + sign * seg.radius * math.cos(pose.heading),
    )


def arc_point(seg: Arc, centre: tuple[float, float], heading: float) -> tuple[float, float]:
    """The point of an arc (of centre ``centre``) where its tangent is ``heading``."""
    sign = turn_sign(seg.turn)
    return (
        centre[0] + sign * seg.radius * math.sin(heading),
        centre[1] - sign * seg.radius * math.cos(heading),
    )


def advance(seg: Segment, pose: Pose) -> Pose:
    """The pose at the end of a segment that starts at ``pose``."""
    c, s = math.cos(pose.heading), math.sin(pose.heading)
    if isinstance(seg, Straight):
        return Pose(pose.x + seg.length * c, pose.y + seg.length * s, pose.heading)
    if isinstance(seg, Arc):
        heading = pose.heading + turn_sign(seg.turn) * math.radians(seg.angle)
        return Pose(*arc_point(seg, arc_centre(seg, pose), heading), heading)
    pts, heads = clothoid_points(seg, pose)
    return Pose(float(pts[-1, 0]), float(pts[-1, 1]), float(heads[-1]))


def trace(segments: tuple[Segment, ...]) -> list[Pose]:
    """Poses at the start of every segment and at the end of the last one."""
    poses = [Pose(0.0, 0.0, 0.0)]
    for seg in segments:
        poses.append(advance(seg, poses[-1]))
    return poses


def closing_gap(segments: tuple[Segment, ...]) -> tuple[float, float]:
    """Distance (m) and heading difference (degrees) between the end and the start."""
    end = trace(segments)[-1]
    turn = (end.heading + math.pi) % (2 * math.pi) - math.pi
    return math.hypot(end.x, end.y), abs(math.degrees(turn))


def axis_length(segments: tuple[Segment, ...]) -> float:
    total = 0.0
    for seg in segments:
        if isinstance(seg, Arc):
            total += seg.radius * math.radians(seg.angle)
        else:
            total += seg.length
    return total


def smallest_radius(seg: Segment) -> float:
    if isinstance(seg, Arc):
        return seg.radius
    if isinstance(seg, Clothoid):
        return min(seg.start_radius, seg.end_radius)
    return math.inf
