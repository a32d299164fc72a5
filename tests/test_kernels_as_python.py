"""The compiled kernels of the planner's geometry agree with their own Python source.

numba compiles a kernel's Python source with its own semantics (integer widths, unsigned
indices, no bounds checks); each kernel here is run both ways (``kernel.py_func``: the
function numba compiled, run by CPython) on the same random inputs, and the results must
be identical to the bit.  This also runs the kernels' source lines under the suite's
coverage, which never sees compiled code.
"""

from __future__ import annotations

import numpy as np
import pytest

from potplan.globalmap import ragged
from potplan.globalmap.findpath import _corners
from potplan.globalmap.grown import _turn_one_way
from potplan.globalmap.ours.direct import _near_boxes
from potplan.globalmap.potentials import OBSTACLE, UNREACHED
from potplan.globalmap.scanline import _sort_few, fill_polygon_cells


def _polygons(rng, count, size_range=(3, 9)):
    """Ragged random point sets (some rounded, so that points repeat and line up)."""
    sets = []
    for _ in range(count):
        k = int(rng.integers(*size_range))
        pts = rng.normal(size=(k, 2)) * rng.uniform(0.2, 4) + rng.uniform(-8, 8, 2)
        sets.append(np.round(pts) if rng.random() < 0.3 else pts)
    return ragged.ragged(sets)


def _both(kernel, make_args):
    """The kernel's compiled and Python runs on fresh copies of the same arguments: their
    return values and every argument after the call (outputs are written in place)."""
    runs = []
    for fn in (kernel, kernel.py_func):
        args = make_args()
        runs.append((fn(*args), args))
    (r1, a1), (r2, a2) = runs
    if isinstance(r1, np.ndarray):
        assert r1.dtype == r2.dtype and r1.tobytes() == r2.tobytes()
    else:
        assert r1 == r2
    for x, y in zip(a1, a2):
        if isinstance(x, np.ndarray):
            assert x.tobytes() == y.tobytes()
    return r1, a1


@pytest.mark.parametrize("seed", range(6))
def test_hull_and_sum_kernels_run_alike_compiled_and_as_python(seed):
    rng = np.random.default_rng(seed)
    verts, owner = _polygons(rng, 4)
    hv, ho = ragged.convex_hulls_2d(verts, owner, 4)
    n = len(hv)
    m, _ = _both(ragged._edge_halfspaces, lambda: (hv.copy(), ho.copy(), np.zeros((n, 2)),
                                                   np.zeros(n), np.zeros(n, dtype=np.int64)))
    assert m == len(ragged.halfspaces_2d(hv, ho)[1])
    robot = ragged.convex_hulls_2d(rng.normal(size=(5, 2)) * 0.4, np.zeros(5, np.int64), 1)[0]
    pstarts = np.searchsorted(ho, np.arange(5))
    size = 2 * n * len(robot) + 1
    k, (_, _, _, _, out, out_owner) = _both(
        ragged._sum_hulls,
        lambda: (hv.copy(), pstarts.copy(), robot.copy(), np.array([0, len(robot)]),
                 np.zeros((size, 2)), np.zeros(size, dtype=np.int64)))
    sv, so = ragged.minkowski_sums_2d(hv, ho, 4, [robot])
    assert np.array_equal(out[:k], sv) and np.array_equal(out_owner[:k], so)
    _both(_turn_one_way, lambda: (verts.copy(), owner.copy(), 1e-12, np.zeros(4, np.bool_)))


@pytest.mark.parametrize("count", [7, 30, 120])  # the insertion sort, and argsorts past 48
def test_the_sorting_kernels_run_alike_and_sort(count):
    rng = np.random.default_rng(count)
    pts = np.round(rng.normal(size=(count, 2)) * 3)  # repeats: the sort must be stable
    _, (rows,) = _both(ragged._sort_xy, lambda: (pts.copy(),))
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    assert np.array_equal(rows, pts[order])
    end, (kept, _, _) = _both(ragged._drop_repeats, lambda: (rows.copy(), 0, count))
    assert np.array_equal(kept[:end], np.unique(pts, axis=0))
    xs = rng.uniform(-5, 5, size=count + 3)
    _, (sorted_xs, _) = _both(_sort_few, lambda: (xs.copy(), count))
    assert np.array_equal(sorted_xs[:count], np.sort(xs[:count]))
    assert np.array_equal(sorted_xs[count:], xs[count:])


def test_the_scan_line_fill_and_the_corner_test_run_alike():
    rng = np.random.default_rng(3)
    verts, owner = _polygons(rng, 3, (3, 7))
    hv, ho = ragged.convex_hulls_2d(verts + 12.0, owner, 3)
    for poly in ragged.split(hv, ho, 3):
        if len(poly) < 3:
            continue
        _, (arr, *_) = _both(fill_polygon_cells,
                             lambda p=poly: (np.full((34, 34), UNREACHED, dtype=np.int32),
                                             np.ascontiguousarray(p), 2, 30, 30, OBSTACLE))
        assert (arr == OBSTACLE).any()
    path = np.cumsum(rng.integers(-1, 2, size=(40, 2)), axis=0).astype(float)
    _both(_corners, lambda: (path.copy(),))


def test_the_near_obstacle_kernel_runs_alike():
    rng = np.random.default_rng(5)
    verts, owner = _polygons(rng, 6)
    starts = np.searchsorted(owner, np.arange(7))
    a, b = rng.uniform(-9, 9, size=(5, 2)), rng.uniform(-9, 9, size=(5, 2))
    b[0, 0] = a[0, 0]  # a segment parallel to an axis
    _, (*_, near, _) = _both(_near_boxes, lambda: (verts.copy(), starts.copy(), a.copy(),
                                                   b.copy(), 0.5, np.zeros(6, np.bool_),
                                                   np.zeros((2, 2))))
    assert near.dtype == np.bool_
