"""highway-env backend: highway-env's road, IDM opponents, collisions and loop.

The ego is a highway-env ``Vehicle`` whose ``step`` integrates lkbench's vehicle model
(grip limit, engine, brakes) instead of highway-env's limitless kinematics. None of
highway-env's observation or action types are used: the env computes the SCR state
from the Track, which is ~100x cheaper than highway-env's OccupancyGrid.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from highway_env.road.road import Road
from highway_env.vehicle.behavior import IDMVehicle
from highway_env.vehicle.kinematics import Vehicle

from lkbench.backends.base import BackendBase, EgoReading, ego_reading
from lkbench.backends.highway_roads import (
    HIGHWAY_ROADS,
    HighwayRoad,
    RoadTrack,
    compile_segments,
    track_from_road,
)
from lkbench.core.errors import InputError
from lkbench.world.dynamics import VehicleModel, VehicleState
from lkbench.world.spec import HighwayRoadTrack, Scenario, SegmentTrack, TrackSpec


def build_road(track: TrackSpec) -> HighwayRoad:
    """The highway-env road of a scenario's track: a named road or compiled segments."""
    if isinstance(track, HighwayRoadTrack):
        return HIGHWAY_ROADS[track.road](track.lanes)
    if isinstance(track, SegmentTrack):
        return compile_segments(track.segments, track.lanes, track.lane_width)
    raise InputError("the highway backend drives <highwayRoad> and <segments> tracks only")


class EgoVehicle(Vehicle):
    """The ego inside highway-env: moved by lkbench's VehicleModel.

    highway-env finds a vehicle's lane by testing every lane of the network on every
    physics step; the ego instead derives its lane from the Track, and only when an
    opponent asks for it (IDM's lane-change model does, rarely).
    """

    def __init__(
        self,
        road: Road,
        road_track: RoadTrack,
        lane_width: float,
        model: VehicleModel,
        state: VehicleState,
    ) -> None:
        self._road_track = road_track
        self._lane_width = lane_width
        self._hint = 0
        super().__init__(road, [state.x, state.y], state.yaw, state.speed)
        self.model = model
        self.state = state
        self.controls = (0.0, 0.0, 0.0)
        self.off_road = False

    @property
    def lane_index(self):
        track = self._road_track.track
        proj = track.project(self.position[0], self.position[1], self._hint)
        self._hint = proj.index
        edge = self._road_track.edge_of_point[proj.index]
        n = len(self.road.network.graph[edge[0]][edge[1]])
        lane = int((proj.r + proj.half_width) // self._lane_width)
        return edge[0], edge[1], min(max(lane, 0), n - 1)

    @lane_index.setter
    def lane_index(self, _value) -> None:
        """highway-env's constructors assign the lane; the ego derives it instead."""

    @property
    def lane(self):
        return self.road.network.get_lane(self.lane_index)

    @lane.setter
    def lane(self, _value) -> None:
        """See ``lane_index``."""

    def act(self, action: dict | str | None = None) -> None:
        """The backend sets ``controls``; highway-env's act() has nothing to add."""

    impact: Any
    """highway-env's collision response (a displacement), set by its Road."""

    def step(self, dt: float) -> None:
        st = self.state
        self.model.step(st, *self.controls, dt, self.off_road)
        if self.impact is not None:  # highway-env's collision response
            st.x += float(self.impact[0])
            st.y += float(self.impact[1])
            self.impact = None
        self.position = np.array((st.x, st.y))
        self.heading = st.yaw
        self.speed = st.speed


class LappingIDMVehicle(IDMVehicle):
    """highway-env's IDMVehicle, finding its lane among the lanes it can be on.

    highway-env's ``get_closest_lane_index`` measures every lane of the network on
    every physics step (78% of a racetrack step with one opponent). A vehicle that
    follows the road is always on its current edge or the next one, so only those
    lanes are measured, with the same distance; the choice is the same.
    """

    lane_index: Any
    """highway-env's (from, to, lane) of the lane the vehicle is on."""

    def on_state_update(self) -> None:
        graph = self.road.network.graph
        _from, _to, _ = self.lane_index
        best: tuple[Any, Any, int] = self.lane_index
        best_d = math.inf
        for a, b in ((_from, _to), *((_to, nxt) for nxt in graph[_to])):
            for i, lane in enumerate(graph[a][b]):
                d = lane.distance_with_heading(self.position, self.heading)
                if d < best_d:
                    best, best_d = (a, b, i), d
        self.lane_index = best
        self.lane = graph[best[0]][best[1]][best[2]]


class HighwayBackend(BackendBase):
    """A scenario on a highway-env road with IDM opponents."""

    def __init__(self, scenario: Scenario, gui: bool = False) -> None:
        if gui:
            raise InputError("the highway backend has no GUI (--gui is for SUMO scenarios)")
        self.road_def = build_road(scenario.track)
        self.road_track = track_from_road(self.road_def)
        super().__init__(scenario, self.road_track.track, self.road_def.lane_count)
        self.road: Road | None = None
        self.ego_vehicle: EgoVehicle | None = None
        self._opponents: list[LappingIDMVehicle] = []

    def reset(self, rng: np.random.Generator) -> None:
        road = Road(network=self.road_def.network, np_random=rng, record_history=False)
        state = self.start_state()
        ego = EgoVehicle(road, self.road_track, self.road_def.lane_width, self.model, state)
        road.vehicles.append(ego)
        count = self.scenario.opponents.count
        self._opponents = [self._place_opponent(road, rng, k) for k in range(count)]
        road.vehicles.extend(self._opponents)
        self.road, self.ego_vehicle = road, ego
        self.reset_contacts()

    def _place_opponent(self, road: Road, rng: np.random.Generator, k: int) -> LappingIDMVehicle:
        """Opponent k as an IDM vehicle on its highway-env lane, at the shared start."""
        s, lane_id, speed = self.opponent_start(rng, k)
        x, y, _ = self.track.pose_at(s, self.lane_offset(s, lane_id))
        edge = self.road_track.edge_of_point[self.track.index_at(s)]
        lane_index = (edge[0], edge[1], lane_id)
        lane = road.network.get_lane(lane_index)
        longitudinal = lane.local_coordinates(np.array((x, y)))[0]
        vehicle = LappingIDMVehicle.make_on_lane(road, lane_index, longitudinal, speed)
        vehicle.target_speed = speed
        return vehicle

    def _running(self) -> tuple[Road, EgoVehicle]:
        """The road and the ego between reset and close."""
        if self.road is None or self.ego_vehicle is None:
            raise RuntimeError("reset the backend before stepping or reading it")
        return self.road, self.ego_vehicle

    def step(self, steer: float, accel: float, brake: float, off_road: bool = False) -> None:
        road, ego = self._running()
        ego.controls = (steer, accel, brake)
        ego.off_road = off_road
        for _ in range(self.substeps):
            road.act()
            road.step(self.sim_dt)
            # highway-env stops crashed vehicles for good; TORCS cars drive on with
            # damage. Count each contact once, then let traffic flow again.
            self.count_contact(ego.crashed)
            for vehicle in road.vehicles:
                vehicle.crashed = False

    def ego(self) -> EgoReading:
        return ego_reading(self._running()[1].state)

    def opponents(self) -> list[tuple[float, float]]:
        return [(float(v.position[0]), float(v.position[1])) for v in self._opponents]

    def close(self) -> None:
        self.road = None
        self.ego_vehicle = None
