"""highway-env road networks by name, and the Track built from any of them.

highway-env's racetracks are built by methods of its env classes that only read
``self.config`` and ``self.np_random``; calling them on a small namespace gives the
exact shipped road without constructing (and paying for) a highway-env env.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from types import SimpleNamespace
from typing import Any

import numpy as np
from highway_env.road.lane import (
    AbstractLane,
    CircularLane,
    LineType,
    PolyLaneFixedWidth,
    SineLane,
    StraightLane,
)
from highway_env.road.road import RoadNetwork

from lkbench.world.segments import (
    Arc,
    Pose,
    Segment,
    Straight,
    arc_centre,
    clothoid_points,
    trace,
    turn_sign,
)
from lkbench.world.spec import HighwayRoadTrack, Scenario
from lkbench.world.track import Track, track_from_edges

EdgeKey = tuple[str, str]


@dataclass(frozen=True)
class HighwayRoad:
    """A closed highway-env road network and the loop of edges that forms the lap."""

    network: RoadNetwork
    loop: tuple[EdgeKey, ...]
    lane_count: int
    lane_width: float


def _from_racetrack_env(env_cls: Any, **config: object) -> RoadNetwork:
    full = env_cls.default_config()
    full.update(config)
    shim = SimpleNamespace(config=full, np_random=np.random.default_rng(0))
    env_cls._make_road(shim)
    return shim.road.network


def _loop_of(network: RoadNetwork) -> tuple[EdgeKey, ...]:
    """Follow the first successor of every node from the first node back to it."""
    start = next(iter(network.graph))
    loop, node = [], start
    while True:
        nxt = next(iter(network.graph[node]))
        loop.append((node, nxt))
        node = nxt
        if node == start:
            return tuple(loop)
        if len(loop) > len(network.graph):
            raise ValueError("the road network does not close into a loop")


def racetrack(lanes: int | None) -> HighwayRoad:
    from highway_env.envs.racetrack_env import RacetrackEnv

    _fixed_lanes("racetrack", lanes, 2)
    net = _from_racetrack_env(RacetrackEnv)
    return HighwayRoad(net, _loop_of(net), 2, 5.0)


def racetrack_large(lanes: int | None) -> HighwayRoad:
    from highway_env.envs.racetrack_env import RacetrackEnvLarge

    _fixed_lanes("racetrack-large", lanes, 3)
    net = _from_racetrack_env(RacetrackEnvLarge)
    return HighwayRoad(net, _loop_of(net), 3, 5.0)


def racetrack_oval(lanes: int | None) -> HighwayRoad:
    from highway_env.envs.racetrack_env import RacetrackEnvOval

    n = 3 if lanes is None else lanes
    net = _from_racetrack_env(RacetrackEnvOval, no_lanes=n, length=100)
    return HighwayRoad(net, _loop_of(net), n, 5.0)


def lane_keeping_loop(lanes: int | None) -> HighwayRoad:
    """A closed loop with sine-like curves: two wavy straights joined by half circles.

    The wavy straights (a cosine dip of 8 m, one period per 100 m, tangent to the half
    circles at both ends) make the car steer on every metre, as highway-env's
    lane-keeping-v0 does, while the half circles (radius 40 m) close the loop.
    """
    n = 2 if lanes is None else lanes
    width, length, radius = 4.0, 200.0, 40.0
    amplitude, pulsation = 4.0, 2 * math.pi / 100.0
    net = RoadNetwork()
    for k in range(n):
        lat = k * width
        lines = _line_types(k, n)
        net.add_lane(
            "a",
            "b",
            SineLane(
                [0, lat - amplitude],
                [length, lat - amplitude],
                amplitude,
                pulsation,
                math.pi / 2,
                width,
                lines,
            ),
        )
        net.add_lane(
            "b",
            "c",
            CircularLane(
                [length, radius],
                radius - lat,
                -math.pi / 2,
                math.pi / 2,
                clockwise=True,
                width=width,
                line_types=lines,
            ),
        )
        net.add_lane(
            "c",
            "d",
            SineLane(
                [length, 2 * radius - lat + amplitude],
                [0, 2 * radius - lat + amplitude],
                amplitude,
                pulsation,
                math.pi / 2,
                width,
                lines,
            ),
        )
        net.add_lane(
            "d",
            "a",
            CircularLane(
                [0, radius],
                radius - lat,
                math.pi / 2,
                3 * math.pi / 2,
                clockwise=True,
                width=width,
                line_types=lines,
            ),
        )
    return HighwayRoad(net, _loop_of(net), n, width)


def _line_types(k: int, n: int) -> tuple[LineType, LineType]:
    right = LineType.CONTINUOUS if k == 0 else LineType.STRIPED
    left = LineType.CONTINUOUS if k == n - 1 else LineType.NONE
    return right, left


def _fixed_lanes(name: str, lanes: int | None, fixed: int) -> None:
    if lanes is not None and lanes != fixed:
        raise ValueError(f"highway-env road {name!r} has {fixed} lanes, not {lanes}")


# --- segment tracks ------------------------------------------------------------------
# Every segment becomes one highway-env edge: StraightLane, CircularLane or, for a
# clothoid, PolyLaneFixedWidth through sampled points.


def _segment_lane(
    seg: Segment, pose: Pose, lateral: float, width: float, lines: tuple[LineType, LineType]
) -> AbstractLane:
    """The lane of a segment at ``lateral`` metres left of the axis."""
    c, s = math.cos(pose.heading), math.sin(pose.heading)
    nx, ny = -s, c  # left normal
    if isinstance(seg, Straight):
        start = (pose.x + lateral * nx, pose.y + lateral * ny)
        end = (start[0] + seg.length * c, start[1] + seg.length * s)
        return StraightLane(start, end, width=width, line_types=lines)
    if isinstance(seg, Arc):
        sign = turn_sign(seg.turn)
        center = arc_centre(seg, pose)
        # highway-env's "clockwise" is in screen coordinates (y down): a left turn in
        # mathematical coordinates has increasing phase, clockwise=True.
        start_phase = pose.heading - sign * math.pi / 2
        end_phase = start_phase + sign * math.radians(seg.angle)
        radius = seg.radius - sign * lateral
        return CircularLane(
            center, radius, start_phase, end_phase,
            clockwise=seg.turn == "left", width=width, line_types=lines,
        )  # fmt: skip
    pts, heads = clothoid_points(seg, pose)
    shifted = pts + lateral * np.stack([-np.sin(heads), np.cos(heads)], axis=1)
    return PolyLaneFixedWidth([tuple(p) for p in shifted], width=width, line_types=lines)


def compile_segments(segments: tuple[Segment, ...], lanes: int, lane_width: float) -> HighwayRoad:
    """A highway-env road network with one edge per segment, closed into a loop."""
    net = RoadNetwork()
    poses = trace(segments)
    n = len(segments)
    for i, seg in enumerate(segments):
        a, b = f"s{i}", f"s{(i + 1) % n}"
        for k in range(lanes):
            lateral = -lanes * lane_width / 2 + (k + 0.5) * lane_width
            lines = _line_types(k, lanes)
            net.add_lane(a, b, _segment_lane(seg, poses[i], lateral, lane_width, lines))
    loop = tuple((f"s{i}", f"s{(i + 1) % n}") for i in range(n))
    return HighwayRoad(net, loop, lanes, lane_width)


#: Named highway-env roads: name -> builder(lanes or None for the road's default).
HIGHWAY_ROADS: dict[str, Callable[[int | None], HighwayRoad]] = {
    "racetrack": racetrack,
    "racetrack-large": racetrack_large,
    "racetrack-oval": racetrack_oval,
    "lane-keeping": lane_keeping_loop,
}


@dataclass(frozen=True)
class RoadTrack:
    """A Track together with, per centerline point, the highway-env edge it lies on."""

    track: Track
    edge_of_point: tuple[EdgeKey, ...]


def track_from_road(road: HighwayRoad, sample_step: float = 0.5) -> RoadTrack:
    """The Track of a road: the midline between its outermost lane edges.

    The right boundary is lane 0 at lateral -w/2, the left one the last lane at +w/2
    (highway-env's lateral axis points left in mathematical coordinates).
    """
    pieces = []
    for a, b in road.loop:
        lanes = road.network.graph[a][b]
        pieces.append((_boundary(lanes[0], -1, sample_step), _boundary(lanes[-1], +1, sample_step)))
    track, piece = track_from_edges(pieces, sample_step)
    return RoadTrack(track, tuple(road.loop[k] for k in piece))


def _boundary(lane: AbstractLane, side: int, step: float) -> np.ndarray:
    """A lane's right (side -1) or left (+1) boundary as a polyline."""
    s = np.linspace(0.0, lane.length, max(2, math.ceil(lane.length / step) + 1))
    return np.array([lane.position(x, side * lane.width_at(x) / 2.0) for x in s], dtype=float)


@cache
def _named_road_facts(name: str, lanes: int | None) -> tuple[int, float]:
    road = HIGHWAY_ROADS[name](lanes)
    return road.lane_count, track_from_road(road).track.length


def track_facts(scenario: Scenario) -> tuple[int | None, float | None]:
    """(lanes, lap length) of a highway-env road for the scenario checks; a named road
    is built once per process for them (ValueError: a road that does not take that
    many lanes)."""
    track = scenario.track
    if isinstance(track, HighwayRoadTrack):
        return _named_road_facts(track.road, track.lanes)
    return None, None
