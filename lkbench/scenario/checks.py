"""The checks of meaning of a scenario: what a valid XML file can still get wrong (the
track does not close, a curve too tight for the road, an ego lane that does not exist,
a step limit too short for the learned laps...), one :class:`Problem` each.

The one module of the scenario layer that asks a simulator backend (for the lane count
and lap length of a track it compiles: :func:`lkbench.backends.track_facts`).
"""

from __future__ import annotations

import math

from lkbench.backends import track_facts
from lkbench.core.errors import Problem
from lkbench.world.dynamics import VehicleModel
from lkbench.world.segments import axis_length, closing_gap, smallest_radius, trace
from lkbench.world.spec import (
    FEATURE_SET_NAMES,
    HighwayRoadTrack,
    Scenario,
    SegmentTrack,
    SumoTrack,
    beams_problem,
)

#: A segment track closes when its end is this close to its start (m, degrees).
CLOSING_TOLERANCE_M = 0.5
CLOSING_TOLERANCE_DEG = 1.0


def lanes_and_lap(scenario: Scenario) -> tuple[int | None, float | None]:
    """Lane count and lap length (m) of the track axis, each None while unknown before
    a simulation: a segment track says both itself; any other track is asked of its
    backend (:func:`lkbench.backends.track_facts`), the one place that knows it."""
    track = scenario.track
    if isinstance(track, SegmentTrack):
        return track.lanes, axis_length(track.segments)
    return track_facts(scenario)


def check_meaning(scenario: Scenario, lines: dict[str, int] | None = None) -> list[Problem]:
    """Everything wrong with a scenario's meaning, one Problem each."""
    lines = lines or {}
    file = scenario.source or "<scenario>"
    problems: list[Problem] = []

    def report(where: str, message: str) -> None:
        problems.append(Problem(file, lines.get(where, 0), message))

    track = scenario.track
    if isinstance(track, SumoTrack) and scenario.backend != "sumo":
        report("track", 'a <sumo> track needs backend="sumo"')
    if isinstance(track, HighwayRoadTrack) and scenario.backend != "highway":
        report("track", 'a <highwayRoad> track needs backend="highway"')
    if isinstance(track, SumoTrack):
        for role, name in (
            ("nodes", track.nodes),
            ("edges", track.edges),
            ("connections", track.connections),
        ):
            if name and not (scenario.directory / name).is_file():
                report("track", f"{role} file {name!r} not found beside the scenario file")
    if isinstance(track, SegmentTrack):
        problems.extend(_check_segments(track, file, lines))

    lanes, length = None, None
    try:
        lanes, length = lanes_and_lap(scenario)
    except ValueError as err:  # a highway-env road that does not take that many lanes
        report("track", str(err))

    opp = scenario.opponents
    if opp.min_speed > opp.max_speed:
        report("opponents", f"opponents minSpeed {opp.min_speed} is above maxSpeed {opp.max_speed}")
    if lanes is not None and scenario.ego.lane >= lanes:
        report(
            "ego", f"ego lane {scenario.ego.lane} does not exist: the road has lanes 0..{lanes - 1}"
        )
    if length is not None and scenario.ego.start >= length:
        report("ego", f"ego start {scenario.ego.start} m is beyond the lap of {length:.1f} m")

    ep = scenario.episode
    if ep.simulation_frequency % ep.policy_frequency:
        report(
            "episode",
            f"policyFrequency {ep.policy_frequency} must divide "
            f"simulationFrequency {ep.simulation_frequency}",
        )
    elif length is not None:
        seconds = ep.max_steps / ep.policy_frequency
        needed = ep.learned_laps * length / seconds
        top = VehicleModel(scenario.vehicle).top_speed()
        if needed > top:
            report(
                "episode",
                f"maxSteps {ep.max_steps} ({seconds:.0f} s at "
                f"{ep.policy_frequency} Hz) cannot allow learnedLaps {ep.learned_laps} of "
                f"{length:.0f} m: that needs {needed:.1f} m/s on average, above the car's "
                f"top speed of {top:.1f} m/s",
            )
    if scenario.sensors.features not in FEATURE_SET_NAMES:
        report(
            "sensors",
            f"unknown feature set {scenario.sensors.features!r}; choose one of "
            f"{', '.join(FEATURE_SET_NAMES)}",
        )
    beams = beams_problem(scenario.sensors.beams_deg)
    if beams:
        report("sensors", f"sensors beams: {beams}")
    return problems


def _check_segments(track: SegmentTrack, file: str, lines: dict[str, int]) -> list[Problem]:
    problems = []
    half = track.width / 2.0
    for i, seg in enumerate(track.segments):
        radius = smallest_radius(seg)
        inner = radius - half
        if inner < track.lane_width:
            problems.append(
                Problem(
                    file,
                    lines.get(f"segment{i}", 0),
                    f"radius {radius:g} m is too tight for a {track.width:g} m road: its "
                    f"inner edge (radius {inner:g} m) must keep at least a lane width "
                    f"({track.lane_width:g} m); use a radius of at least "
                    f"{half + track.lane_width:g} m",
                )
            )
    gap_m, gap_deg = closing_gap(track.segments)
    end = trace(track.segments)[-1]
    turn = math.degrees((end.heading + math.pi) % (2 * math.pi) - math.pi)
    if gap_m > CLOSING_TOLERANCE_M or gap_deg > CLOSING_TOLERANCE_DEG:
        problems.append(
            Problem(
                file,
                lines.get("track", 0),
                f"the track does not close: the last segment ends {gap_m:.2f} m and "
                f"{gap_deg:.2f} degrees from the start (at dx {end.x:+.2f} m, dy "
                f"{end.y:+.2f} m, heading {turn:+.2f} degrees from the start, which is at "
                f"the origin heading +x; tolerance {CLOSING_TOLERANCE_M} m, "
                f"{CLOSING_TOLERANCE_DEG} degree)",
            )
        )
    return problems
