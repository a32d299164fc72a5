"""The fcl collision world against shapely ground truth and dense sampling."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from benchmarks.world.collision import CollisionWorld
from benchmarks.world.loader import parse_scene
from benchmarks.world.scene import Grid, grid_rectangles, shape_polygon

from support import BASE_2D

CLUTTER = {
    **BASE_2D,
    "robot": {"polygon": [[-0.3, -0.2], [0.35, 0.0], [-0.3, 0.25], [-0.1, 0.0]]},  # non-convex
    "obstacles": [
        {"rectangle": {"min": [4, 4], "max": [6, 6]}},
        {"polygon": [[1, 6], [3, 6], [2, 8]]},
        {"polygon": [[6, 1], [9, 1], [9, 3.5], [8.3, 3.5], [8.3, 1.6], [6.7, 1.6],
                     [6.7, 3.5], [6, 3.5]]},  # a U
        {"circle": {"center": [2.5, 3], "radius": 0.7}},
    ],
    "grid": {"origin": [7, 6], "cell_size": 0.5, "rows": ["@@..", ".@..", "...@"]},
}


@pytest.fixture(scope="module")
def world():
    return CollisionWorld(parse_scene(CLUTTER, "clutter"))


_UNION = {}


def obstacle_union(world):
    key = id(world)
    if key not in _UNION:
        s = world.scene
        obstacles = [shape_polygon(o) for o in s.obstacles]
        if s.grid is not None:
            obstacles += [shapely.box(*r) for r in grid_rectangles(s.grid)]
        union = shapely.union_all(obstacles)
        shapely.prepare(union)
        _UNION[key] = union
    return _UNION[key]


def truth_many(world, qs):
    """Shapely ground truth for many states: (free, distance of boundary to obstacles,
    distance of robot to obstacles)."""
    qs = np.asarray(qs, dtype=float).reshape(-1, 2)
    pts = world.scene.robot.points()
    robots = shapely.polygons(pts[None, :, :] + qs[:, None, :])
    union = obstacle_union(world)
    free = ~shapely.intersects(robots, union)
    margin = shapely.distance(shapely.boundary(robots), union)
    return free, margin, shapely.distance(robots, union)


def truth(world, q):
    free, margin, dist = truth_many(world, [q])
    return bool(free[0]), float(margin[0]), float(dist[0])


@settings(max_examples=1500, deadline=None)
@given(st.floats(0, 10), st.floats(0, 10))
def test_is_valid_matches_shapely(world, x, y):
    free, margin, _ = truth(world, np.array([x, y]))
    if margin < 1e-6:  # touching: either answer is numerically right
        return
    assert world.is_valid((x, y)) == free


def test_batched_validity_matches_single(world):
    q = np.random.default_rng(0).uniform(0, 10, (300, 2))
    assert list(world.valid_many(q)) == [world.is_valid(p) for p in q]


def test_batched_validity_is_exact_for_a_non_convex_robot_and_a_partial_grid(world):
    # the batch answers the static map with potplan's compiled tests (grown polygons, the
    # grid's blocked cells piece by piece of the non-convex robot), not with fcl: it must
    # agree with the shapely truth wherever the robot does not just touch an obstacle
    q = np.random.default_rng(1).uniform(-0.5, 10.5, (5000, 2))
    free, margin, _ = truth_many(world, q)
    inside = np.all((q >= 0) & (q <= 10), axis=1)
    batch = world.valid_many(q)
    clear = margin >= 1e-6
    assert (batch[clear] == (free & inside)[clear]).all()
    assert (~batch[~inside]).all()
    view = world.with_obstacles([np.array([[1.0, 1], [2, 1], [2, 2], [1, 2]])])
    assert not view.valid_many([[1.5, 1.5]])[0] and world.valid_many([[1.5, 1.5]])[0]


def test_out_of_bounds_is_invalid(world):
    assert not world.is_valid((-0.01, 5.0)) and not world.is_valid((5.0, 10.5))


@settings(max_examples=300, deadline=None)
@given(st.floats(0.5, 9.5), st.floats(0.5, 9.5), st.floats(0.5, 9.5), st.floats(0.5, 9.5))
def test_segment_valid_matches_dense_sampling(world, x0, y0, x1, y1):
    a, b = np.array([x0, y0]), np.array([x1, y1])
    n = max(2, int(np.linalg.norm(b - a) / 0.002))
    ts = np.linspace(0, 1, n)[:, None]
    free, margin, _ = truth_many(world, a + (b - a) * ts)
    if margin.min() < 1e-3:
        return  # grazing contact: below the sampling's own resolution
    assert world.segment_valid(a, b) == bool(free.all())


def test_thin_wall_missed_by_coarse_sampling_is_caught():
    d = {**BASE_2D, "robot": {"polygon": [[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05],
                                          [-0.05, 0.05]]},
         "obstacles": [{"rectangle": {"min": [5.0, 0], "max": [5.02, 10]}}]}
    w = CollisionWorld(parse_scene(d, "thin"))
    a, b = np.array([4.5, 5.0]), np.array([5.5, 5.0])
    coarse = [w.is_valid(a + (b - a) * t) for t in np.linspace(0, 1, 6)]  # 0.2 m steps
    assert all(coarse)  # sampling at 0.2 m steps over a 0.12 m C-space wall sees nothing
    assert not w.segment_valid(a, b)
    assert w.thinnest_feature() == pytest.approx(0.12)


def test_clearance_matches_shapely(world):
    qs = np.random.default_rng(1).uniform(0, 10, (200, 2))
    for q, free, dist in zip(qs, *truth_many(world, qs)[::2]):
        c = world.clearance(q)
        if free:
            assert c == pytest.approx(dist, abs=1e-6)
        else:
            assert c == 0.0


def test_grid_rectangles_cover_exactly_the_blocked_cells():
    rng = np.random.default_rng(5)
    rows = ["".join("@" if v else "." for v in r) for r in rng.random((17, 23)) < 0.35]
    g = Grid((1.0, -2.0), 0.25, tuple(rows))
    rects = [shapely.box(*r) for r in grid_rectangles(g)]
    cells = [shapely.box(1.0 + c * 0.25, -2.0 + (16 - r) * 0.25, 1.0 + (c + 1) * 0.25,
                         -2.0 + (17 - r) * 0.25)
             for r in range(17) for c in range(23) if rows[r][c] == "@"]
    assert shapely.union_all(rects).symmetric_difference(shapely.union_all(cells)).area < 1e-9
    assert sum(r.area for r in rects) == pytest.approx(sum(c.area for c in cells))
    assert len(rects) < len(cells)


def test_3d_boxes_and_convex_sets_against_analytic_overlap():
    d = {"name": "v", "workspace": {"min": [0, 0, 0], "max": [4, 4, 4]},
         "robot": {"box": [0.4, 0.2, 0.6]}, "start": [0.5, 0.5, 0.5], "goal": [3.5, 3.5, 3.5],
         "obstacles": [{"box": {"min": [1, 1, 0], "max": [2, 2.5, 3]}},
                       {"convex": [[3, 0, 0], [4, 0, 0], [3, 1, 0], [3, 0, 1], [4, 1, 1]]}]}
    w = CollisionWorld(parse_scene(d, "3d"))
    half = np.array([0.2, 0.1, 0.3])
    rng = np.random.default_rng(2)
    for q in rng.uniform(0, 4, (800, 3)):
        lo, hi = q - half, q + half
        overlap = np.all(lo < [2, 2.5, 3]) and np.all(hi > [1, 1, 0])
        gap = np.min(np.r_[np.abs(lo - [2, 2.5, 3]), np.abs(hi - [1, 1, 0])])
        if gap < 1e-6 or q[0] > 2.6:  # skip touching and the convex set's region
            continue
        assert w.is_valid(q) == (not overlap)
    # segment through the box is caught, around it passes
    assert not w.segment_valid((0.5, 1.7, 1.0), (2.5, 1.7, 1.0))
    assert w.segment_valid((0.5, 3.2, 1.0), (2.5, 3.2, 1.0))
    assert not w.is_valid((3.2, 0.2, 0.2))  # inside the convex point set


MOVING = {
    **BASE_2D,
    "obstacles": [],
    "moving_obstacles": [
        {"shape": {"rectangle": {"min": [-0.3, -0.3], "max": [0.3, 0.3]}},
         "trajectory": {"waypoints": [[0, 5, 0.5], [4, 5, 9.5]], "mode": "pingpong"}}],
}


def test_moving_obstacle_pose_and_state_checks():
    w = CollisionWorld(parse_scene(MOVING, "moving"))
    assert list(w.moving_offsets(2.0)[0]) == [5.0, 5.0]
    assert not w.is_valid((5.0, 5.0), t=2.0)
    assert w.is_valid((5.0, 5.0), t=0.0)
    assert not w.is_valid((5.0, 5.0), t=6.0)  # coming back down


def test_swept_check_against_moving_obstacle_matches_fine_time_sampling():
    w = CollisionWorld(parse_scene(MOVING, "moving"))
    rng = np.random.default_rng(7)
    for _ in range(60):
        a, b = rng.uniform(1, 9, 2), rng.uniform(1, 9, 2)
        t0 = float(rng.uniform(0, 8))
        t1 = t0 + float(rng.uniform(0.1, 3))
        ts = np.linspace(t0, t1, 1500)
        sampled = all(w.is_valid(a + (b - a) * (t - t0) / (t1 - t0), t) for t in ts)
        exact = w.segment_valid(a, b, t0, t1)
        if sampled != exact:
            # only a grazing contact may differ: check the closest approach is tiny
            gaps = [w.clearance(a + (b - a) * (t - t0) / (t1 - t0), t) for t in ts]
            assert min(gaps) < 1e-2
        # the exact check is never more permissive than sampling
        assert not (exact and not sampled)


def test_robot_standing_still_while_obstacle_passes_through():
    w = CollisionWorld(parse_scene(MOVING, "moving"))
    assert not w.segment_valid((5.0, 5.0), (5.0, 5.0), 0.0, 4.0)
    assert w.segment_valid((2.0, 5.0), (2.0, 5.0), 0.0, 4.0)


def test_path_valid_and_counters(world):
    before = world.segment_checks
    assert world.path_valid([(0.5, 0.5), (0.5, 9.5), (3.5, 9.5)])
    assert not world.path_valid([(0.5, 0.5), (9.5, 9.5)])
    assert world.segment_checks >= before + 3


def _reference_hull(points) -> np.ndarray:
    """The monotone chain on numpy rows, as convex_hull_2d was before it ran on floats."""
    pts = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    if len(pts) <= 2:
        return pts

    def chain(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) -
                                     (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    return np.array(chain(pts)[:-1] + chain(pts[::-1])[:-1])


def test_the_swept_hull_of_the_certifier_equals_the_reference_monotone_chain():
    from potplan.globalmap.geometry import convex_hull_2d

    rng = np.random.default_rng(0)
    for k in range(3000):
        pts = rng.normal(size=(int(rng.integers(1, 20)), 2))
        if k % 3 == 0:
            pts = np.round(pts, 1)  # repeated and collinear points
        if k % 5 == 0:
            pts = np.vstack([pts, pts + [1.0, 0.0]])  # a piece and its translate
        a, b = convex_hull_2d(pts), _reference_hull(pts)
        assert a.shape == b.shape and np.allclose(a, b)
