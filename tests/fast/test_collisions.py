"""The fast path's collision response against highway-env's own functions: the same
contacts, the same pushes (``lkbench.fast.collisions``)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from highway_env.road.road import Road, RoadNetwork
from highway_env.utils import are_polygons_intersecting
from highway_env.vehicle.kinematics import Vehicle

from lkbench.fast.collisions import CAR_LENGTH, CAR_WIDTH, polygon_contact, push_of


def _pairs(n: int, spread: float):
    """n random pairs of cars near each other: positions, headings, speeds."""
    rng = np.random.default_rng(7)
    for _ in range(n):
        a = (*rng.uniform(-1, 1, 2), rng.uniform(-math.pi, math.pi), rng.uniform(0, 30))
        b = (*rng.uniform(-spread, spread, 2), rng.uniform(-math.pi, math.pi), rng.uniform(0, 30))
        yield a, b


def _road() -> Road:
    """A road for highway-env's vehicles to be on (they look their lane up)."""
    return Road(RoadNetwork.straight_road_network(1, start=-100.0, length=200.0),
                record_history=False)  # fmt: skip


def test_cars_are_highway_env_cars():
    assert (CAR_LENGTH, CAR_WIDTH) == (Vehicle.LENGTH, Vehicle.WIDTH)


def test_polygon_contact_is_highway_envs():
    """Over 2,000 pairs (touching, about to touch, apart): the same two flags and the
    same translation as ``utils.are_polygons_intersecting``."""
    road = _road()
    kinds = set()
    for (ax, ay, ah, av), (bx, by, bh, bv) in _pairs(2000, 6.0):
        a, b = Vehicle(road, [ax, ay], ah, av), Vehicle(road, [bx, by], bh, bv)
        da, db = a.velocity * 0.1, b.velocity * 0.1
        expected = are_polygons_intersecting(a.polygon(), b.polygon(), da, db)
        got = polygon_contact(ax, ay, ah, bx, by, bh, *da, *db)
        assert got[:2] == expected[:2]
        kinds.add(got[:2])
        if expected[1]:
            assert np.allclose(got[2:], expected[2], rtol=0, atol=1e-12)
        else:
            assert got[2:] == (0.0, 0.0)
    assert kinds == {(True, True), (False, True), (False, False)}


@pytest.mark.parametrize("dt", [0.0, 0.02, 0.5])
def test_a_pair_is_pushed_as_highway_env_pushes_it(dt):
    """``push_of`` against ``handle_collisions`` of two highway-env vehicles: half the
    translation to the first, the other half (negated) to the second, none when the
    pair will not meet (the spherical pre-check included)."""
    road = _road()
    pushed = 0
    for (ax, ay, ah, av), (bx, by, bh, bv) in _pairs(1000, 8.0):
        a, b = Vehicle(road, [ax, ay], ah, av), Vehicle(road, [bx, by], bh, bv)
        a.handle_collisions(b, dt)
        will, px, py = push_of(ax, ay, ah, av, bx, by, bh, bv, dt)
        assert will == (a.impact is not None)
        if will:
            pushed += 1
            assert np.allclose((px, py), a.impact, rtol=0, atol=1e-12)
            assert np.allclose((-px, -py), b.impact, rtol=0, atol=1e-12)
    assert 100 < pushed < 1000
