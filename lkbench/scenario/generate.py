"""Procedural tracks: ``lkbench scenario generate --seed N --difficulty D``.

A generated track is a segment scenario (docs/scenario-format.md) like a hand-written
one, deterministic in (seed, difficulty): the same call writes the same file, on any
machine. It is built closed, not searched for:

1. draw the curves: their number, radius and turning angle from the difficulty's
   bands; positive turns summing to 360 degrees (the loop runs counter-clockwise),
   plus S-bends (a right and a left curve of the same angle, whose turns cancel);
   with clothoid transitions in and out of each curve where the difficulty has them;
2. put a straight between every two curves, each of a random length in the band;
3. choose two straights of clearly different headings and solve the 2x2 linear
   system that makes the loop end where it began: the end point is linear in the
   straights' lengths (each adds its length times its heading's unit vector), the
   curves' share is fixed;
4. accept the result when both solved lengths lie in the band, the road never comes
   back near itself (any two points of the axis more than three road widths apart
   along it stay at least a road width plus a margin apart in the plane), and the
   scenario checks pass (radii against the road width, the step limit against the
   learned laps); otherwise draw again (from the same seed's stream: still
   deterministic).

The radius bands stop at 90 m: in longer, faster curves the centerline reference
driver's counter-steer against body slip makes it run wide on the dynamic car (every
one of 12 tracks with radii of 60-150 m left the road, none of 12 with 45-90 m), and a
generated track must be one the reference drivers lap.

Difficulty is measured, not only named (:func:`track_properties`): the tightest
radius, the share of the lap in curves, and the largest curvature change per metre;
the bands below bound them. The properties go in the scenario's description.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np

from lkbench.core.errors import InputError
from lkbench.scenario.checks import check_meaning
from lkbench.world.segments import (
    CLOTHOID_STEP,
    Arc,
    Clothoid,
    Pose,
    Segment,
    Straight,
    advance,
    arc_centre,
    arc_point,
    axis_length,
    closing_gap,
    clothoid_points,
    trace,
)
from lkbench.world.spec import EgoStart, EpisodeSpec, OpponentSpec, Scenario, SegmentTrack


@dataclass(frozen=True)
class Difficulty:
    """The bands a difficulty draws from."""

    radius: tuple[float, float]
    """Curve radii (m, of the road axis)."""
    curves: tuple[int, int]
    """Curves that turn the loop (S-bends come on top)."""
    s_bends: tuple[int, int]
    straight: tuple[float, float]
    """Straight lengths (m)."""
    clothoid: float
    """Length (m) of the transitions in and out of a curve; 0: none (curvature jumps)."""


DIFFICULTIES: dict[str, Difficulty] = {
    "easy": Difficulty((45.0, 90.0), (4, 6), (0, 0), (30.0, 150.0), 30.0),
    "medium": Difficulty((30.0, 80.0), (5, 8), (0, 1), (25.0, 150.0), 20.0),
    "hard": Difficulty((18.0, 45.0), (6, 10), (1, 2), (15.0, 100.0), 0.0),
}
#: Lanes and lane width of a generated road.
LANES, LANE_WIDTH = 2, 4.0
#: Average speed (m/s) the step limit allows for the learned laps (a slow learner's).
PLANNING_SPEED = 10.0
#: Clearance (m) beyond a road width that two non-neighbouring parts keep.
CLEARANCE = 4.0
MAX_ATTEMPTS = 2000


@dataclass(frozen=True)
class TrackProperties:
    """What makes a track hard, measured on its segments."""

    length_m: float
    tightest_radius_m: float
    curve_share: float
    """Share of the lap's length in arcs and clothoids."""
    max_curvature_change: float
    """Largest change of curvature per metre (1/m^2): at a curve's start without a
    clothoid it is a jump, counted over one metre."""

    def describe(self) -> str:
        return (
            f"{self.length_m:.0f} m a lap, tightest radius {self.tightest_radius_m:.0f} m, "
            f"{self.curve_share:.0%} in curves, curvature change up to "
            f"{self.max_curvature_change:.4f} 1/m^2"
        )


