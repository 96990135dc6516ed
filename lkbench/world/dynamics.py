"""The ego's vehicle model, shared by every backend so that results compare.

Two models, chosen by ``VehicleParams.model`` (a scenario's ``<vehicle model=...>``):

- ``dynamic`` (the default, env ids ``-v4``): a single-track model with tyre slip,
  load transfer between the axles, yaw inertia and spinning wheels, rear-wheel drive
  (:mod:`lkbench.world.single_track`). The car can oversteer and spin; ``speedY``, the
  yaw rate and the four wheel speeds carry information, as in TORCS.
- ``kinematic`` (env ids ``-v3``, every record made before 0.3.0): a kinematic
  bicycle whose lateral acceleration is bounded by what the tyres have left after the
  longitudinal demand (the friction circle): asked for more, the car turns less than
  its wheels point (understeer), and nothing else.

Both share the engine (power and acceleration caps), the brakes, drag, rolling
resistance, the grass's lower grip and drag, and the automatic gearbox. highway-env's
kinematic ``Vehicle`` has no tyre limit at all: a car at its 40 m/s cap takes a 20 m
radius curve, so speed never has to be managed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lkbench.core.errors import InputError
from lkbench.world import single_track as st

G = 9.81
#: The vehicle models by name (``VehicleParams.model``).
MODELS = ("dynamic", "kinematic")


@dataclass(frozen=True)
class VehicleParams:
    """Physical constants of the ego car (defaults: a light 1,200 kg saloon).

    The dynamic model's parameters are a generic front-engined saloon's (mass, axle
    distances, yaw inertia about mass x lf x lr, "dynamic index" 1) and TORCS's
    simuv2 defaults for tyres and wheels (``wheel.cpp``: Ca 30, R factor 0.8, E 0.7,
    wheel inertia 1.5 kg m^2; its physics step of 2 ms).
    """

    grip: float = 1.0
    """Tyre friction coefficient mu: lateral plus longitudinal acceleration <= mu*g."""
    model: str = "dynamic"
    """``dynamic`` (single track with tyre slip) or ``kinematic`` (env -v3)."""
    wheelbase: float = 2.5
    """Distance between the axles (m); the turning radius is wheelbase / tan(steer)."""
    max_steer: float = 0.3665
    """Wheel angle at steer = +-1 (rad), TORCS's full lock."""
    max_accel: float = 4.0
    """Engine acceleration cap at low speed (m/s^2)."""
    power_per_mass: float = 100.0
    """Engine power over mass (W/kg): above max_accel's speed, accel = this / v."""
    max_brake: float = 9.0
    """Deceleration at brake = 1 (m/s^2), before the grip limit."""
    drag: float = 0.0008
    """Aerodynamic drag over mass (1/m): deceleration drag * v^2; sets the top speed."""
    rolling: float = 0.1
    """Rolling resistance (m/s^2) while moving."""
    wheel_radius: float = 0.3
    """Wheel radius (m), for rpm and wheel spin."""
    gear_ratios: tuple[float, ...] = (3.6, 2.5, 1.8, 1.4, 1.1, 0.9)
    """Gearbox ratios for gears 1..6 (final drive included below)."""
    final_drive: float = 3.5
    """Differential ratio."""
    upshift_kmh: tuple[float, ...] = (50.0, 80.0, 110.0, 140.0, 170.0)
    """Automatic gearbox: speed (km/h) above which gear k+1 is engaged (DDPG-Keras-Torcs)."""
    idle_rpm: float = 1000.0
    """Engine rpm when stopped or clutched."""
    off_road_grip: float = 0.6
    """Share of the grip left off the road (grass), as TORCS's sand and grass."""
    off_road_drag: float = 0.5
    """Extra deceleration per unit of speed off the road (1/s): the car crawls at about
    8 m/s at full throttle on grass and cannot wander far from the track."""
    # --- the dynamic model only -------------------------------------------------------
    mass: float = 1200.0
    """Mass (kg)."""
    cg_to_front: float = 1.2
    """Distance from the centre of gravity to the front axle (m); to the rear axle:
    wheelbase - this (52% of the weight on the front axle)."""
    yaw_inertia: float = 1800.0
    """Moment of inertia about the vertical axis (kg m^2): about mass x lf x lr."""
    cg_height: float = 0.5
    """Height of the centre of gravity (m): longitudinal load transfer
    mass x acceleration x height / wheelbase."""
    wheel_inertia: float = 1.5
    """Rotational inertia of one wheel with its brake (kg m^2), TORCS's default."""
    tyre_stiffness: float = 30.0
    """Cornering stiffness over load and mu, B x C of the magic formula (1/rad): the
    lateral force at small slip angles is mu x Fz x this x angle (TORCS's Ca)."""
    tyre_shape: float = 2.0 - 2.0 * math.asin(0.8) / math.pi
    """Shape factor C of the magic formula: TORCS's 2 - 2 asin(R) / pi with R = 0.8."""
    tyre_curvature: float = 0.7
    """Curvature factor E of the magic formula (TORCS's default)."""
    brake_front_share: float = 0.7
    """Share of the brake torque on the front axle: the rear locks only beyond the
    grip limit under full braking."""
    drive_front_share: float = 0.0
    """Share of the engine torque on the front axle (0: rear-wheel drive)."""
    physics_dt: float = 0.002
    """Integration step (s) inside each simulation step, TORCS's 500 Hz."""
    blend_low: float = 1.5
    """Below this speed (m/s) the car follows the kinematic bicycle (slip angles are
    ill-defined near standstill) ..."""
    blend_high: float = 3.0
    """... above this one the dynamic model alone; linearly blended between."""
    load_sensitivity: tuple[float, float] = (0.8, 1.6)
    """TORCS's lfMin and lfMax: mu's load sensitivity, normalised to 1 at the static
    load (:func:`lkbench.world.single_track.load_factor`)."""

    def __post_init__(self) -> None:  # what the XSD checks in a file
        if self.model not in MODELS:
            raise InputError(
                f"vehicle model must be one of {', '.join(MODELS)}, got {self.model!r}"
            )

    @property
    def cg_to_rear(self) -> float:
        return self.wheelbase - self.cg_to_front

    def vector(self) -> np.ndarray:
        """The dynamic model's parameters in :mod:`lkbench.world.single_track`'s order."""
        out = np.empty(st.N_PARAMS)
        out[st.P_MASS], out[st.P_LF], out[st.P_LR] = self.mass, self.cg_to_front, self.cg_to_rear
        out[st.P_IZ], out[st.P_HCG], out[st.P_IW] = (
            self.yaw_inertia,
            self.cg_height,
            self.wheel_inertia,
        )
        out[st.P_R], out[st.P_MU] = self.wheel_radius, self.grip
        out[st.P_C] = self.tyre_shape
        out[st.P_B] = self.tyre_stiffness / self.tyre_shape
        out[st.P_E] = self.tyre_curvature
        out[st.P_MAX_ACCEL], out[st.P_POWER] = self.max_accel, self.power_per_mass
        out[st.P_MAX_BRAKE], out[st.P_BRAKE_FRONT] = self.max_brake, self.brake_front_share
        out[st.P_DRAG], out[st.P_ROLLING], out[st.P_OFF_DRAG] = (
            self.drag,
            self.rolling,
            self.off_road_drag,
        )
        out[st.P_MAX_STEER] = self.max_steer
        out[st.P_BLEND_LO], out[st.P_BLEND_HI] = self.blend_low, self.blend_high
        out[st.P_DRIVE_FRONT] = self.drive_front_share
        out[st.P_LOAD_MIN], out[st.P_LOAD_MAX] = self.load_sensitivity
        return out


