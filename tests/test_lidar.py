"""The lidar perception (``benchmarks/harness/lidar.py``): what a planar scanner sees of
moving obstacles, and the association of anonymous observations by the planners that
track them (``potplan.localmap.ours.predict``)."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.harness.lidar import DEPTH_M
from benchmarks.harness.perception import LidarObserver, make_observer
from benchmarks.world.loader import parse_scene
from benchmarks.world.problem import sensor_config
from potplan.localmap.ours.predict import FIRST_TRACK, MotionPredictor
from potplan.problem import Observation, Perception

from support import BASE_2D


def disc(x, y, r=0.3, moving=None):
    way = moving or [[0, x, y]]
    return {"shape": {"circle": {"center": [0, 0], "radius": r}},
            "trajectory": {"waypoints": way}}


def scene(movers, obstacles=(), **sensor):
    return parse_scene({**BASE_2D, "obstacles": list(obstacles), "start": [1, 5],
                        "goal": [9, 5], "moving_obstacles": movers,
                        "sensor": {"max_range": 5.0, "perception": "lidar", **sensor}}, "t")


def lidar(s, seed=1):
    obs = make_observer(s, Perception.LIDAR, sensor_config(s), seed)
    return obs if isinstance(obs, LidarObserver) else None


def test_only_the_side_facing_the_robot_is_seen_without_an_identity():
    s = scene([disc(3.0, 5.0)])
    (o,) = lidar(s).observe((1.0, 5.0), 0.0)
    assert o.ident is None and o.velocity is None
    near = o.polygon[: len(o.polygon) // 2]
    # the hit points lie on the disc's near side (x <= 3), none behind its centre
    assert near[:, 0].max() <= 3.0 + 1e-6 and near[:, 0].min() >= 2.7 - 0.02
    assert o.polygon[:, 0].max() <= 3.0 + DEPTH_M


def test_an_obstacle_behind_another_or_behind_a_wall_is_hidden():
    s = scene([disc(3.0, 5.0), disc(4.5, 5.0, 0.2)])
    assert len(lidar(s).observe((1.0, 5.0), 0.0)) == 1  # the far one is occluded
    wall = {"rectangle": {"min": [2.0, 4.0], "max": [2.2, 6.0]}}
    assert lidar(scene([disc(3.0, 5.0)], [wall])).observe((1.0, 5.0), 0.0) == []
    # out of range: nothing
    assert lidar(scene([disc(8.0, 5.0)])).observe((1.0, 5.0), 0.0) == []


def test_noise_comes_from_the_seed_and_latency_delays_the_scan():
    s = scene([disc(3.0, 5.0)], noise_sigma=0.05)
    a = lidar(s, seed=1).observe((1.0, 5.0), 0.0)[0].polygon
    b = lidar(s, seed=1).observe((1.0, 5.0), 0.0)[0].polygon
    c = lidar(s, seed=2).observe((1.0, 5.0), 0.0)[0].polygon
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    moving = [disc(0, 0, moving=[[0, 3.0, 3.0], [10, 3.0, 8.0]])]  # 0.5 m/s along y
    late = lidar(scene(moving, latency_s=0.3))
    now = lidar(scene(moving))
    assert late.observe((1.0, 5.0), 0.0) == []  # no scan is 0.3 s old yet
    for t in (0.1, 0.2, 0.3):
        seen = late.observe((1.0, 5.0), t)  # at 0.3 s: the scan taken at 0
    expected = now.scan((1.0, 5.0), 0.0)
    assert np.allclose(seen[0].polygon, expected[0].polygon)


def test_anonymous_observations_are_tracked_by_nearest_prediction():
    p = MotionPredictor(1.0)
    sq = np.array([[0.0, 0.0], [0.4, 0.0], [0.4, 0.4], [0.0, 0.4]])
    first = p.associate([Observation(None, sq), Observation(None, sq + [3.0, 0.0])], 0.0)
    a, b = (o.ident for o in first)
    assert a != b and min(a, b) >= FIRST_TRACK
    # a tenth of a second later, both moved 0.1 m, listed the other way round
    later = p.associate([Observation(None, sq + [3.1, 0.0]), Observation(None, sq + [0.1, 0.0])],
                        0.1)
    assert [o.ident for o in later] == [b, a]
    assert p.velocity(a, (sq + [0.1, 0.0]).mean(axis=0), 0.1) == pytest.approx([1.0, 0.0])
    p.velocity(b, (sq + [3.1, 0.0]).mean(axis=0), 0.1)
    # one far from every track starts its own; given identities are kept as they are
    (new,) = p.associate([Observation(None, sq + [0.0, 5.0])], 0.2)
    assert new.ident not in (a, b)
    assert p.associate([Observation(7, sq)], 0.3)[0].ident == 7
