"""SUMO backend: a SUMO network and its traffic through libsumo, in-process.

Every libsumo/TraCI call of lkbench lives in this file. libsumo runs ONE simulation
per process: a second SumoBackend in the same process takes libsumo over at its
reset, and the first one then refuses to step. Parallel work uses processes (one env
per worker, e.g. gymnasium's AsyncVectorEnv).

- The ego is moved by lkbench's vehicle model (the highway backend's, so results
  compare) and pushed to SUMO every physics step with ``moveToXY(keepRoute=2)``, so
  SUMO's traffic sees it; SUMO's speed and lane-change control of the ego are off.
  Off the network the push may fail: the simulation goes on, the SCR state (computed
  from the model) stays right, and SUMO keeps the ego at its last mapped place.
- Opponents are SUMO vehicles with SUMO's car following (Krauss) and lane changing
  (LC2013), on routes that repeat the loop (they lap until the episode ends).
- Collisions are detected by geometry (oriented rectangles) once a policy step, as
  SUMO does not check a moved vehicle, and counted in damage once per contact.
- ``reset`` reloads the network in the same process with ``simulation.load`` and the
  seed drawn from the env's generator.
- ``gui=True`` runs sumo-gui through TraCI instead, for watching.
"""

from __future__ import annotations

import atexit
import contextlib
import math
from typing import Any

import numpy as np
from traci.constants import VAR_ANGLE, VAR_POSITION

from lkbench.backends.base import BackendBase, EgoReading, ego_reading
from lkbench.backends.sumo_network import build_network, sumo_binary, track_from_network
from lkbench.core.errors import InputError, require_display
from lkbench.world.dynamics import VehicleState
from lkbench.world.spec import Scenario

EGO = "ego"
EGO_TYPE = "lkbench_ego"
OPPONENT_TYPE = "lkbench_opponent"
CAR_LENGTH = 5.0
CAR_WIDTH = 2.0
#: Laps in an opponent's route: far more than any episode drives.
ROUTE_LAPS = 500

_owner: SumoBackend | None = None
"""The backend whose simulation libsumo runs now (one per process)."""
_running: Any = None
"""The simulator module (libsumo, or traci for the GUI) started in this process.

Once started, libsumo is reused with ``load`` for every later reset and backend (a
load takes milliseconds, a start much longer); it is closed at exit."""


