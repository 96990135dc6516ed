"""The dynamic single-track (bicycle) model: tyre slip, load transfer, yaw inertia and
spinning wheels, integrated at a fixed physics substep (compiled with numba).

State, in the car's frame at the centre of gravity: longitudinal and lateral velocity
``vx``, ``vy`` (m/s, +forward, +left), yaw rate ``r`` (rad/s, +counter-clockwise) and
the spin velocity of the front and rear wheels ``wf``, ``wr`` (rad/s), plus the pose
in the world. Each axle's two wheels are lumped into one (a single-track model has no
roll, hence no lateral load transfer); the load moves between the axles with the
longitudinal acceleration (``cg_height``).

Tyres follow TORCS's simuv2 (``wheel.cpp``): the slip vector of a wheel is ``sx = (vt -
omega R) / v`` along its heading and ``sy = sin(slip angle)`` across it; the force has
the magic formula's magnitude ``mu Fz sin(C atan(B s (1 - E) + E atan(B s)))`` of
``s = |(sx, sy)|`` (capped at 1.5) and points against the slip, so that traction,
braking and cornering share one friction circle (combined slip). TORCS's defaults:
cornering stiffness ``Ca = B C = 30``, ``C = 2 - 2 asin(0.8) / pi`` (its R factor 0.8),
``E = 0.7``; the peak force is ``mu Fz`` at ``s`` of about 0.175 (10 degrees of slip
angle). TORCS's load sensitivity of mu is kept, normalised to 1 at the static load
(:func:`load_factor`): the scenario's grip is the mu of a tyre at its share of the
weight.

Wheel spin is integrated linearly implicitly (the tyre's stiffness makes the explicit
update unstable below about 10 m/s at a 2 ms step); the brake torque is applied as
TORCS does, never reversing the wheel (a wheel it would reverse locks). Below
``blend_low`` m/s the slip angles are ill-defined and the state follows the
kinematic bicycle at the centre of gravity (lateral velocity and yaw rate from the
steering geometry, wheels rolling), blended linearly into the dynamic model up to
``blend_high`` (CommonRoad's and f1tenth's single-track models do the same); the
blend goes by the total speed, so that a car sliding sideways keeps its dynamics.

Scalar floats inside one compiled loop: a policy step of 0.2 s is 100 substeps of
2 ms, a few microseconds in all.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Indices of the parameter vector :func:`integrate` takes (see ``VehicleParams``).
P_MASS, P_LF, P_LR, P_IZ, P_HCG, P_IW, P_R, P_MU, P_B, P_C, P_E = range(11)
P_MAX_ACCEL, P_POWER, P_MAX_BRAKE, P_BRAKE_FRONT, P_DRAG, P_ROLLING = range(11, 17)
P_OFF_DRAG, P_MAX_STEER, P_BLEND_LO, P_BLEND_HI, P_DRIVE_FRONT = range(17, 22)
P_LOAD_MIN, P_LOAD_MAX = range(22, 24)
N_PARAMS = 24

G = 9.81


@njit(cache=True, nogil=True)
def magic_formula(s: float, b: float, c: float, e: float) -> float:
    """The normalised force (0..1) of a slip magnitude ``s`` (TORCS's simuv2 form)."""
    bx = b * min(s, 1.5)
    return math.sin(c * math.atan(bx * (1.0 - e) + e * math.atan(bx)))


@njit(cache=True, nogil=True)
def load_terms(static: float, low: float, high: float) -> tuple[float, float, float]:
    """What :func:`load_factor` needs of an axle besides its load: ``k``, opLoad and the
    curve at the static load (opLoad 0: no load sensitivity). Constant over an
    integration, so :func:`integrate` computes them once, not at every substep."""
    if static <= 0.0:
        return 0.0, 0.0, 1.0
    k = math.log((1.0 - low) / (high - low))
    op_load = 1.2 * static
    return k, op_load, low + (high - low) * math.exp(k * static / op_load)


@njit(cache=True, nogil=True)
def factor_of(fz: float, low: float, high: float, terms: tuple[float, float, float]) -> float:
    """:func:`load_factor` of a load ``fz`` from the axle's :func:`load_terms`."""
    k, op_load, at_static = terms
    if op_load == 0.0:
        return 1.0
    return (low + (high - low) * math.exp(k * fz / op_load)) / at_static


@njit(cache=True, nogil=True)
def load_factor(fz: float, static: float, low: float, high: float) -> float:
    """TORCS's load sensitivity of mu, ``low + (high - low) exp(k Fz / opLoad)`` with
    ``k = log((1 - low) / (high - low))`` and opLoad 1.2 x the static load, divided by
    its value at the static load: a tyre loaded beyond its share grips relatively
    less, so the axle that braking loads (the front) loses a little of its advantage
    and the one it unloads keeps more of its grip."""
    return factor_of(fz, low, high, load_terms(static, low, high))


@njit(cache=True, nogil=True)
def tyre_force(
    u: float, w: float, omega: float, fz: float, mu: float, p: np.ndarray
) -> tuple[float, float]:
    """Longitudinal and lateral force (N, wheel frame) of an axle whose contact patch
    moves at (u, w) m/s (along, across its heading) while its wheels spin at omega."""
    v = math.sqrt(u * u + w * w)
    radius = p[P_R]
    if v < 1e-6:
        sx = -omega * radius  # TORCS: a wheel spinning at standstill
        sy = 0.0
    else:
        sx = (u - omega * radius) / v
        sy = w / v
    s = math.sqrt(sx * sx + sy * sy)
    if s < 1e-9:
        return 0.0, 0.0
    f = mu * fz * magic_formula(s, p[P_B], p[P_C], p[P_E])
    return -f * sx / s, -f * sy / s


@njit(cache=True, nogil=True)
def _spin(
    omega: float,
    drive: float,
    brake: float,
    u: float,
    w: float,
    fz: float,
    mu: float,
    h: float,
    p: np.ndarray,
) -> tuple[float, float, float]:
    """One substep of an axle's wheels: (new omega, Fx, Fy) under drive and brake
    torques (N m, for the axle's two wheels)."""
    inertia = 2.0 * p[P_IW]
    radius = p[P_R]
    fx, fy = tyre_force(u, w, omega, fz, mu, p)
    # Linearly implicit: omega' = omega + h f / (1 - h df/domega), f = (drive - R Fx) / I.
    d_omega = 1e-3 * max(1.0, abs(omega))
    fx2, _ = tyre_force(u, w, omega + d_omega, fz, mu, p)
    slope = -radius * (fx2 - fx) / d_omega / inertia
    if slope > 0.0:
        slope = 0.0  # past the tyre's peak: no stabilising feedback, plain Euler
    rate = (drive - radius * fx) / inertia
    omega += h * rate / (1.0 - h * slope)
    # The brake opposes the rotation and never reverses it (TORCS's SimUpdateFreeWheels).
    step = h * brake / inertia
    if step >= abs(omega):
        omega = 0.0
    elif omega > 0.0:
        omega -= step
    else:
        omega += step
    return omega, fx, fy


@njit(cache=True, nogil=True)
def integrate(
    state: np.ndarray,
    steer: float,
    accel: float,
    brake: float,
    dt: float,
    substep: float,
    grip: float,
    off_road: bool,
    p: np.ndarray,
) -> None:
    """Advance ``state`` = [x, y, yaw, vx, vy, r, wf, wr, ax] by ``dt`` seconds in
    substeps of at most ``substep``, under clipped SCR actions; in place."""
    n = max(1, math.ceil(dt / substep - 1e-9))
    h = dt / n
    m, lf, lr, iz, hcg = p[P_MASS], p[P_LF], p[P_LR], p[P_IZ], p[P_HCG]
    wheelbase = lf + lr
    radius = p[P_R]
    delta = steer * p[P_MAX_STEER]
    cd, sd = math.cos(delta), math.sin(delta)
    tan_d = math.tan(delta)
    mu = grip
    static_f, static_r = m * G * lr / wheelbase, m * G * lf / wheelbase
    low, high = p[P_LOAD_MIN], p[P_LOAD_MAX]
    terms_f, terms_r = load_terms(static_f, low, high), load_terms(static_r, low, high)
    x, y, yaw, vx, vy, r, wf, wr, ax = (
        state[0], state[1], state[2], state[3], state[4], state[5], state[6], state[7],
        state[8],
    )  # fmt: skip
    for _ in range(n):
        # Engine: the kinematic model's (an acceleration cap, then constant power), at
        # the driven wheels' rim speed, so that a spinning wheel gets less torque.
        share = p[P_DRIVE_FRONT]
        rim = radius * abs(share * wf + (1.0 - share) * wr)
        thrust = accel * m * min(p[P_MAX_ACCEL], p[P_POWER] / max(rim, 1e-3))
        drive_front = thrust * radius * share
        drive_rear = thrust * radius * (1.0 - share)
        brake_torque = brake * m * p[P_MAX_BRAKE] * radius
        brake_front = brake_torque * p[P_BRAKE_FRONT]
        brake_rear = brake_torque - brake_front
        # Body resistances: aerodynamic drag, rolling, grass.
        resist = m * p[P_DRAG] * vx * abs(vx)
        if abs(vx) > 0.05:
            resist += m * p[P_ROLLING] * (1.0 if vx > 0.0 else -1.0)
        if off_road:
            resist += m * p[P_OFF_DRAG] * vx
        # Axle loads with the longitudinal load transfer of the last substep.
        fz_f = max(0.0, m * (G * lr - hcg * ax) / wheelbase)
        fz_r = max(0.0, m * (G * lf + hcg * ax) / wheelbase)
        # Contact-patch velocities in each wheel's frame: along (u) and across (lat).
        vyf = vy + lf * r
        uf = vx * cd + vyf * sd
        lat_f = -vx * sd + vyf * cd
        ur = vx
        lat_r = vy - lr * r
        mu_f = mu * factor_of(fz_f, low, high, terms_f)
        mu_r = mu * factor_of(fz_r, low, high, terms_r)
        wf, fxf_w, fyf_w = _spin(wf, drive_front, brake_front, uf, lat_f, fz_f, mu_f, h, p)
        wr, fxr, fyr = _spin(wr, drive_rear, brake_rear, ur, lat_r, fz_r, mu_r, h, p)
        fxf = fxf_w * cd - fyf_w * sd
        fyf = fxf_w * sd + fyf_w * cd
        fx_total = fxf + fxr - resist
        ax_dyn = fx_total / m
        dvx = ax_dyn + vy * r
        dvy = (fyf + fyr) / m - vx * r
        dr = (lf * fyf - lr * fyr) / iz
        vx_d, vy_d, r_d = vx + h * dvx, vy + h * dvy, r + h * dr
        # The kinematic bicycle at the centre of gravity, for low speeds (by the total
        # speed: a car sliding sideways is not slow): the longitudinal force of the
        # tyres under the friction limit, no slip.
        weight = (math.hypot(vx, vy) - p[P_BLEND_LO]) / (p[P_BLEND_HI] - p[P_BLEND_LO])
        if weight < 1.0:
            weight = max(0.0, weight)
            limit = mu * m * G
            f_long = thrust - brake * m * p[P_MAX_BRAKE] * (1.0 if vx >= 0.0 else -1.0)
            f_long = max(-limit, min(limit, f_long)) - resist
            vx_k = vx + h * f_long / m
            if vx >= 0.0 and vx_k < 0.0:
                vx_k = 0.0  # the brakes stop the car, never reverse it
            vy_k = vx_k * lr * tan_d / wheelbase
            r_k = vx_k * tan_d / wheelbase
            vx = weight * vx_d + (1.0 - weight) * vx_k
            vy = weight * vy_d + (1.0 - weight) * vy_k
            r = weight * r_d + (1.0 - weight) * r_k
            roll = vx / radius
            wf = weight * wf + (1.0 - weight) * roll
            wr = weight * wr + (1.0 - weight) * roll
            ax = weight * ax_dyn + (1.0 - weight) * (f_long / m)
        else:
            vx, vy, r = vx_d, vy_d, r_d
            ax = ax_dyn
        # Semi-implicit Euler: the pose moves with the new velocities.
        c, s = math.cos(yaw), math.sin(yaw)
        x += h * (vx * c - vy * s)
        y += h * (vx * s + vy * c)
        yaw += h * r
    state[0], state[1] = x, y
    state[2] = math.atan2(math.sin(yaw), math.cos(yaw))
    state[3], state[4], state[5], state[6], state[7], state[8] = vx, vy, r, wf, wr, ax
