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
        car: int = 0,
        touching: set[tuple[int, int]] | None = None,
    ) -> None:
        """``car``: its number in a race of several; ``touching``: where the pairs of
        racing cars in contact this physics step are put (the backend counts them)."""
        self._road_track = road_track
        self._lane_width = lane_width
        self._hint = 0
        super().__init__(road, [state.x, state.y], state.yaw, state.speed)
        self.model = model
        self.state = state
        self.car = car
        self.touching = touching if touching is not None else set()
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

    def handle_collisions(self, other: Any, dt: float = 0) -> None:
        """highway-env's contact with traffic; with another racing car, its collision
        response (both pushed apart) and the pair put in ``touching`` instead of the
        ``crashed`` flags, which count contacts with traffic."""
        if not isinstance(other, EgoVehicle):
            super().handle_collisions(other, dt)
            return
        intersecting, will_intersect, transition = self._is_colliding(other, dt)
        if will_intersect:
            self.impact, other.impact = transition / 2, -transition / 2
        if intersecting:
            self.touching.add((min(self.car, other.car), max(self.car, other.car)))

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

    def __init__(self, scenario: Scenario, gui: bool = False, cars: int = 1) -> None:
        """``cars``: racing cars on the grid (car 0 is the ego; :class:`RaceBackend`)."""
        if gui:
            raise InputError("the highway backend has no GUI (--gui is for SUMO scenarios)")
        self.road_def = build_road(scenario.track)
        self.road_track = track_from_road(self.road_def)
        super().__init__(scenario, self.road_track.track, self.road_def.lane_count, cars)
        self.road: Road | None = None
        self.ego_vehicles: list[EgoVehicle] = []
        self._racing: list[bool] = []
        self._touching: set[tuple[int, int]] = set()
        self._opponents: list[LappingIDMVehicle] = []

    @property
    def ego_vehicle(self) -> EgoVehicle | None:
        """Car 0, the ego (None before the first reset)."""
        return self.ego_vehicles[0] if self.ego_vehicles else None

    def reset(self, rng: np.random.Generator) -> None:
        road = Road(network=self.road_def.network, np_random=rng, record_history=False)
        width, touching = self.road_def.lane_width, self._touching
        self.ego_vehicles = [
            EgoVehicle(road, self.road_track, width, self.model, self.start_state(k), k, touching)
            for k in range(self.cars)
        ]
        road.vehicles.extend(self.ego_vehicles)
        self._racing = [True] * self.cars
        count = self.scenario.opponents.count
        self._opponents = [self._place_opponent(road, rng, k) for k in range(count)]
        road.vehicles.extend(self._opponents)
        self.road = road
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

    def _running(self) -> Road:
        """The road between reset and close."""
        if self.road is None:
            raise RuntimeError("reset the backend before stepping or reading it")
        return self.road

    def step(self, steer: float, accel: float, brake: float, off_road: bool = False) -> None:
        self.step_cars([(steer, accel, brake)], [off_road])

    def step_cars(self, controls: list[tuple[float, float, float]], off_road: list[bool]) -> None:
        """One policy step; ``controls`` and ``off_road`` for every car, 0 first (a
        retired car's are ignored)."""
        road = self._running()
        for ego, control, off in zip(self.ego_vehicles, controls, off_road, strict=True):
            ego.controls, ego.off_road = control, off
        for _ in range(self.substeps):
            road.act()
            self._touching.clear()
            road.step(self.sim_dt)
            # highway-env stops crashed vehicles for good; TORCS cars drive on with
            # damage. Count each contact once, then let traffic flow again.
            for ego in self.ego_vehicles:
                self.count_contact(ego.crashed, ego.car)
            self.count_pair_contacts(self._touching)
            for vehicle in road.vehicles:
                vehicle.crashed = False

    def ego(self) -> EgoReading:
        return self.car(0)

    def car(self, k: int) -> EgoReading:
        self._running()
        return ego_reading(self.ego_vehicles[k].state)

    def opponents(self) -> list[tuple[float, float]]:
        return self.opponents_of(0)

    def opponents_of(self, k: int) -> list[tuple[float, float]]:
        others: list[Vehicle] = [
            ego for ego, racing in zip(self.ego_vehicles, self._racing, strict=True)
            if racing and ego.car != k
        ]  # fmt: skip
        return [(float(v.position[0]), float(v.position[1])) for v in [*self._opponents, *others]]

    def retire(self, k: int) -> None:
        road = self._running()
        if self._racing[k]:
            self._racing[k] = False
            road.vehicles.remove(self.ego_vehicles[k])

    def close(self) -> None:
        self.road = None
        self.ego_vehicles = []
