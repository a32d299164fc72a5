"""Convex hulls, Minkowski sums and convex pieces (paper 6.2.2.2-6.2.2.3)."""

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPoint, Polygon

from potplan.globalmap.geometry import (
    convex_hull_2d,
    convex_hull_3d,
    convex_pieces,
    grow_polygon,
    is_convex,
    minimum_width_2d,
    minkowski_sum_convex,
    reflect,
)

points2 = st.lists(st.tuples(st.integers(-50, 50), st.integers(-50, 50)), min_size=3, max_size=40)


@given(points2)
def test_hull_2d_matches_shapely(pts):
    ref = MultiPoint(pts).convex_hull
    h = convex_hull_2d(pts)
    if ref.geom_type != "Polygon":
        assert len(h) < 3
        return
    assert Polygon(h).equals(ref)
    assert is_convex(h)
    assert Polygon(h).exterior.is_ccw


@settings(max_examples=50, deadline=None)  # the first example imports scipy
@given(st.lists(st.tuples(*[st.integers(-20, 20)] * 3), min_size=4, max_size=30, unique=True))
def test_hull_3d_contains_points_and_is_closed(pts):
    pts = np.asarray(pts, float)
    try:
        v, f = convex_hull_3d(pts)
    except ValueError:
        # only allowed for coplanar input
        c = pts - pts[0]
        assert np.linalg.matrix_rank(c, tol=1e-9) < 3
        return
    # every input point is inside or on every face plane (outward normals)
    for a, b, c in f:
        n = np.cross(v[b] - v[a], v[c] - v[a])
        assert np.all((pts - v[a]) @ n <= 1e-6 * np.linalg.norm(n) * 40)
    # closed 2-manifold: each directed edge appears once, its reverse once
    edges = {(int(x), int(y)) for a, b, c in f for x, y in ((a, b), (b, c), (c, a))}
    assert all((y, x) in edges for x, y in edges)
    assert len(edges) == 3 * len(f)


def test_minkowski_sum_of_squares_is_square_of_summed_size():
    a = [[0, 0], [1, 0], [1, 1], [0, 1]]
    r = [[-0.25, -0.25], [0.25, -0.25], [0.25, 0.25], [-0.25, 0.25]]
    m = Polygon(minkowski_sum_convex(a, reflect(r)))
    assert m.equals(Polygon([(-0.25, -0.25), (1.25, -0.25), (1.25, 1.25), (-0.25, 1.25)]))


def test_grown_obstacle_is_where_the_robot_overlaps_the_obstacle():
    # definition of the C-space obstacle: q in O (+) (-R)  <=>  (R + q) meets O
    rng = np.random.default_rng(3)
    obstacle = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]  # a U
    robot = [[-0.3, -0.2], [0.4, 0.0], [-0.3, 0.25]]
    grown = grow_polygon(obstacle, robot)
    obs = Polygon(obstacle)
    for q in rng.uniform(-1, 4, (400, 2)):
        placed = Polygon(np.asarray(robot) + q)
        d = grown.exterior.distance(shapely.Point(q))
        if d < 1e-6:
            continue
        assert grown.contains(shapely.Point(q)) == placed.intersects(obs)


def test_hull_option_closes_the_u():
    obstacle = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
    robot = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]]
    inside_u = shapely.Point(1.5, 2.5)
    assert not grow_polygon(obstacle, robot, exact=True).contains(inside_u)
    assert grow_polygon(obstacle, robot, exact=False).contains(inside_u)


@settings(max_examples=60)
@given(st.integers(0, 10_000))
def test_convex_pieces_cover_star_polygons_exactly(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 12))
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(0.3, 1.0, n)
    poly = Polygon(np.c_[r * np.cos(ang), r * np.sin(ang)])
    if not poly.is_valid or poly.area < 1e-6:
        return
    pieces = [Polygon(p) for p in convex_pieces(poly)]
    assert all(is_convex(np.asarray(p.exterior.coords)[:-1]) for p in pieces)
    assert abs(sum(p.area for p in pieces) - poly.area) < 1e-9
    assert shapely.union_all(pieces).symmetric_difference(poly).area < 1e-9


def test_minimum_width():
    assert minimum_width_2d([[0, 0], [4, 0], [4, 1], [0, 1]]) == 1.0
    tri = [[0, 0], [2, 0], [1, np.sqrt(3)]]
    assert np.isclose(minimum_width_2d(tri), np.sqrt(3))


@settings(max_examples=150, deadline=None)
@given(st.lists(points2, min_size=1, max_size=5))
def test_edge_halfspaces_of_many_hulls_are_each_polygon_exactly(sets):
    # halfspaces_2d (the exact checker's faces): for each hull with area, one unit outward
    # normal per edge, both ends of the edge on its line, and the hull is {x : n.x <= d};
    # a hull without area (a point or a segment) has no faces
    from potplan.globalmap.ragged import convex_hulls_2d, halfspaces_2d, ragged, split

    verts, owner = ragged([np.asarray(s, dtype=float) for s in sets])
    hv, ho = convex_hulls_2d(verts, owner, len(sets))
    normals, offsets, face_owner = halfspaces_2d(hv, ho)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    rng = np.random.default_rng(len(hv))
    for k, hull in enumerate(split(hv, ho, len(sets))):
        n, d = normals[face_owner == k], offsets[face_owner == k]
        if len(hull) < 3:
            assert len(d) == 0
            continue
        assert len(d) == len(hull)
        ends = np.stack([hull, np.roll(hull, -1, axis=0)], axis=1)  # edge i: i -> i + 1
        assert np.allclose(np.einsum("ij,ikj->ik", n, ends), d[:, None])
        poly = Polygon(hull)
        for q in rng.uniform(-60, 60, size=(40, 2)):
            inside = bool(np.all(n @ q <= d + 1e-9))
            if poly.exterior.distance(shapely.Point(q)) > 1e-6:
                assert inside == poly.contains(shapely.Point(q))
