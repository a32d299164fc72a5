"""Scan-line fill (paper 6.2.2.4) against shapely's closed point-in-polygon."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from potplan.globalmap.scanline import OBSTACLE, fill_convex_3d, fill_polygon

N = 24  # cells per side; resolution 1, so cell centres are at k + 0.5


def filled(polygon, pad=1):
    pot = np.zeros((N + 2 * pad, N + 2 * pad), dtype=np.int32)
    fill_polygon(pot, polygon, (0.0, 0.0), 1.0, pad)
    return pot[pad:-pad, pad:-pad] == OBSTACLE, pot


def reference(polygon):
    xs = np.arange(N) + 0.5
    gx, gy = np.meshgrid(xs, xs, indexing="ij")
    poly = Polygon(polygon)
    inside = shapely.intersects_xy(poly, gx, gy)  # closed: boundary counts
    near = shapely.distance(poly.boundary, shapely.points(gx, gy))
    return inside, near


def random_polygon(rng, snap):
    n = int(rng.integers(3, 14))
    c = rng.uniform(6, 18, 2)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(1.0, 7.0, n)
    pts = c + np.c_[r * np.cos(ang), r * np.sin(ang)]
    if snap:  # vertices on scan lines and cell-centre columns, horizontal edges likely
        pts = np.round(pts * 2) / 2
    return pts


@settings(max_examples=1500, deadline=None)
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_scanline_matches_closed_point_in_polygon(seed, snap):
    rng = np.random.default_rng(seed)
    pts = random_polygon(rng, snap)
    poly = Polygon(pts)
    if not poly.is_valid or poly.area < 1e-6:
        return
    got, pot = filled(pts)
    want, near = reference(pts)
    exact_boundary = near == 0
    decided = (near > 1e-7) | exact_boundary
    assert np.array_equal(got[decided], want[decided])
    assert got[exact_boundary].all()  # boundary centres are filled
    # the padding (outside the workspace) is never written
    assert (pot[0, :] == 0).all() and (pot[-1, :] == 0).all()


@pytest.mark.parametrize("polygon", [
    [(2.5, 2.5), (10.5, 2.5), (10.5, 8.5), (2.5, 8.5)],          # edges on centre lines
    [(5.5, 1.5), (9.5, 5.5), (5.5, 9.5), (1.5, 5.5)],            # extrema on scan lines
    [(1.5, 1.5), (8.5, 1.5), (8.5, 4.5), (4.5, 4.5), (4.5, 8.5), (1.5, 8.5)],  # L, runs
    [(2.5, 2.5), (6.5, 6.5), (10.5, 2.5), (10.5, 10.5), (2.5, 10.5)],  # concave extremum
    [(3.0, 2.5), (7.0, 2.5), (7.0, 5.5), (5.0, 3.5), (3.0, 5.5)],       # horizontal bottom
])
def test_vertex_rule_cases(polygon):
    got, _ = filled(polygon)
    want, _ = reference(polygon)
    assert np.array_equal(got, want)


def test_fill_is_clipped_to_the_workspace():
    got, pot = filled([(-5, -5), (5.2, -5), (5.2, 30), (-5, 30)])
    assert got[:5, :].all() and not got[5:, :].any()
    assert (pot[0, :] == 0).all()


def test_3d_layers_match_point_in_box():
    n, pad = 12, 1
    pot = np.zeros((n + 2,) * 3, dtype=np.int32)
    box = np.array([[x, y, z] for x in (2.0, 7.5) for y in (3.2, 9.0) for z in (1.5, 6.5)])
    fill_convex_3d(pot, box, (0.0, 0.0, 0.0), 1.0, pad)
    c = np.arange(n) + 0.5
    gx, gy, gz = np.meshgrid(c, c, c, indexing="ij")
    want = (gx >= 2) & (gx <= 7.5) & (gy >= 3.2) & (gy <= 9) & (gz >= 1.5) & (gz <= 6.5)
    assert np.array_equal(pot[pad:-pad, pad:-pad, pad:-pad] == OBSTACLE, want)


def test_3d_convex_point_set_layers():
    n, pad = 16, 1
    rng = np.random.default_rng(4)
    pts = rng.uniform(3, 13, (12, 3))
    pot = np.zeros((n + 2,) * 3, dtype=np.int32)
    fill_convex_3d(pot, pts, (0.0, 0.0, 0.0), 1.0, pad)
    from potplan.globalmap.geometry import convex_hull_3d

    v, f = convex_hull_3d(pts)
    normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    c = np.arange(n) + 0.5
    g = np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3)
    side = np.einsum("fk,nfk->nf", normals, g[:, None, :] - v[f[:, 0]][None])
    scale = np.linalg.norm(normals, axis=1)
    inside = (side <= 1e-9 * scale).all(axis=1)
    margin = np.abs(side / scale).min(axis=1)
    got = (pot[pad:-pad, pad:-pad, pad:-pad] == OBSTACLE).reshape(-1)
    decided = margin > 1e-7
    assert np.array_equal(got[decided], inside[decided])


def test_a_box_is_filled_with_the_cells_the_layer_by_layer_fill_marks():
    # axis-aligned boxes (the usual 3D obstacle) are filled by slices; the cells must be
    # those the paper's scan-line fill of the box's layers marks, boundaries included
    from potplan.globalmap.geometry import convex_hull_3d
    from potplan.globalmap.potentials import new_potential_array
    from potplan.globalmap.scanline import _edges, fill_box_3d, fill_convex_layers, to_cell_coords

    rng = np.random.default_rng(4)
    for _ in range(40):
        lo = np.round(rng.uniform(-1, 6, 3), 1)  # on and off the cell boundaries
        hi = lo + np.round(rng.uniform(0.1, 3, 3), 1)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        a = new_potential_array((10, 9, 8), 1)
        fill_box_3d(a, lo, hi, (0, 0, 0), 0.5, 1)
        b = new_potential_array((10, 9, 8), 1)
        v, f = convex_hull_3d(corners)
        cv = np.ascontiguousarray(to_cell_coords(v, (0, 0, 0), 0.5))
        k0 = max(0, int(np.ceil(cv[:, 2].min() - 1e-9)))
        k1 = min(5, int(np.floor(cv[:, 2].max() + 1e-9)))
        if k0 <= k1:
            fill_convex_layers(b, cv, _edges(f), k0, k1, 1, 8, 7, OBSTACLE)
        assert (a == b).all(), (lo, hi)


def test_regions_filled_at_once_are_the_cells_each_region_fills_alone():
    # boxes are detected and filled all together; every other convex set (a tilted box,
    # a tetrahedron, a box with a corner missing or repeated) by the layer fill: the
    # cells must be those of filling each region alone, and detection that of box_bounds
    from potplan.globalmap.geometry import box_bounds, box_bounds_many
    from potplan.globalmap.potentials import new_potential_array
    from potplan.globalmap.scanline import fill_regions_3d

    rng = np.random.default_rng(11)
    regions = []
    for k in range(60):
        lo = np.round(rng.uniform(-1, 6, 3), 1)
        hi = lo + np.round(rng.uniform(0.1, 3, 3), 1)
        box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
        kind = k % 5
        if kind == 1:  # tilted about z
            c, s_ = np.cos(0.3), np.sin(0.3)
            box = box @ np.array([[c, -s_, 0], [s_, c, 0], [0, 0, 1]])
        elif kind == 2:
            box = box[:4] + [[0, 0, 0], [0.4, 0, 0], [0, 0.4, 0], [0, 0, 0.4]]
        elif kind == 3:
            box = box[:7]  # a corner missing
        elif kind == 4:
            box = np.vstack([box, box[:1]])  # a corner twice: still a box
        regions.append(box[rng.permutation(len(box))])
    ok, lo, hi = box_bounds_many(regions)
    for r, o, a, b in zip(regions, ok, lo, hi):
        want = box_bounds(r)
        assert o == (want is not None)
        if o:
            assert a.tolist() == want[0] and b.tolist() == want[1]
    assert 0 < ok.sum() < len(regions)
    at_once = new_potential_array((10, 9, 8), 1)
    fill_regions_3d(at_once, regions, (0, 0, 0), 0.5, 1)
    alone = new_potential_array((10, 9, 8), 1)
    for r in regions:
        one = new_potential_array((10, 9, 8), 1)
        fill_convex_3d(one, r, (0, 0, 0), 0.5, 1)
        alone[one == OBSTACLE] = OBSTACLE
    assert (at_once == alone).all()


def test_grown_boxes_are_the_minkowski_sum_of_the_boxes():
    from potplan.globalmap.grown import modify_obstacles
    from potplan.globalmap.pipeline import PlanningGeometry

    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 2) for z in (0, 3.0)])
    robot = np.array([[x, y, z] for x in (-0.1, 0.3) for y in (-0.2, 0.2) for z in (0, 0.5)])
    blob = np.array([[5, 5, 1], [6, 5, 1], [5, 6, 1], [5, 5, 2.0]])
    grown = modify_obstacles(PlanningGeometry((cube, blob), robot, (0, 0, 0), (9, 9, 9)))
    (box,), (tet,) = grown
    assert np.allclose(box.min(axis=0), [-0.3, -0.2, -0.5])
    assert np.allclose(box.max(axis=0), [1.1, 2.2, 3.0])
    n, d, owner = grown.planes
    inside = np.array([0.5, 1.0, 1.0])
    assert np.all(n[owner == 0] @ inside <= d[owner == 0])
    assert np.all(n[owner == 0] @ [1.2, 1.0, 1.0] <= d[owner == 0]) is np.False_
    assert len(tet) > 4 and np.all(n[owner == 1] @ np.array([5.2, 5.2, 1.2]) <= d[owner == 1])
