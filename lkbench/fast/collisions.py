"""highway-env's collision response on the fast path: the push two cars get when they
are about to overlap, and the controller that brings a pushed opponent back to its
lane.

On highway-env's roads a contact moves both cars: ``RoadObject.handle_collisions``
finds, by separating axes over the two rectangles and their displacement in the next
simulation step, the shortest translation that parts them, and each car is moved by
half of it at its next step (``Vehicle.step``'s ``impact``), the ego included
(``backends/highway.EgoVehicle``). Without it a fast-path agent that touches traffic
drives on as if nothing happened, where the reference path's is knocked aside
(docs/fast-path.md, "What traffic does to the ego"). SUMO moves neither car, so the
fast path pushes on highway-env's scenarios only.

The lateral controller of highway-env's opponents (``ControlledVehicle.steering_control``)
is here too, as the two functions :mod:`lkbench.fast.highway_traffic` steers them with.
"""

from __future__ import annotations

import math

from numba import njit

#: highway-env's ``Vehicle.LENGTH`` and ``WIDTH`` (m): the size of every car here.
CAR_LENGTH, CAR_WIDTH = 5.0, 2.0
#: highway-env's ControlledVehicle: heading and lateral time constants (s), its
#: look-ahead along the lane (s) and its steering limit (rad).
TAU_HEADING, TAU_LATERAL = 0.2, 0.6
TAU_PURSUIT = 0.5 * TAU_HEADING
MAX_STEERING = math.pi / 3
#: highway-env's ``RoadObject.diagonal`` of a car.
DIAGONAL = math.sqrt(CAR_LENGTH**2 + CAR_WIDTH**2)


@njit(cache=True, nogil=True)
def not_zero(x: float) -> float:
    """highway-env's ``utils.not_zero`` (eps 1e-2)."""
    if abs(x) > 1e-2:
        return x
    return 1e-2 if x >= 0 else -1e-2


@njit(cache=True, nogil=True)
def _corners(x: float, y: float, heading: float):
    """The car's rectangle as ``Vehicle.polygon`` builds it (four corners, x then y)."""
    c, s = math.cos(heading), math.sin(heading)
    hl, hw = CAR_LENGTH / 2, CAR_WIDTH / 2
    px = (-hl, -hl, hl, hl)
    py = (-hw, hw, hw, -hw)
    xs = (c * px[0] - s * py[0] + x, c * px[1] - s * py[1] + x,
          c * px[2] - s * py[2] + x, c * px[3] - s * py[3] + x)  # fmt: skip
    ys = (s * px[0] + c * py[0] + y, s * px[1] + c * py[1] + y,
          s * px[2] + c * py[2] + y, s * px[3] + c * py[3] + y)  # fmt: skip
    return xs, ys


@njit(cache=True, nogil=True)
def _project(xs, ys, nx: float, ny: float) -> tuple[float, float]:
    lo = hi = xs[0] * nx + ys[0] * ny
    for i in range(1, 4):
        p = xs[i] * nx + ys[i] * ny
        lo, hi = min(lo, p), max(hi, p)
    return lo, hi


@njit(cache=True, nogil=True)
def _interval_distance(min_a: float, max_a: float, min_b: float, max_b: float) -> float:
    return min_b - max_a if min_a < min_b else min_a - max_b


@njit(cache=True, nogil=True)
def polygon_contact(ax, ay, ah, bx, by, bh, dax, day, dbx, dby):
    """highway-env's ``utils.are_polygons_intersecting`` of two cars' rectangles, car a
    displaced by (dax, day) and car b by (dbx, dby) over the step: (intersecting, will
    intersect, translation x, translation y), the translation (of a, away from b) 0
    when they will not intersect."""
    axs, ays = _corners(ax, ay, ah)
    bxs, bys = _corners(bx, by, bh)
    intersecting = will_intersect = True
    min_distance = math.inf
    tx = ty = 0.0
    cx = (axs[0] + axs[1] + axs[2] + axs[3]) / 4 - (bxs[0] + bxs[1] + bxs[2] + bxs[3]) / 4
    cy = (ays[0] + ays[1] + ays[2] + ays[3]) / 4 - (bys[0] + bys[1] + bys[2] + bys[3]) / 4
    for polygon in range(2):
        xs, ys = (axs, ays) if polygon == 0 else (bxs, bys)
        for i in range(4):
            j = (i + 1) % 4
            nx, ny = -ys[j] + ys[i], xs[j] - xs[i]
            norm = math.sqrt(nx * nx + ny * ny)
            nx, ny = nx / norm, ny / norm
            min_a, max_a = _project(axs, ays, nx, ny)
            min_b, max_b = _project(bxs, bys, nx, ny)
            if _interval_distance(min_a, max_a, min_b, max_b) > 0:
                intersecting = False
            velocity = nx * (dax - dbx) + ny * (day - dby)
            if velocity < 0:
                min_a += velocity
            else:
                max_a += velocity
            distance = _interval_distance(min_a, max_a, min_b, max_b)
            if distance > 0:
                will_intersect = False
            if not intersecting and not will_intersect:
                break  # highway-env leaves this polygon's edges only
            if abs(distance) < min_distance:
                min_distance = abs(distance)
                sign = 1.0 if cx * nx + cy * ny > 0 else -1.0
                tx, ty = sign * nx, sign * ny
    if not will_intersect:
        return intersecting, False, 0.0, 0.0
    return intersecting, True, min_distance * tx, min_distance * ty


@njit(cache=True, nogil=True)
def push_of(ax, ay, ah, a_speed, bx, by, bh, b_speed, dt):
    """``RoadObject._is_colliding`` of car a (the ego) with car b, each moving at its
    speed along its heading: whether they will overlap, and the translation of a's half
    of the push that parts them (b's is its negative)."""
    if math.hypot(bx - ax, by - ay) > DIAGONAL + a_speed * dt:  # the spherical pre-check
        return False, 0.0, 0.0
    _, will, tx, ty = polygon_contact(
        ax, ay, ah, bx, by, bh,
        a_speed * math.cos(ah) * dt, a_speed * math.sin(ah) * dt,
        b_speed * math.cos(bh) * dt, b_speed * math.sin(bh) * dt,
    )  # fmt: skip
    return will, tx / 2, ty / 2


@njit(cache=True, nogil=True)
def heading_reference(d: float, v: float, heading_ahead: float) -> float:
    """``ControlledVehicle.steering_control``'s heading reference for a car ``d`` m off
    its lane's centre at speed ``v``: the lane's heading at the look-ahead
    (``heading_ahead``) plus the heading that closes the offset in TAU_LATERAL."""
    heading_command = math.asin(min(1.0, max(-1.0, -d / TAU_LATERAL / not_zero(v))))
    return heading_ahead + min(math.pi / 4, max(-math.pi / 4, heading_command))


@njit(cache=True, nogil=True)
def steering_of(heading_error: float, v: float) -> float:
    """The rest of ``steering_control``: the heading error (wrapped) to a heading rate
    (gain 1 / TAU_HEADING), the rate to the bicycle's slip angle, to a steering angle
    within the limit."""
    rate = heading_error / TAU_HEADING
    slip = math.asin(min(1.0, max(-1.0, CAR_LENGTH / 2 / not_zero(v) * rate)))
    return min(MAX_STEERING, max(-MAX_STEERING, math.atan(2 * math.tan(slip))))
