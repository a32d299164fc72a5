"""The judge's own geometry (benchmarks.world.shapes) against GEOS and exact cases: what
certifies a path must itself be right, independently of potplan's geometry."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPoint, Polygon

from benchmarks.world.shapes import (
    batch_state_checker,
    cell_rectangles,
    convex_parts,
    grown,
    hull_2d,
    hull_3d,
    small_hull_2d,
    width_2d,
)


@pytest.mark.parametrize("seed", range(20))
def test_both_2d_hulls_are_geos_hull_counter_clockwise(seed):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(int(rng.integers(3, 12)), 2))
    ref = MultiPoint(pts).convex_hull
    for hull in (hull_2d(pts), np.asarray(small_hull_2d(pts.tolist()))):
        poly = Polygon(hull)
        assert poly.is_valid and poly.exterior.is_ccw
        assert poly.symmetric_difference(ref).area < 1e-12
        assert len(hull) == len(ref.exterior.coords) - 1  # no collinear vertex kept


def test_hull_3d_faces_point_outward():
    pts = np.random.default_rng(3).normal(size=(30, 3))
    v, f = hull_3d(pts)
    centre = v.mean(axis=0)
    for a, b, c in f:
        n = np.cross(v[b] - v[a], v[c] - v[a])
        assert np.dot(n, v[a] - centre) > 0
    with pytest.raises(ValueError):
        hull_3d([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])  # coplanar


def test_convex_parts_cover_the_polygon_exactly_with_convex_pieces():
    u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    parts = [Polygon(p) for p in convex_parts(u)]
    assert all(abs(p.convex_hull.area - p.area) < 1e-12 for p in parts)
    assert shapely.union_all(parts).symmetric_difference(u).area < 1e-12
    assert sum(p.area for p in parts) == pytest.approx(u.area)  # no overlaps


def test_width_and_minkowski_sum_against_closed_forms():
    assert width_2d([[0, 0], [4, 0], [4, 1], [0, 1]]) == pytest.approx(1.0)
    assert width_2d([[0, 0], [2, 0], [1, 3 ** 0.5]]) == pytest.approx(3 ** 0.5)
    square = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
    # an L-shaped obstacle grown by a unit square: the L dilated by 0.5 in the max norm
    ell = [[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]]
    g = grown(ell, square)
    ref = Polygon(ell).buffer(0.5, cap_style="square", join_style="mitre")
    assert g.symmetric_difference(ref).area < 1e-9
    # a robot whose reference point is off-centre: O (+) (-R), not O (+) R
    tri = [[0, 0], [1, 0], [0, 1]]
    moved = grown([[5, 5], [6, 5], [6, 6], [5, 6]], tri)
    assert moved.bounds == pytest.approx((4, 4, 6, 6))


def test_cell_rectangles_are_exactly_the_blocked_cells():
    blocked = np.random.default_rng(5).random((23, 17)) < 0.3
    rects = cell_rectangles(blocked, (2.0, -1.0), 0.5)
    union = shapely.union_all([shapely.box(*r) for r in rects])
    cells = shapely.union_all([shapely.box(2 + 0.5 * i, -1 + 0.5 * j, 2.5 + 0.5 * i,
                                           -0.5 + 0.5 * j) for i, j in np.argwhere(blocked)])
    assert union.symmetric_difference(cells).area < 1e-9
    assert sum(shapely.box(*r).area for r in rects) == pytest.approx(cells.area)
    assert len(rects) < blocked.sum()  # merged


def test_the_batch_checker_frees_touching_and_refuses_entering():
    robot = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
    check = batch_state_checker([[[4, 0], [6, 0], [6, 6], [4, 6]]], robot, (0, 0), (10, 10))
    free = check.states_free([[3.5, 3], [3.51, 3], [1, 1], [11, 1], [8, 8]])
    assert free.tolist() == [True, False, True, False, True]
    clearance = batch_state_checker([[[4, 0], [6, 0], [6, 6], [4, 6]]], robot, (0, 0),
                                    (10, 10), tol=-0.1)
    assert clearance.states_free([[3.45, 3], [3.35, 3]]).tolist() == [False, True]