class SumoBackend(BackendBase):
    """A scenario on a SUMO network with SUMO opponents."""

    def __init__(self, scenario: Scenario, gui: bool = False, cars: int = 1) -> None:
        if cars != 1:
            raise InputError(
                f"{scenario.name}: several racing cars ({cars}) run on the highway backend "
                "only for now; a SUMO scenario races one"
            )
        if gui:
            require_display("sumo-gui (--gui, render_mode='human')")
        self.network = build_network(scenario)
        road = track_from_network(self.network, scenario.source)
        super().__init__(scenario, road.track, road.lane_count)
        self._edge_of_point = road.edge_of_point
        self.gui = gui
        self._sim: Any = None
        self._state: VehicleState | None = None
        self._opponents_xy: list[tuple[float, float, float]] = []

    # --- the simulation's life ---------------------------------------------------

    def _args(self, seed: int) -> list[str]:
        return [
            "-n",
            str(self.network.net_file),
            "--step-length",
            repr(self.sim_dt),
            "--seed",
            str(seed),
            "--collision.action",
            "none",
            "--time-to-teleport",
            "-1",
            "--no-step-log",
            "true",
            "--no-warnings",
            "true",
            "--begin",
            "0",
        ]

    def _simulator(self) -> Any:
        if self.gui:
            import traci

            return traci
        import libsumo

        return libsumo

    def reset(self, rng: np.random.Generator) -> None:
        global _owner
        seed = int(rng.integers(2**31 - 1))
        sim = self._simulator()
        binary = sumo_binary("sumo-gui" if self.gui else "sumo")
        global _running
        if _running is sim:
            _drop_subscriptions(sim)
            sim.load(self._args(seed))
        else:
            _shutdown()
            # sumo-gui waits for its play button unless told to start, and stays open
            # after the simulation unless told to quit.
            watch = ["--start", "--quit-on-end", "--delay", "20"] if self.gui else []
            sim.start([binary, *self._args(seed), *watch])
            _running = sim
        if _owner is not None and _owner is not self:
            _owner._sim = None
        self._sim, _owner = sim, self
        self._add_types()
        self._add_routes()
        ego = self.scenario.ego
        self._state = self.start_state()
        self._add_vehicle(EGO, EGO_TYPE, ego.start, ego.lane, ego.speed)
        sim.vehicle.setSpeedMode(EGO, 0)
        sim.vehicle.setLaneChangeMode(EGO, 0)
        for k in range(self.scenario.opponents.count):
            s, lane, speed = self.opponent_start(rng, k)
            vid = f"opp{k}"
            self._add_vehicle(vid, OPPONENT_TYPE, s, lane, speed)
            sim.vehicle.setMaxSpeed(vid, speed)
            sim.vehicle.subscribe(vid, (VAR_POSITION, VAR_ANGLE))
        # Insert everyone. No moveToXY here: it would stay pending until the next step,
        # and a load() in between (two resets in a row) crashes libsumo 1.28.
        sim.simulationStep()
        self.reset_contacts()
        self._read_opponents()

    def _add_types(self) -> None:
        vt = self._sim.vehicletype
        for type_id in (EGO_TYPE, OPPONENT_TYPE):
            vt.copy("DEFAULT_VEHTYPE", type_id)
            vt.setLength(type_id, CAR_LENGTH)
            vt.setWidth(type_id, CAR_WIDTH)
            vt.setMaxSpeed(type_id, 70.0)
        vt.setColor(EGO_TYPE, (30, 120, 180, 255))

    def _add_routes(self) -> None:
        loop = list(self.network.loop)
        for i in range(len(loop)):
            rotated = loop[i:] + loop[:i]
            self._sim.route.add(f"lap{i}", rotated * ROUTE_LAPS)

    def _add_vehicle(self, vid: str, type_id: str, s: float, lane: int, speed: float) -> None:
        """Insert a vehicle whose centre is at arc length s, in lane ``lane``."""
        i = self.track.index_at(s)
        edge_index = int(self._edge_of_point[i])
        x, y, _ = self.track.pose_at(s, self.lane_offset(s, lane))
        edge, pos, _lane = self._sim.simulation.convertRoad(x, y)
        if edge != self.network.loop[edge_index]:
            edge = self.network.loop[edge_index]
            pos = 0.0
        front = min(pos + CAR_LENGTH / 2, self._sim.lane.getLength(f"{edge}_{lane}") - 0.1)
        self._sim.vehicle.add(
            vid,
            f"lap{edge_index}",
            typeID=type_id,
            depart="now",
            departLane=str(lane),
            departPos=repr(max(front, CAR_LENGTH)),
            departSpeed=repr(speed),
        )

    def close(self) -> None:
        """Give libsumo up (it stays started for the next backend); close sumo-gui."""
        global _owner
        if _owner is self:
            _owner = None
            if self.gui:
                _shutdown()
        self._sim = None

    # --- stepping -------------------------------------------------------------------

    def step(self, steer: float, accel: float, brake: float, off_road: bool = False) -> None:
        if _owner is not self or self._sim is None:
            raise RuntimeError(
                "another SUMO env in this process took over libsumo (one SUMO simulation "
                "per process): run SUMO envs in separate processes"
            )
        state = self._running_state()
        for _ in range(self.substeps):
            self.model.step(state, steer, accel, brake, self.sim_dt, off_road)
            self._push_ego()
            self._sim.simulationStep()
        # Opponents are read, and contacts checked, once a policy step: SUMO does not
        # push overlapping cars apart, so a contact lasts well over 0.2 s.
        self._read_opponents()
        self._count_contact()

    def _running_state(self) -> VehicleState:
        """The ego's state between reset and close."""
        if self._state is None:
            raise RuntimeError("reset the backend before stepping or reading it")
        return self._state

    def _push_ego(self) -> None:
        st = self._running_state()
        fx = st.x + CAR_LENGTH / 2 * math.cos(st.yaw)
        fy = st.y + CAR_LENGTH / 2 * math.sin(st.yaw)
        angle = (90.0 - math.degrees(st.yaw)) % 360.0  # SUMO: degrees clockwise from north
        try:
            self._sim.vehicle.moveToXY(EGO, "", -1, fx, fy, angle, keepRoute=2)
            self._sim.vehicle.setSpeed(EGO, st.speed)
        except self._sim.TraCIException:
            pass  # far off the network: SUMO keeps the ego where it last mapped

    def _read_opponents(self) -> None:
        """Centres and headings of the opponents (SUMO reports the front bumper), from
        one subscription read a step rather than two getters per opponent."""
        out = []
        for values in self._sim.vehicle.getAllSubscriptionResults().values():
            fx, fy = values[VAR_POSITION]
            heading = math.radians(90.0 - values[VAR_ANGLE])
            c, s = math.cos(heading), math.sin(heading)
            out.append((fx - CAR_LENGTH / 2 * c, fy - CAR_LENGTH / 2 * s, heading))
        self._opponents_xy = out

    def _count_contact(self) -> None:
        st = self._running_state()
        reach = (CAR_LENGTH + CAR_WIDTH) ** 2
        touching = any(
            _rectangles_overlap(st.x, st.y, st.yaw, ox, oy, oh)
            for ox, oy, oh in self._opponents_xy
            if (ox - st.x) ** 2 + (oy - st.y) ** 2 < reach
        )
        self.count_contact(touching)

    def ego(self) -> EgoReading:
        return ego_reading(self._running_state())

    def opponents(self) -> list[tuple[float, float]]:
        return [(x, y) for x, y, _ in self._opponents_xy]


def _shutdown() -> None:
    """Close the simulation running in this process, if any."""
    global _running
    if _running is not None:
        # Closing a simulation that already died (a killed sumo-gui) must not raise.
        with contextlib.suppress(Exception):
            _running.close()
        _running = None


atexit.register(_shutdown)


def _drop_subscriptions(sim: Any) -> None:
    """Unsubscribe every vehicle before a ``load``: the next simulation must not
    inherit subscriptions to vehicles of the last one."""
    for vid in list(sim.vehicle.getAllSubscriptionResults()):
        sim.vehicle.unsubscribe(vid)


def _rectangles_overlap(ax: float, ay: float, ah: float, bx: float, by: float, bh: float) -> bool:
    """Whether two car rectangles (CAR_LENGTH x CAR_WIDTH) overlap: separating axes."""
    dx, dy = bx - ax, by - ay
    half = (CAR_LENGTH / 2, CAR_WIDTH / 2)
    axes_a = ((math.cos(ah), math.sin(ah)), (-math.sin(ah), math.cos(ah)))
    axes_b = ((math.cos(bh), math.sin(bh)), (-math.sin(bh), math.cos(bh)))
    for ux, uy in axes_a + axes_b:
        ra = sum(h * abs(ux * cx + uy * cy) for h, (cx, cy) in zip(half, axes_a, strict=True))
        rb = sum(h * abs(ux * cx + uy * cy) for h, (cx, cy) in zip(half, axes_b, strict=True))
        if abs(dx * ux + dy * uy) > ra + rb:
            return False
    return True
