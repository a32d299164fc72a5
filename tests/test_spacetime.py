"""potplan's space-time local search (potplan.localmap.ours.spacetime_search, our extension of
6.2.3): the
predicted occupancy is conservative, plans never enter it, and the local map built on it
avoids crossers and head-on obstacles that the paper's snapshot local map runs into."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from baselines import registry
from benchmarks.harness.dynamic import run_dynamic
from benchmarks.world.loader import parse_scene
from benchmarks.world.problem import scene_problem
from potplan.config import LocalSearch, PotentialAStarConfig
from potplan.localmap.ours.predict import MotionPredictor
from potplan.localmap.ours.spacetime_search import (
    NORMALS,
    MovingHull,
    SpaceTimeSearch,
    cspace_support,
)

from support import BASE_2D

ROBOT = np.array([[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]])


def search(shape=(60, 60), h=0.05, steps=10, position=(1.5, 1.5), stand=0):
    return SpaceTimeSearch((0.0, 0.0), h, np.ones(shape, dtype=bool), position, steps, 0.1,
                           2, stand_steps=stand)


def cspace(poly):
    """The exact C-space obstacle (Minkowski sum with the reflected robot)."""
    pts = (np.asarray(poly)[:, None, :] - ROBOT[None, :, :]).reshape(-1, 2)
    return shapely.convex_hull(shapely.multipoints(pts))


def test_the_support_polygon_contains_the_grown_obstacle_and_hugs_it():
    rng = np.random.default_rng(3)
    for _ in range(20):
        poly = rng.uniform(-1, 1, (6, 2))
        b = cspace_support(poly, ROBOT)
        exact = cspace(poly)
        corners = np.asarray(exact.exterior.coords)
        assert np.all(corners @ NORMALS.T <= b + 1e-9)  # contains the hull
        assert np.allclose((corners @ NORMALS.T).max(axis=0), b)  # every face touches it
        ring = shapely.Polygon(_vertices(b))
        diameter = max(math.dist(p, q) for p in corners for q in corners)
        # two support lines meet at most |pq| / 2 * tan(pi / 16) off the hull's edge pq
        assert ring.hausdorff_distance(exact) <= diameter / 2 * math.tan(math.pi / 16) + 1e-9


def _vertices(b):
    """Corners of the 16-gon {x : NORMALS x <= b} (adjacent faces intersected)."""
    out = []
    for f in range(16):
        g = (f + 1) % 16
        out.append(np.linalg.solve(np.array([NORMALS[f], NORMALS[g]]), [b[f], b[g]]))
    return out


def test_predicted_occupancy_covers_every_cell_the_moving_obstacle_touches():
    s = search()
    poly = np.array([[0.8, 0.2], [1.2, 0.2], [1.2, 0.6], [0.8, 0.6]])
    v = np.array([0.6, 0.9])
    s.add(MovingHull(cspace_support(poly, ROBOT), v))
    h = s.h
    for k in range(s.steps):
        for tau in np.linspace(k * 0.1, (k + 1) * 0.1, 5):
            region = cspace(poly + v * tau)
            for i in range(60):
                for j in range(60):
                    # only cells the robot can reach by then are marked
                    if max(abs(i - s.start[0]), abs(j - s.start[1])) > (k + 1) * 2:
                        continue
                    cell = box(i * h, j * h, (i + 1) * h, (j + 1) * h)
                    if cell.intersects(region):
                        assert s.occ[k, i, j], (k, i, j)


def test_far_cells_are_not_marked():
    s = search()
    s.add(MovingHull(cspace_support(np.array([[0.1, 0.1], [0.3, 0.1], [0.3, 0.3]]), ROBOT),
                     np.zeros(2)))
    assert s.occ[:, 40:, 40:].sum() == 0 and s.occ.any()


def test_a_plan_never_enters_a_cell_predicted_occupied_at_its_step():
    s = search(position=(0.525, 1.525))
    wall = np.array([[1.0, 0.0], [1.2, 0.0], [1.2, 3.0], [1.0, 3.0]])  # crossing the way
    s.add(MovingHull(cspace_support(wall - [0, 2.5], ROBOT), np.array([0.0, 3.0])))
    goal = np.hypot(*np.meshgrid(np.arange(60) - 50, np.arange(60) - 30, indexing="ij"))
    plan = s.plan((0.525, 1.525), goal)
    assert plan.safe_steps == s.steps
    for k in range(1, len(plan.cells)):
        i, j = plan.cells[k]
        assert not s.occ[k - 1, i, j]
        assert max(abs(plan.cells[k] - plan.cells[k - 1])) <= 2


def test_with_nothing_in_the_way_the_plan_heads_for_the_cost_minimum_at_full_speed():
    s = search(position=(0.525, 1.525))
    goal = np.hypot(*np.meshgrid(np.arange(60) - 50, np.arange(60) - 30, indexing="ij"))
    plan = s.plan((0.525, 1.525), goal)
    assert tuple(plan.cells[-1]) == (10 + 2 * s.steps, 30)
    assert plan.waypoint == pytest.approx((0.625, 1.525))


def test_when_nothing_is_safe_the_robot_flees_away_from_the_obstacle():
    s = search(position=(1.525, 1.525))
    blob = np.array([[1.3, 1.3], [1.7, 1.3], [1.7, 1.7], [1.3, 1.7]]) + [0.35, 0.0]
    hull = MovingHull(cspace_support(blob, ROBOT), np.array([-1.0, 0.0]))
    s.add(hull)
    plan = s.plan((1.525, 1.525), np.zeros((60, 60)))
    assert plan.safe_steps < s.steps
    q = s.flee((1.525, 1.525), np.zeros((60, 60)))
    assert q[0] < 1.525  # away from an obstacle coming from +x


def test_a_stand_check_prefers_an_end_cell_out_of_the_obstacles_way():
    s = search(position=(1.525, 1.525), steps=4, stand=10)
    lane = np.array([[2.0, -3.0], [2.4, -3.0], [2.4, -2.6], [2.0, -2.6]])
    s.add(MovingHull(cspace_support(lane, ROBOT), np.array([0.0, 3.0])))  # up x = 2.2
    cost = np.tile(np.abs(np.arange(60) - 44)[:, None], (1, 60)).astype(float)  # x = 2.2
    plan = s.plan((1.525, 1.525), cost)
    end = s.center(plan.cells[-1])
    assert abs(end[0] - 2.2) > 0.45  # not parked in the lane the box comes up


def test_the_predictor_estimates_acceleration_from_a_turn():
    p = MotionPredictor(1.0)
    c = np.array([0.0, 0.0])
    assert p.estimate(1, c, 0.0) == (None, 0.0)
    v, a = p.estimate(1, c + [0.1, 0.0], 0.1)
    assert v == pytest.approx([1.0, 0.0]) and a == 0.0
    v, a = p.estimate(1, c + [0.1, 0.1], 0.2)  # turned by 90 degrees
    assert v == pytest.approx([0.0, 1.0]) and a == pytest.approx(math.sqrt(2) / 0.1)


def test_config_takes_the_local_search_by_name_and_records_it_as_text():
    cfg = PotentialAStarConfig(local_search="swept")
    assert cfg.local_search is LocalSearch.SWEPT
    assert cfg.to_dict()["local_search"] == "swept"
    with pytest.raises(ValueError):
        PotentialAStarConfig(local_search="teleport")


def head_on(speed):
    """A box coming straight at the robot along its start-goal line."""
    square = [[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]]
    mover = {"shape": {"polygon": square},
             "trajectory": {"waypoints": [[0.0, 8.5, 5.0], [7.5 / speed, 1.0, 5.0]],
                            "mode": "hold"}}
    data = {**BASE_2D, "obstacles": [], "start": [0.8, 5.0], "goal": [9.2, 5.0],
            "moving_obstacles": [mover],
            "sensor": {"beams": 16, "max_range": 2.0, "beam_width_deg": 15.0,
                       "noise_sigma": 0.0}}
    return parse_scene(data, "head-on.yaml")


def drive(name, scene, cfg=None):
    spec = registry.get(name)
    return run_dynamic(scene, scene_problem(scene), spec, spec.config, 0, 60.0, cfg)


@pytest.mark.parametrize("speed", [0.6, 1.0])
def test_potplan_steps_aside_for_a_head_on_obstacle_the_paper_local_map_hits(speed):
    scene = head_on(speed)
    ours = drive("potplan", scene)  # under the loop's robot model (2.5 m/s^2)
    assert ours.reached and ours.collisions == 0
    paper = drive("potplan-paper", scene)
    assert paper.collisions > 0 or not paper.reached


def test_the_robots_stopping_distance_grows_every_obstacle_at_every_step():
    # a standing box: with robot_margin 0.2 m (1 m/s at 2.5 m/s^2: v^2 / 2a) its marked
    # cells reach 0.2 m further on every side, at every step, the cap on the prediction
    # error notwithstanding (it bounds the obstacle's error, not the robot's)
    square = np.array([[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]) + [1.5, 1.5]
    hull = MovingHull(cspace_support(square, ROBOT), np.zeros(2))

    def marked(margin):
        s = SpaceTimeSearch((0.0, 0.0), 0.05, np.ones((60, 60), dtype=bool), (1.5, 1.5), 20,
                            0.1, 2, max_margin=0.0, stand_steps=0, robot_margin=margin)
        s.mark([hull])
        cols = np.flatnonzero(s.occ[-1].any(axis=1))  # the last step: within the reach
        return s.occ, 0.05 * (cols[-1] - cols[0] + 1)

    plain, width = marked(0.0)
    grown, wider = marked(0.2)
    assert (grown >= plain).all() and grown.sum() > plain.sum()
    assert wider - width == pytest.approx(0.4, abs=0.1 + 1e-9)  # 0.2 m each side, +- a cell


def test_the_local_map_reads_its_stopping_distance_from_its_own_last_cycle():
    geo = head_on(1.0).planning_geometry(moving=False)
    from potplan.localmap import local_map

    kinematic = local_map(geo, PotentialAStarConfig())
    limited = local_map(geo, PotentialAStarConfig(), accel_mps2=2.5)
    for lm in (kinematic, limited):
        assert lm._stopping_distance((1.0, 5.0), 0.0) == 0.0  # no last cycle yet
    assert kinematic._stopping_distance((1.1, 5.0), 0.1) == 0.0  # changes speed at once
    # 0.1 m in 0.1 s: 1 m/s, so 0.1 m during the period, then 1 / (2 * 2.5) = 0.2 m
    assert limited._stopping_distance((1.1, 5.0), 0.1) == pytest.approx(0.3)
