"""The judge's occupancy raster (benchmarks.world.raster) against independent oracles:
shapely on the blocked cells as boxes, and fcl on the same cells as polygon obstacles."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from benchmarks.world.collision import CollisionWorld
from benchmarks.world.loader import parse_scene
from benchmarks.world.raster import OccupancyRaster


def _cells_union(blocked, origin, cell):
    ox, oy = origin
    return shapely.union_all([shapely.box(ox + i * cell, oy + j * cell, ox + (i + 1) * cell,
                                          oy + (j + 1) * cell)
                              for i, j in zip(*np.nonzero(blocked))])


def _random_convex(rng, centre, size):
    pts = centre + rng.normal(scale=size, size=(int(rng.integers(1, 7)), 2))
    return pts


@pytest.mark.parametrize("seed", range(4))
def test_hits_and_clearance_equal_shapely_on_random_convex_shapes(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((14, 11)) < 0.2
    origin, cell = (-3.0 + seed, 1.5), 0.7
    raster = OccupancyRaster(blocked, origin, cell)
    cells = _cells_union(blocked, origin, cell)
    hit = free = 0
    for _ in range(300):
        centre = np.array(origin) + rng.random(2) * np.array([14 * cell, 11 * cell])
        pts = _random_convex(rng, centre, cell * rng.choice([0.05, 0.5, 2.0]))
        shape = shapely.MultiPoint(pts).convex_hull
        d = shape.distance(cells)
        if 0 < d < 1e-9:
            continue  # within the raster's conservative margin
        want = d == 0.0
        assert raster.hits(pts) == want, (pts.tolist(), d)
        hit, free = hit + want, free + (not want)
        assert raster.clearance(pts) == pytest.approx(d, abs=1e-9)
    assert hit > 30 and free > 30  # both answers were put to the test


def test_touching_a_cell_is_a_collision_and_the_outside_is_free():
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[2, 2] = True  # [2, 3] x [2, 3]
    r = OccupancyRaster(blocked, (0.0, 0.0), 1.0)
    sq = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    assert r.hits(sq + (1.5, 2.5))  # the right edge lies on the cell's left edge
    assert r.hits(sq + (3.5, 3.5))  # corner on corner
    assert not r.hits(sq + (1.5 - 1e-6, 2.5))
    assert not r.hits(sq + (-5.0, -5.0)) and not r.hits(sq + (9.0, 2.5))  # off the map
    assert r.hits(np.array([[0.5, 2.5], [4.5, 2.5]]))  # a segment through the cell
    assert r.clearance(sq + (0.5, 2.5)) == pytest.approx(1.0)
    assert not OccupancyRaster(np.zeros((3, 3), bool), (0, 0), 1.0).hits(sq)


def _scenes(seed):
    """One grid scene and the same blocked cells as rectangle obstacles."""
    rng = np.random.default_rng(seed)
    rows = rng.random((12, 16)) < 0.18  # row 0 on top
    rows[-2:, :2] = rows[:2, -2:] = False
    base = {"version": 1, "workspace": {"min": [0, 0], "max": [8, 6]},
            "robot": {"polygon": [[-0.2, -0.1], [0.2, -0.1], [0.0, 0.2]]},
            "start": [0.25, 0.25], "goal": [7.75, 5.75]}
    grid = dict(base, name="g", grid={"origin": [0, 0], "cell_size": 0.5,
                                      "rows": ["".join("@" if c else "." for c in r)
                                               for r in rows]})
    boxes = [{"rectangle": {"min": [0.5 * i, 0.5 * (11 - j)],
                            "max": [0.5 * (i + 1), 0.5 * (12 - j)]}}
             for j, i in zip(*np.nonzero(rows))]
    return parse_scene(grid, "g.yaml"), parse_scene(dict(base, name="b", obstacles=boxes),
                                                    "b.yaml")


@pytest.mark.parametrize("seed", range(3))
def test_a_grid_world_answers_as_fcl_on_the_same_cells_as_obstacles(seed):
    grid, boxes = _scenes(seed)
    gw, bw = CollisionWorld(grid), CollisionWorld(boxes)
    rng = np.random.default_rng(100 + seed)
    states = rng.random((400, 2)) * [8, 6]
    assert [gw.is_valid(q) for q in states] == [bw.is_valid(q) for q in states]
    assert gw.valid_many(states).tolist() == bw.valid_many(states).tolist()
    agree = hits = 0
    ends = np.clip(states + rng.normal(scale=0.8, size=states.shape), 0, [8, 6])
    for a, b in zip(states, ends):
        ga, ba = gw.segment_valid(a, b), bw.segment_valid(a, b)
        assert ga == ba, (a.tolist(), b.tolist())
        agree += 1
        hits += not ga
    assert 40 < hits < agree - 40
    # a whole polyline in one compiled call (the raster alone) answers as fcl's segments
    lines = [np.clip(q + np.cumsum(rng.normal(scale=0.3, size=(5, 2)), axis=0), 0, [8, 6])
             for q in states[:80]]
    answers = [gw.path_valid(line) for line in lines]
    assert answers == [all(bw.segment_valid(a, b) for a, b in zip(line, line[1:]))
                       for line in lines]
    assert 5 <= sum(answers) <= 75, sum(answers)  # valid and colliding lines both
    batch = gw.clearance_many(states[:60])  # the metrics' samples, in one call
    for q, c in zip(states[:60], batch):
        assert gw.clearance(q) == pytest.approx(bw.clearance(q), abs=1e-9)
        assert c == pytest.approx(bw.clearance(q), abs=1e-9)
        assert (gw.first_collision(q) is None) == (bw.first_collision(q) is None)
    blocked_q = next(q for q in states if not gw.is_valid(q) and gw.in_bounds(q))
    assert gw.first_collision(blocked_q) == "the grid layer"
    assert gw.thinnest_feature() == pytest.approx(0.5 + gw.robot_width)


def test_the_runner_compiles_the_raster_kernels_before_any_run():
    # a grid scene's first check inside a timed solve must not pay numba's compilation
    # (it once took a 1 s RRTConnect solve to 4.6 s under coverage)
    import subprocess
    import sys

    code = ("from benchmarks.harness.execute import preload\nfrom benchmarks.world import "
            "raster\npreload()\nprint(all(len(k.signatures) > 0 for k in (raster.polygon_hits,"
            " raster.polygon_clearance, raster.states_hit)))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.stdout.strip() == "True", out.stderr
