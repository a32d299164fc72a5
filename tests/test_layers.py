"""Occupancy layers grown by raster operations (potplan.globalmap.ours.raster_layers): the same
cells and the
same exact verdicts as the paper's polygon pipeline on the layer's cells."""

from __future__ import annotations

import numpy as np
import pytest

from potplan import PlanningGeometry
from potplan.globalmap.ours.raster_layers import (
    AllCheckers,
    OccupancyLayer,
    RasterChecker,
    grow_layer,
    mark_grown,
)
from potplan.globalmap.pipeline import GeometryChecker, field_from_geometry, modify_obstacles

ROBOTS = {"square": np.array([[-0.4, -0.4], [0.4, -0.4], [0.4, 0.4], [-0.4, 0.4]]),
          "wide": np.array([[-1.3, -0.2], [1.1, -0.2], [1.1, 0.3], [-1.3, 0.3]]),
          "triangle": np.array([[-0.6, -0.5], [0.9, -0.4], [0.1, 0.8]])}


def layer(seed=0, n=24):
    blocked = np.random.default_rng(seed).random((n, n)) < 0.15
    return OccupancyLayer(blocked, (0.0, 0.0), 1.0)


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_raster_growth_marks_the_cells_the_polygon_pipeline_fills(robot):
    lay = layer()
    n = lay.blocked.shape[0]
    raster = PlanningGeometry((), ROBOTS[robot], (0.0, 0.0), (n, n), 1.0, (lay,))
    polys = raster.as_polygons()
    f_raster, _ = field_from_geometry(raster, 1.0, 8, "exact")
    f_poly, _ = field_from_geometry(polys, 1.0, 8, "exact")
    assert np.array_equal(f_raster.blocked_mask, f_poly.blocked_mask)


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_raster_checker_agrees_with_the_exact_polygon_checker(robot):
    lay = layer(1)
    n = lay.blocked.shape[0]
    geo = PlanningGeometry(tuple(lay.rectangles()), ROBOTS[robot], (0.0, 0.0), (n, n))
    exact = GeometryChecker([p for ps in modify_obstacles(geo) for p in ps], (0, 0), (n, n))
    raster = RasterChecker(lay.blocked, (0.0, 0.0), 1.0, ROBOTS[robot])
    rng = np.random.default_rng(2)
    for _ in range(400):
        a = rng.uniform(0, n, 2)
        b = a + rng.normal(0, 2.0, 2)
        if not (np.all(b >= 0) and np.all(b <= n)):
            continue
        assert raster.segment_free(a, b) == exact.segment_free(a, b), (a, b)
        assert raster.state_free(a) == exact.state_free(a)


def test_rectangles_cover_exactly_the_blocked_cells():
    lay = layer(3)
    covered = np.zeros_like(lay.blocked)
    for r in lay.rectangles():
        (x0, y0), (x1, y1) = r.min(axis=0).astype(int), r.max(axis=0).astype(int)
        assert not covered[x0:x1, y0:y1].any()  # no overlaps
        covered[x0:x1, y0:y1] = True
    assert np.array_equal(covered, lay.blocked)


def test_a_layer_off_the_planner_grid_goes_through_the_polygon_pipeline():
    lay = OccupancyLayer(np.eye(8, dtype=bool), (0.25, 0.0), 1.0)
    assert lay.aligned_with((0.0, 0.0), 1.0) is None
    assert lay.aligned_with((0.25, 0.0), 1.0) == (0, 0)
    geo = PlanningGeometry((), ROBOTS["square"], (0.0, 0.0), (9.0, 9.0), None, (lay,))
    f, checker = field_from_geometry(geo, 1.0, 8)
    assert f.blocked_mask.any() and not checker.state_free((1.0, 1.5))


def test_a_grid_layer_is_drawn_as_one_image_and_one_contour():
    from matplotlib.figure import Figure

    from benchmarks.world.draw import draw_scene
    from benchmarks.world.loader import parse_scene

    rows = ["".join("@" if c else "." for c in r)
            for r in np.random.default_rng(0).random((60, 80)) < 0.2]
    rows[-1] = "." + rows[-1][1:]
    rows[0] = rows[0][:-1] + "."
    scene = parse_scene({"name": "g", "workspace": {"min": [0, 0], "max": [80, 60]},
                         "robot": {"polygon": [[-0.4, -0.4], [0.4, -0.4], [0.4, 0.4],
                                               [-0.4, 0.4]]},
                         "start": [0.5, 0.5], "goal": [79.5, 59.5],
                         "grid": {"origin": [0, 0], "cell_size": 1.0, "rows": rows}}, "g")
    ax = Figure().subplots()
    draw_scene(ax, scene)
    assert len(ax.images) == 1 and ax.images[0].get_array().shape == (60, 80)
    assert (~ax.images[0].get_array().mask).sum() == sum(r.count("@") for r in rows)
    assert len(ax.collections) == 1  # the C-space outline: one contour set
    assert len(ax.patches) < 10  # the workspace frame and the robot at start and goal


@pytest.mark.parametrize("seed", range(6))
def test_the_layer_growth_is_the_dilation_by_any_kernel_of_offsets(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((int(rng.integers(1, 30)), int(rng.integers(1, 30)))) < 0.1
    kernel = np.unique(rng.integers(-4, 5, size=(int(rng.integers(1, 12)), 2)), axis=0)
    expected = np.zeros_like(blocked)
    for i, j in zip(*np.nonzero(blocked)):
        for di, dj in kernel:
            if 0 <= i + di < blocked.shape[0] and 0 <= j + dj < blocked.shape[1]:
                expected[i + di, j + dj] = True
    assert np.array_equal(grow_layer(blocked, kernel), expected)
    grid = rng.integers(0, 9, size=(blocked.shape[0] + 4, blocked.shape[1] + 4)).astype(np.int32)
    before = grid.copy()
    mark_grown(grid, blocked, kernel, 2, -1)  # into a padded grid: the grown cells only
    before[2:-2, 2:-2][expected] = -1
    assert np.array_equal(grid, before)


@pytest.mark.parametrize("robot", ["square", "triangle"])
def test_a_batch_of_segments_fails_first_where_one_by_one_checks_fail_first(robot):
    lay = layer(4)
    n = lay.blocked.shape[0]
    geo = PlanningGeometry((np.array([[3.0, 3.0], [6.0, 3.0], [6.0, 7.0]]),), ROBOTS[robot],
                           (0.0, 0.0), (n, n))
    pieces = [p for ps in modify_obstacles(geo) for p in ps]

    def polygon():
        return GeometryChecker(pieces, (0, 0), (n, n))

    def raster():
        return RasterChecker(lay.blocked, (0.0, 0.0), 1.0, ROBOTS[robot])

    rng = np.random.default_rng(5)
    failed = 0
    for trial in range(60):
        m = int(rng.integers(1, 8))
        a = rng.uniform(-0.5, n + 0.5, (m, 2))  # some ends outside the workspace
        b = a + rng.normal(0, 0.6 if trial % 2 else 3.0, (m, 2))
        for make in (polygon, raster, lambda: AllCheckers([polygon(), raster()])):
            one, batch = make(), make()
            expected = next((k for k in range(m) if not one.segment_free(a[k], b[k])), -1)
            assert batch.first_blocked(a, b) == expected
            assert batch.segment_checks == one.segment_checks
            failed += expected >= 0
    assert 20 < failed < 150  # both outcomes were tried
