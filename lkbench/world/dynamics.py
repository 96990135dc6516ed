"""The ego's vehicle model, shared by every backend so that results compare.

A kinematic bicycle with a friction (grip) limit, engine power and brake limits, a
top speed from aerodynamic drag, and an automatic gearbox. highway-env's kinematic
``Vehicle`` has no tyre limit: a car at its 40 m/s cap takes a 20 m radius curve, so
speed never has to be managed. Here the lateral acceleration is bounded by what the
tyres have left after the longitudinal demand (the friction circle): asked for more,
the car turns less than its wheels point and slides outward (understeer), as in TORCS.

Scalar ``math`` on floats, not numpy: this runs several times per env step and numpy's
per-call overhead on scalars would dominate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

G = 9.81


@dataclass(frozen=True)
class VehicleParams:
    """Physical constants of the ego car (defaults: a light 1,200 kg saloon)."""

    grip: float = 1.0
    """Tyre friction coefficient mu: lateral plus longitudinal acceleration <= mu*g."""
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


@dataclass
class VehicleState:
    """Pose and motion of the car in world coordinates (x right, y up, CCW angles)."""

    x: float
    y: float
    yaw: float
    speed: float = 0.0
    """Speed along the car's axis (m/s), never negative (no reverse gear)."""
    yaw_rate: float = 0.0
    gear: int = 0
    rpm: float = 1000.0


class VehicleModel:
    """Integrates SCR actions (steer, accel, brake) on a :class:`VehicleState`."""

    def __init__(self, params: VehicleParams) -> None:
        self.params = params
        self._rpm_per_mps = 60.0 / (2.0 * math.pi * params.wheel_radius) * params.final_drive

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
        p = self.params
        steer = -1.0 if steer < -1.0 else 1.0 if steer > 1.0 else steer
        accel = 0.0 if accel < 0.0 else 1.0 if accel > 1.0 else accel
        brake = 0.0 if brake < 0.0 else 1.0 if brake > 1.0 else brake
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
        self._shift(s)

    def _shift(self, s: VehicleState) -> None:
        p = self.params
        kmh = s.speed * 3.6
        if s.speed < 0.1:
            s.gear = 0
            s.rpm = p.idle_rpm
            return
        gear = 1
        for threshold in p.upshift_kmh:
            if kmh > threshold:
                gear += 1
        s.gear = gear
        s.rpm = max(p.idle_rpm, s.speed * self._rpm_per_mps * p.gear_ratios[gear - 1])
