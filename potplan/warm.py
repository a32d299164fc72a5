"""Compile every numba kernel before the first timed run (:func:`warm_up`).

numba compiles a kernel once per type signature, on its first call, and writes the
compiled code to its cache only when the process ends normally.  A benchmark run that
meets an uncompiled signature pays seconds of compilation inside its time limit, and a
run killed at that limit never writes the cache, so every later run compiles again: a
fresh install then times out where a warm one solves.  :func:`warm_up` therefore drives
each code path a planner of this package can take, on small inputs of the same array
types the scenes give: the 2D pipeline on polygons and on an occupancy layer aligned
with the grid (the MovingAI path: dilation and the raster checker's swept test), the 3D
pipeline on a box and on a convex polytope that is not a box (the layer-by-layer
scan-line fill), both kinds of potentials and both orders of the exact wave, A* and the
descent rule, and the local map of
6.2.3 in each of its searches (the paper's snapshot, the swept region, the space-time
search) with a moving obstacle in view.  ``tests/test_warm.py`` proves the coverage: with
an empty cache, after :func:`warm_up`, one solve of each scene kind adds no signature to
any dispatcher.

A complete :func:`warm_up` leaves a stamp beside numba's cache of the kernels
(:func:`cache_is_warm`): numba's and Python's versions and the size and modification
time of every potplan source, what numba's own cache checks per file.  While the stamp
matches, :func:`start_warm_up` starts no process (ours: a sweep of a warm install then
waits for no compiler process).  A stamp that lies (part of the cache deleted by hand)
costs only the overlap: the caller's own :func:`warm_up` compiles what is missing, still
before any timed run.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import sys
from pathlib import Path

import numpy as np

from .config import LocalSearch, PotentialAStarConfig
from .globalmap.findpath import find_path
from .globalmap.ours.raster_layers import OccupancyLayer, RasterChecker
from .globalmap.pipeline import (
    GeometryChecker,
    PlanningGeometry,
    PotentialField,
    field_from_geometry,
)
from .globalmap.potentials import Potentials, WaveOrder
from .problem import Observation

__all__ = ["cache_is_warm", "start_warm_up", "warm_up"]

_WARM = False
_SQUARE = np.array([[-0.4, -0.4], [0.4, -0.4], [0.4, 0.4], [-0.4, 0.4]])


def warm_up() -> None:
    """Load (or compile) every numba kernel once per process, outside any timing (the
    harness calls it before it forks its runs; the planner's ``setup()`` calls it too)."""
    global _WARM
    if _WARM:
        return
    _warm_fields()
    _warm_2d()
    _warm_3d()
    _warm_local_maps()
    _warm_direct()
    _WARM = True
    _write_stamp()


def _warm_direct() -> None:
    """The direct connection's bases of every neighbour set a config can name, and its
    test of which obstacles are near its paths."""
    from .globalmap.grid import neighbourhood
    from .globalmap.ours.direct import near_obstacles, warm_bases

    warm_bases([neighbourhood(d, 2) for d in (4, 8, 16, 32, 48)] +
               [neighbourhood(d, 3) for d in (6, 18, 26)])
    near_obstacles([_SQUARE + 2.0], [[np.zeros(2), np.ones(2), np.full(2, 3.0)]], 0.5)


_STAMP = "potplan-warm-up.stamp"


def sources_stamp(root: Path = Path(__file__).parent) -> str:
    """A digest of numba's and Python's versions and the relative path, size and
    modification time of every ``.py`` file under ``root`` (potplan's sources)."""
    import numba

    digest = hashlib.sha256(f"{numba.__version__} {sys.version}\n".encode())
    for path in sorted(root.rglob("*.py")):
        st = path.stat()
        digest.update(f"{path.relative_to(root)} {st.st_size} {st.st_mtime_ns}\n".encode())
    return digest.hexdigest()


def _stamp_file() -> Path | None:
    """The stamp's place: numba's cache folder of :mod:`potplan.globalmap`'s kernels (in
    the tree, or under ``NUMBA_CACHE_DIR``), so that deleting that cache deletes it; None
    if numba does not say where it caches."""
    from .globalmap.field import _reset

    folder = getattr(getattr(_reset, "_cache", None), "_cache_path", None)
    return Path(folder) / _STAMP if folder else None


def _stamped(stamp: Path, digest: str) -> bool:
    try:
        return stamp.read_text() == digest
    except OSError:
        return False


def cache_is_warm() -> bool:
    """Whether a complete :func:`warm_up` stamped numba's cache for these sources."""
    stamp = _stamp_file()
    return stamp is not None and _stamped(stamp, sources_stamp())


def _write_stamp() -> None:
    """Stamp the cache after a complete warm-up (atomically; a read-only cache folder
    keeps no stamp, and sweeps then start the warm-up process as before)."""
    stamp = _stamp_file()
    if stamp is None:
        return
    digest = sources_stamp()
    if _stamped(stamp, digest):
        return
    tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}")
    try:
        tmp.write_text(digest)
        os.replace(tmp, stamp)
    except OSError:
        tmp.unlink(missing_ok=True)


