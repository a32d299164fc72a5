"""Path metrics: OMPL's smoothness, turning, clearance, certification."""

import math

import pytest
from ompl import geometric as og

from benchmarks.harness.metrics import path_metrics, smoothness, turning_angle
from benchmarks.world.collision import CollisionWorld
from benchmarks.world.loader import parse_scene
from benchmarks.world.ompl_setup import make_setup

from support import BASE_2D

SCENE = parse_scene({**BASE_2D, "obstacles": [{"rectangle": {"min": [4, 0], "max": [6, 8]}}]},
                    "m")


def test_smoothness_equals_ompls():
    ss = make_setup(SCENE)
    si = ss.getSpaceInformation()
    pts = [(1.0, 1.0), (3.0, 8.5), (7.0, 8.6), (9.0, 9.0), (9.5, 8.0)]
    path = og.PathGeometric(si)
    st = si.allocState()
    for x, y in pts:
        st[0], st[1] = x, y
        path.append(st)
    assert smoothness(pts) == pytest.approx(path.smoothness(), rel=1e-12)
    assert smoothness([(0, 0), (1, 0), (2, 0)]) == 0.0


def test_turning_angle():
    assert turning_angle([(0, 0), (1, 0), (1, 1), (0, 1)]) == pytest.approx(math.pi)


def test_metrics_of_a_free_and_a_colliding_path():
    world = CollisionWorld(SCENE)
    good = path_metrics(world, [(1, 1), (3.5, 8.5), (6.5, 8.5), (9, 9)])
    assert good.certified and good.segments == 3
    assert good.length_m == pytest.approx(math.hypot(2.5, 7.5) + 3 + math.hypot(2.5, 0.5))
    assert 0 < good.clearance_min_m <= good.clearance_mean_m
    assert good.clearance_min_m == pytest.approx(0.3, abs=0.02)  # 0.5 m from the wall top
    bad = path_metrics(world, [(1, 1), (9, 1)])
    assert not bad.certified and bad.clearance_min_m == 0.0