@dataclass
class VehicleState:
    """Pose and motion of the car in world coordinates (x right, y up, CCW angles)."""

    x: float
    y: float
    yaw: float
    speed: float = 0.0
    """Velocity along the car's axis (m/s); never negative in the kinematic model,
    negative in the dynamic one while a spinning car slides backwards."""
    yaw_rate: float = 0.0
    gear: int = 0
    rpm: float = 1000.0
    lateral_speed: float = 0.0
    """Velocity to the car's left (m/s): 0 in the kinematic model."""
    wheel_front: float | None = None
    """Spin velocity of the front wheels (rad/s); None in the kinematic model (the
    wheels roll without slip: speed / radius)."""
    wheel_rear: float | None = None
    """Spin velocity of the rear wheels (rad/s), likewise."""
    long_accel: float = 0.0
    """Longitudinal acceleration of the last step (m/s^2): the load transfer's."""


class VehicleModel:
    """Integrates SCR actions (steer, accel, brake) on a :class:`VehicleState`, with
    the model its parameters name."""

    def __init__(self, params: VehicleParams) -> None:
        self.params = params
        self._rpm_per_mps = 60.0 / (2.0 * math.pi * params.wheel_radius) * params.final_drive
        self.dynamic = params.model == "dynamic"
        self._vector = params.vector()
        self._buffer = np.zeros(9)

    def top_speed(self) -> float:
        """Speed (m/s) at which engine power equals drag and rolling resistance."""
        p = self.params
        lo, hi = 0.1, 300.0
        for _ in range(60):  # bisection: thrust falls with v, resistance grows
            mid = 0.5 * (lo + hi)
            thrust = min(p.max_accel, p.power_per_mass / mid)
            if thrust > p.drag * mid * mid + p.rolling:
                lo = mid
            else:
                hi = mid
        return lo

    def step(
        self,
        s: VehicleState,
        steer: float,
        accel: float,
        brake: float,
        dt: float,
        off_road: bool = False,
    ) -> None:
        """Advance the state by dt seconds under clipped SCR actions.

        ``off_road``: the car is past the road's edge (less grip, grass drag).
        """
        steer = -1.0 if steer < -1.0 else 1.0 if steer > 1.0 else steer
        accel = 0.0 if accel < 0.0 else 1.0 if accel > 1.0 else accel
        brake = 0.0 if brake < 0.0 else 1.0 if brake > 1.0 else brake
        if self.dynamic:
            self._step_dynamic(s, steer, accel, brake, dt, off_road)
        else:
            self._step_kinematic(s, steer, accel, brake, dt, off_road)
        self._shift(s)

    def _step_dynamic(
        self, s: VehicleState, steer: float, accel: float, brake: float, dt: float, off_road: bool
    ) -> None:
        p = self.params
        b = self._buffer
        roll = s.speed / p.wheel_radius
        b[0], b[1], b[2], b[3], b[4], b[5] = s.x, s.y, s.yaw, s.speed, s.lateral_speed, s.yaw_rate
        b[6] = roll if s.wheel_front is None else s.wheel_front
        b[7] = roll if s.wheel_rear is None else s.wheel_rear
        b[8] = s.long_accel
        grip = p.grip * (p.off_road_grip if off_road else 1.0)
        st.integrate(
            b, float(steer), float(accel), float(brake), float(dt), p.physics_dt, grip,
            bool(off_road), self._vector,
        )  # fmt: skip
        s.x, s.y, s.yaw, s.speed, s.lateral_speed, s.yaw_rate = (
            float(b[0]),
            float(b[1]),
            float(b[2]),
            float(b[3]),
            float(b[4]),
            float(b[5]),
        )
        s.wheel_front, s.wheel_rear, s.long_accel = float(b[6]), float(b[7]), float(b[8])

    def _step_kinematic(
        self, s: VehicleState, steer: float, accel: float, brake: float, dt: float, off_road: bool
    ) -> None:
        """The -v3 model, unchanged to the last bit (old records replay exactly)."""
        p = self.params
        v = s.speed
        mu_g = p.grip * G * (p.off_road_grip if off_road else 1.0)

        engine = accel * min(p.max_accel, p.power_per_mass / max(v, 1e-3))
        resist = p.drag * v * v + (p.rolling if v > 0.0 else 0.0)
        if off_road:
            resist += p.off_road_drag * v
        a_brake = brake * p.max_brake
        # Tyres transmit at most mu*g in total: traction and braking first.
        a_long = max(-mu_g, min(mu_g, engine - a_brake))
        a_long -= resist

        # Cornering gets what the friction circle leaves.
        delta = steer * p.max_steer
        curvature = math.tan(delta) / p.wheelbase
        lat_avail = math.sqrt(max(0.0, mu_g * mu_g - (engine - a_brake) ** 2))
        a_lat = v * v * curvature
        if a_lat > lat_avail:
            a_lat = lat_avail
        elif a_lat < -lat_avail:
            a_lat = -lat_avail
        yaw_rate = a_lat / v if v > 1e-3 else 0.0

        # Midpoint integration of the pose: accurate enough at 15 Hz and tiny in cost.
        yaw_mid = s.yaw + 0.5 * yaw_rate * dt
        v_new = v + a_long * dt
        if v_new < 0.0:
            v_new = 0.0
        v_mid = 0.5 * (v + v_new)
        s.x += v_mid * math.cos(yaw_mid) * dt
        s.y += v_mid * math.sin(yaw_mid) * dt
        s.yaw = math.atan2(math.sin(s.yaw + yaw_rate * dt), math.cos(s.yaw + yaw_rate * dt))
        s.speed = v_new
        s.yaw_rate = yaw_rate

    def _shift(self, s: VehicleState) -> None:
        p = self.params
        kmh = s.speed * 3.6
        if s.speed < 0.1:  # stopped, or sliding backwards in a spin: clutched
            s.gear = 0
            s.rpm = p.idle_rpm
            return
        gear = 1
        for threshold in p.upshift_kmh:
            if kmh > threshold:
                gear += 1
        s.gear = gear
        # The engine turns with the driven wheels: a spinning wheel revs it up.
        rim = s.speed
        if s.wheel_rear is not None and s.wheel_front is not None:
            share = p.drive_front_share
            rim = p.wheel_radius * (share * s.wheel_front + (1.0 - share) * s.wheel_rear)
        s.rpm = max(p.idle_rpm, rim * self._rpm_per_mps * p.gear_ratios[gear - 1])