def generate(
    seed: int,
    difficulty: str = "medium",
    backend: str = "highway",
    opponents: int = 0,
    learned_laps: int = 10,
) -> Scenario:
    """The generated scenario of (seed, difficulty); InputError on an unknown
    difficulty, or (never seen in testing) no track in MAX_ATTEMPTS draws."""
    if difficulty not in DIFFICULTIES:
        raise InputError(f"difficulty: choose one of {', '.join(DIFFICULTIES)}, not {difficulty!r}")
    if seed < 0:
        raise InputError(f"--seed must be 0 or more, not {seed}")
    band = DIFFICULTIES[difficulty]
    digest = hashlib.sha256(f"lkbench-track {difficulty} {seed}".encode()).digest()
    rng = np.random.default_rng(int.from_bytes(digest[:8], "little"))
    for _ in range(MAX_ATTEMPTS):
        segments = _closed_loop(rng, band)
        if segments is None or not _clear_of_itself(segments):
            continue
        scenario = _scenario(segments, seed, difficulty, backend, opponents, learned_laps)
        if not check_meaning(scenario):
            return scenario
    raise InputError(f"no {difficulty} track found for seed {seed} in {MAX_ATTEMPTS} draws")


def track_properties(segments: tuple[Segment, ...]) -> TrackProperties:
    """The measured difficulty of a segment loop (see :class:`TrackProperties`)."""
    length = axis_length(segments)
    curved = sum(s.radius * math.radians(s.angle) if isinstance(s, Arc) else s.length
                 for s in segments if not isinstance(s, Straight))  # fmt: skip
    radii = [s.radius for s in segments if isinstance(s, Arc)]
    change = 0.0
    curvatures = [_end_curvatures(s) for s in segments]
    for (k_in, k_out), seg in zip(curvatures, segments, strict=True):
        if isinstance(seg, Clothoid):
            change = max(change, abs(k_out - k_in) / seg.length)
    for (_, k_out), (k_in, _) in zip(curvatures, curvatures[1:] + curvatures[:1], strict=True):
        change = max(change, abs(k_in - k_out))  # a jump, over one metre
    return TrackProperties(length, min(radii, default=math.inf), curved / length, change)


def _end_curvatures(seg: Segment) -> tuple[float, float]:
    """Signed curvature (1/m, left positive) at a segment's start and end."""
    if isinstance(seg, Straight):
        return 0.0, 0.0
    sign = 1.0 if seg.turn == "left" else -1.0
    if isinstance(seg, Arc):
        return sign / seg.radius, sign / seg.radius
    k = [0.0 if math.isinf(r) else sign / r for r in (seg.start_radius, seg.end_radius)]
    return k[0], k[1]


def _curve(radius: float, degrees: float, turn: str, clothoid: float) -> list[Segment]:
    """A curve turning ``degrees``: an arc, eased in and out by clothoids if asked
    (each turns clothoid / (2 radius) radians, taken from the arc's angle)."""
    ease = min(clothoid, 0.4 * radius * math.radians(degrees))
    arc = degrees - math.degrees(ease / radius)
    if ease <= 0.0:
        return [Arc(round(radius, 3), round(degrees, 4), turn)]  # type: ignore[arg-type]
    return [
        Clothoid(round(ease, 3), math.inf, round(radius, 3), turn),  # type: ignore[arg-type]
        Arc(round(radius, 3), round(arc, 4), turn),  # type: ignore[arg-type]
        Clothoid(round(ease, 3), round(radius, 3), math.inf, turn),  # type: ignore[arg-type]
    ]


def _closed_loop(rng: np.random.Generator, band: Difficulty) -> tuple[Segment, ...] | None:
    """One draw: curves and straights, two straights solved to close the loop; None
    when the solved lengths fall outside the band."""
    n = int(rng.integers(band.curves[0], band.curves[1] + 1))
    shares = rng.dirichlet(np.full(n, 4.0))
    turns: list[tuple[float, str]] = [(360.0 * float(s), "left") for s in shares]
    for _ in range(int(rng.integers(band.s_bends[0], band.s_bends[1] + 1))):
        angle = float(rng.uniform(25.0, 50.0))
        at = int(rng.integers(0, len(turns) + 1))
        turns[at:at] = [(angle, "right"), (angle, "left")]
    if any(angle < 10.0 for angle, _ in turns):
        return None  # a curve of a few degrees is a kink, not a curve
    pieces: list[list[Segment]] = []
    for angle, turn in turns:
        radius = float(rng.uniform(*band.radius))
        pieces.append([Straight(round(float(rng.uniform(*band.straight)), 3))])
        pieces.append(_curve(radius, angle, turn, band.clothoid))
    straights = list(range(0, len(pieces), 2))
    order = rng.permutation(len(straights))
    for a, b in ((straights[i], straights[j]) for i in order for j in order if i < j):
        solved = _solve(pieces, a, b)
        if solved is not None and all(
            band.straight[0] <= x <= 2 * band.straight[1] for x in solved
        ):
            pieces[a], pieces[b] = [Straight(round(solved[0], 3))], [Straight(round(solved[1], 3))]
            segments = tuple(s for piece in pieces for s in piece)
            gap_m, gap_deg = closing_gap(segments)
            return segments if gap_m < 0.05 and gap_deg < 0.05 else None
    return None