class _Finished:
    """What :func:`start_warm_up` returns when the cache is warm: the handle of a
    warm-up that has ended well (``poll``, ``wait`` and ``kill`` as a ``Popen``'s)."""

    returncode = 0

    def poll(self) -> int:
        return 0

    def wait(self, timeout: float | None = None) -> int:
        return 0

    def kill(self) -> None:
        pass


def start_warm_up():
    """Compile (or load) the kernels into numba's cache in another process, now: a caller
    with other work first (a sweep loading its scenes) overlaps the compilation with it,
    then calls ``.wait()`` on the returned handle and :func:`warm_up`, which then only
    loads the cache.  Returns a ``subprocess.Popen`` (its output discarded), or, when
    :func:`cache_is_warm`, a handle of a warm-up already finished (no process)."""
    import subprocess

    if cache_is_warm():
        return _Finished()
    return subprocess.Popen([sys.executable, "-c", "from potplan.warm import warm_up; "
                             "warm_up()"], stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _warm_fields() -> None:
    """Both potentials, 4 and 8 directions, A* on an occupancy grid."""
    occ = np.zeros((6, 5), dtype=bool)
    occ[2, 1:4] = True
    for kind in Potentials:
        for d in (4, 8):
            f = PotentialField.from_occupancy(occ, d, potentials=kind)
            goal = f.spec.flat((5, 4))
            f.potentials(goal, until=[f.spec.flat((0, 0))])
            f.shortest_cells(f.spec.flat((0, 0)), goal)
    for d in (8, 16):  # the wave toward the start: a bound, and the touched-cell lists
        f = PotentialField.from_occupancy(occ, d, order=WaveOrder.TOWARD)
        goal = f.spec.flat((5, 4))
        f.potentials(goal, until=[f.spec.flat((0, 0))])
        f.shortest_cells(f.spec.flat((0, 0)), goal)
        f.potentials(goal, until=[f.spec.flat((0, 4))])  # re-keyed to another start
        f.distance_grid()
    RasterChecker(occ, (0.0, 0.0), 1.0, _SQUARE).states_free(np.array([[0.5, 0.5]]))


def _geometry_2d(layer_cell: float) -> PlanningGeometry:
    """A non-convex obstacle, a triangle and an occupancy layer of cells ``layer_cell``."""
    u_shape = np.array([[3, 3], [7, 3], [7, 7], [3, 7], [3, 6], [6, 6], [6, 4], [3, 4.0]])
    blocked = np.zeros((8, 6), dtype=bool)
    blocked[3, 1:5] = True
    layer = OccupancyLayer(blocked, (10.0, 0.0), layer_cell)
    return PlanningGeometry((u_shape, np.array([[1, 8], [2, 8], [1.5, 9.0]])), _SQUARE,
                            (0.0, 0.0), (16.0, 10.0), layers=(layer,))


def _warm_2d() -> None:
    """The 2D pipeline: polygons, a layer filled as rectangles, a layer aligned with the
    grid (dilated, checked by the raster checker); convex and exact; A* and descent."""
    aligned = _geometry_2d(0.5)
    for geo in (_geometry_2d(1.0), aligned.as_polygons(), aligned):
        for hull in ("convex", "exact"):
            field_, checker = field_from_geometry(geo, 0.5, 8, hull)
            find_path(field_, (1.0, 1.0), (15.0, 9.0), checker, smooth=True)
            checker.segment_free((1.0, 1.0), (15.0, 9.0))
    for kind in Potentials:
        field_, checker = field_from_geometry(aligned, 0.5, 8, "convex", potentials=kind)
        find_path(field_, (1.0, 1.0), (15.0, 9.0), checker, mode="descent")
    GeometryChecker([aligned.obstacles[0]], (0, 0), (10, 10)).states_free(
        np.array([[0.5, 0.5]]))


def _warm_3d() -> None:
    """The 3D pipeline: an axis-aligned box (filled directly) and a tetrahedron (filled
    layer by layer with the scan-line fill)."""
    box = np.array([[x, y, z] for x in (2, 3) for y in (2, 3) for z in (0, 1.0)])
    tetra = np.array([[1.0, 3.5, 0.2], [2.0, 3.5, 0.2], [1.5, 4.5, 0.2], [1.5, 4.0, 1.5]])
    robot = _SQUARE[:, [0, 1, 0]] * [1, 1, 0] + [0, 0, 0.4]
    robot = np.vstack([robot, robot - [0, 0, 0.8]])
    geo3 = PlanningGeometry((box, tetra), robot, (0.0, 0.0, 0.0), (5.0, 5.0, 2.0))
    for hull in ("convex", "exact"):
        for order in (WaveOrder.DISTANCE, WaveOrder.TOWARD):
            field_, checker = field_from_geometry(geo3, 0.5, 26, hull, order=order)
            find_path(field_, (0.5, 0.5, 1.0), (4.5, 4.5, 1.0), checker, smooth=True)


def _warm_local_maps() -> None:
    """The local map of 6.2.3 with each search, one moving obstacle seen twice (so its
    velocity is estimated) on the path, 2D and 3D."""
    from .localmap import local_map  # deferred: importing warm stays light

    robot = _SQUARE * 0.25
    geo = PlanningGeometry((np.array([[4.0, 0.0], [4.5, 0.0], [4.5, 1.5], [4.0, 1.5]]),),
                           robot, (0.0, 0.0), (8.0, 4.0))
    crosser = np.array([[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]])
    configs = [PotentialAStarConfig(prediction_horizon_s=0.0, potentials=Potentials.WAVEFRONT),
               PotentialAStarConfig(local_search=LocalSearch.SWEPT),
               PotentialAStarConfig(), PotentialAStarConfig(hull="exact"),
               PotentialAStarConfig(mode="descent", potentials=Potentials.WAVEFRONT)]
    for config in configs:
        lm = local_map(geo, dataclasses.replace(config, resolution=0.1))
        if not lm.plan_global((0.5, 2.0), (7.5, 2.0)):
            raise RuntimeError("warm_up: the local map's global plan failed")
        position = (0.5, 2.0)
        for k in range(3):
            seen = [Observation(0, crosser + [1.5, 1.0 + 0.1 * k])]
            position = _moved(position, lm.step(position, seen, 0.1 * k))
    box = np.array([[x, y, z] for x in (2, 2.5) for y in (0, 2.0) for z in (0, 2.0)])
    robot3 = np.vstack([np.c_[robot, np.full(4, 0.1)], np.c_[robot, np.full(4, -0.1)]])
    geo3 = PlanningGeometry((box,), robot3, (0.0, 0.0, 0.0), (4.0, 4.0, 2.0))
    lm = local_map(geo3, PotentialAStarConfig(resolution=0.25))
    if lm.plan_global((0.5, 1.0, 1.0), (3.5, 1.0, 1.0)):
        cube = np.array([[x, y, z] for x in (1, 1.3) for y in (1.5, 1.8) for z in (0.8, 1.1)])
        lm.step((0.5, 1.0, 1.0), [Observation(0, cube)], 0.0)


def _moved(position, motion, step: float = 0.1):
    """``position`` moved up to ``step`` toward the motion's waypoint."""
    a, b = np.asarray(position, float), np.asarray(motion.waypoint, float)
    d = float(np.linalg.norm(b - a))
    return tuple(a + (b - a) * min(1.0, step / d)) if d > 0 else tuple(a)