def _solve(pieces: list[list[Segment]], a: int, b: int) -> tuple[float, float] | None:
    """Lengths of straights ``a`` and ``b`` that close the loop (None: parallel)."""
    trial = [list(p) for p in pieces]
    trial[a], trial[b] = [Straight(0.0)], [Straight(0.0)]
    flat = tuple(s for piece in trial for s in piece)
    poses = trace(flat)
    starts = np.cumsum([0] + [len(p) for p in trial])
    ua = np.array([math.cos(poses[starts[a]].heading), math.sin(poses[starts[a]].heading)])
    ub = np.array([math.cos(poses[starts[b]].heading), math.sin(poses[starts[b]].heading)])
    matrix = np.column_stack([ua, ub])
    if abs(np.linalg.det(matrix)) < 0.3:
        return None
    end = poses[-1]
    x = np.linalg.solve(matrix, -np.array([end.x, end.y]))
    return float(x[0]), float(x[1])


def _clear_of_itself(segments: tuple[Segment, ...]) -> bool:
    """No two parts of the road, far apart along it, come within a road width plus
    CLEARANCE of each other (a crossing or a touching loop)."""
    s, points = _axis_points(segments, step=2.0)
    length = axis_length(segments)
    width = LANES * LANE_WIDTH
    apart = np.abs(s[:, None] - s[None, :])
    apart = np.minimum(apart, length - apart)
    far = apart > 3.0 * width + math.pi * width
    distance = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    return bool(np.all(distance[far] > width + CLEARANCE))


def _axis_points(segments: tuple[Segment, ...], step: float) -> tuple[np.ndarray, np.ndarray]:
    """Points along the road axis about ``step`` metres apart, and their arc lengths."""
    pose, travelled = Pose(0.0, 0.0, 0.0), 0.0
    s_values: list[float] = []
    points: list[tuple[float, float]] = []
    for seg in segments:
        if isinstance(seg, Straight):
            n = max(1, math.ceil(seg.length / step))
            c, si = math.cos(pose.heading), math.sin(pose.heading)
            for k in range(n):
                d = seg.length * k / n
                points.append((pose.x + d * c, pose.y + d * si))
                s_values.append(travelled + d)
            travelled += seg.length
        elif isinstance(seg, Arc):
            span = seg.radius * math.radians(seg.angle)
            n = max(1, math.ceil(span / step))
            centre = arc_centre(seg, pose)
            sign = 1.0 if seg.turn == "left" else -1.0
            for k in range(n):
                heading = pose.heading + sign * math.radians(seg.angle) * k / n
                points.append(arc_point(seg, centre, heading))
                s_values.append(travelled + span * k / n)
            travelled += span
        else:
            pts, _ = clothoid_points(seg, pose)
            every = max(1, round(step / CLOTHOID_STEP))
            for k in range(0, len(pts) - 1, every):
                points.append((float(pts[k, 0]), float(pts[k, 1])))
                s_values.append(travelled + seg.length * k / (len(pts) - 1))
            travelled += seg.length
        pose = advance(seg, pose)
    return np.array(s_values), np.array(points)


def _scenario(
    segments: tuple[Segment, ...],
    seed: int,
    difficulty: str,
    backend: str,
    opponents: int,
    learned_laps: int,
) -> Scenario:
    props = track_properties(segments)
    steps = math.ceil(learned_laps * props.length_m / PLANNING_SPEED / EpisodeSpec().policy_dt)
    return Scenario(
        name=f"gen-{difficulty}-{seed}" + ("" if backend == "highway" else f"-{backend}"),
        backend=backend,
        track=SegmentTrack(segments, LANES, LANE_WIDTH),
        opponents=OpponentSpec(count=opponents, min_speed=6.0, max_speed=9.0),
        ego=EgoStart(start=5.0, lane=0, speed=0.0),
        episode=EpisodeSpec(max_steps=max(3000, steps), learned_laps=learned_laps),
        description=f"Generated by lkbench scenario generate --seed {seed} --difficulty "
        f"{difficulty}: {props.describe()}.",
    )
