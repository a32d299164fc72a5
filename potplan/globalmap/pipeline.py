"""The paper's planner as a pipeline of named steps (Gupta & Jaiswal 2013, Section 6.2).

1. Inputs (6.2.1.1): obstacles as point sets, the robot polygon, the workspace
   rectangle (box in 3D), the angle resolution -> :class:`PlanningGeometry`.
2. Modify obstacles (6.2.2.2): Minkowski sum with the reflected robot
   -> :func:`potplan.globalmap.grown.modify_obstacles` (vectorised over the whole map).
3. Convex hull of each modified obstacle (6.2.2.3) ->
   :func:`potplan.globalmap.grown.obstacle_regions`
   with ``hull="convex"`` (the paper's choice) or ``hull="exact"`` (the union of convex
   pieces; the hull closes concave traps).
4. Scan-line fill (6.2.2.4): obstacle cells get potential -1 -> :func:`fill_obstacles`.
   Occupancy-grid layers (:mod:`potplan.globalmap.ours.raster_layers`) take steps 2-4 as
   raster operations on an aligned planner grid: the blocked cells dilated by the robot's
   footprint kernel are exactly the cells the scan-line fill of each cell's grown square
   would mark (each blocked cell is a convex obstacle, so its hull is itself).
5. Potentials (6.2.2.1, 6.2.2.4): goal 0, increasing outward -> :class:`PotentialField`
   (:mod:`potplan.globalmap.field`): exact path lengths by default
   (:mod:`potplan.globalmap.ours.exact_distance`), the paper's move counts with
   ``potentials="wavefront"``.  The exact wave settles cells by distance (as the paper's
   wave spreads) or, ours and the default in 3D and with the 2D 8 moves
   (``wave_order``), toward the query's start (:mod:`potplan.globalmap.ours.toward`:
   A* from the goal; the cells it settles have the same potentials, the rest are left
   uncomputed).
6. Failure when the potential at start or goal is infinite or negative ("Procedure Find
   Path") -> :func:`potplan.globalmap.findpath.find_path` returns a
   :class:`~potplan.globalmap.findpath.FindPathResult` with the reason.
7. A* over the potentials (6.2.2.5), or the paper's descent rule (``mode="descent"``)
   -> :mod:`potplan.globalmap.findpath`, on the search kernels of :mod:`potplan.globalmap.astar`.
8. The sub-goal local map for moving obstacles (6.2.3) -> :mod:`potplan.localmap` (the paper's:
   :mod:`potplan.localmap.snapshot`).

Deviations from the paper, each with its reason.  Needed for a path that is guaranteed
collision-free:

- The grid tests cell *centres*, so a move between two free centres can still clip a
  grown obstacle that covers no centre.  Every segment of the result is checked with an
  exact test (:class:`GeometryChecker`, or the OMPL motion validator); a failing move is
  forbidden and A* runs again (repair), so the planner never returns a colliding path,
  and says so when no certified path exists.
- The start and goal are states, not cells: the path runs from the start to the centre
  of its cell (or, when that centre is inside a grown obstacle, to the nearest
  neighbouring centre reachable by a certified segment), and likewise at the goal.  The
  paper's failure test is applied to those cells.
- No corner cutting: a move is allowed only if every cell its segment touches is free
  (:func:`potplan.globalmap.potentials.move_allowed`), for the wave and for A*.  The paper moves
  between neighbouring cells without saying what a diagonal move may graze; cutting a
  blocked corner would put the robot's body inside a grown obstacle.

Choices the paper leaves open, made here:

- 3D neighbours: the paper's matrix is the 6-neighbourhood; the default in 3D is 26
  (``directions=8`` maps to 26 in 3D, :meth:`potplan.PotentialAStarConfig.directions_for`)
  because 6-connected paths are up to sqrt(3) times longer than the straight line, which
  would make the length comparison with sampling planners say more about the grid than
  about the method.  ``directions=6`` gives the paper's matrix.
- ``mode="descent"`` implements the paper's force rule (6.2.2.5) with weights of ours for
  the visited-cell repulsion F_P and the surroundings repulsion F_S
  (``descent_visited_weight=0.5``, ``descent_surround_weight=0.25``): the paper names the
  forces but gives no magnitudes.
- Several goal states (OMPL's ``GoalStates``): the wavefront is seeded from every goal's
  cell, so the potential is the number of moves to the nearest goal, and A* ends at
  whichever goal cell it reaches first (our extension; the paper has one goal).
- The local map (6.2.3, :mod:`potplan.localmap.snapshot`) reads a sub-goal it cannot reach right now
  (no free local path in its window) like an occupied one, and when every candidate
  sub-goal is occupied or unreachable the robot waits in place for the obstacles to move
  instead of failing: the paper says how to replace an occupied sub-goal but not what
  the robot does when no replacement is free.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .field import PotentialField
from .grid import GridSpec, neighbourhood
from .grown import (
    HULLS,
    GeometryChecker,
    GrownObstacles,
    modify_obstacles,
    obstacle_regions,
    obstacle_regions_ragged,
)
from .ours.raster_layers import (
    AllCheckers,
    RasterChecker,
    footprint_kernel,
    mark_grown,
)
from .potentials import OBSTACLE, Potentials, WaveOrder, new_potential_array
from .scanline import fill_polygons, fill_ragged, fill_regions_3d

__all__ = ["HULLS", "MODES", "GeometryChecker", "GrownObstacles", "PlanningGeometry",
           "PotentialField", "default_resolution", "field_from_geometry", "fill_grown",
           "fill_obstacles", "modify_obstacles", "obstacle_regions"]

MODES = ("astar", "descent")


@dataclass(frozen=True)
class PlanningGeometry:
    """The paper's first three inputs (6.2.1.1).

    obstacles : tuple of (n, d) arrays
        2D: simple polygons (convex or not).  3D: convex point sets.
    robot : (m, d) array
        The robot's vertices around its reference point (2D polygon; 3D convex set).
    lo, hi : workspace bounds of the reference point.
    cell_hint : preferred cell side (the cell size of an occupancy-grid layer aligned
        with ``lo``), used when the planner's resolution is left automatic.
    layers : occupancy grids (:class:`potplan.globalmap.ours.raster_layers.OccupancyLayer`,
        2D), grown by raster operations on the planner's grid when aligned with it, else taken as
        their blocked rectangles.
    """

    obstacles: tuple
    robot: np.ndarray
    lo: tuple
    hi: tuple
    cell_hint: float | None = None
    layers: tuple = ()

    def __post_init__(self):
        dim = len(self.lo)
        if dim not in (2, 3) or len(self.hi) != dim:
            raise ValueError("workspace bounds must both be 2D or both 3D")
        if np.asarray(self.robot).shape[1] != dim:
            raise ValueError(f"robot points must be {dim}D")
        for i, o in enumerate(self.obstacles):
            if np.asarray(o).ndim != 2 or np.asarray(o).shape[1] != dim:
                raise ValueError(f"obstacle {i} must be an (n, {dim}) point array")
        if self.layers and dim != 2:
            raise ValueError("occupancy layers are 2D")

    @property
    def dim(self) -> int:
        return len(self.lo)

    def polygons(self) -> tuple:
        """Every static obstacle as a point set: the polygons and each layer's blocked
        cells merged into rectangles (for consumers that need polygons)."""
        return tuple(self.obstacles) + tuple(r for lay in self.layers for r in lay.rectangles())

    def as_polygons(self) -> PlanningGeometry:
        """The same map with its layers as rectangles (no raster layers)."""
        if not self.layers:
            return self
        return dataclasses.replace(self, obstacles=self.polygons(), layers=())


# -- steps 2 and 3: potplan.globalmap.grown (modify_obstacles, obstacle_regions) --


# -- step 4 --
def fill_obstacles(spec: GridSpec, regions: list[np.ndarray], should_stop=None) -> np.ndarray:
    """Scan-line fill of every region (paper 6.2.2.4) into a fresh padded potential array:
    obstacle cells -1, other inside cells "infinity", padding "infinity" (6.2.2.1).

    Raises TimeoutError when ``should_stop()`` becomes true between two slices of
    regions (2D: 4096 polygons a compiled call; 3D: before each region that is no axis-aligned box).
    """
    pot = new_potential_array(spec.padded_shape, spec.pad)
    if spec.dim == 3:
        fill_regions_3d(pot, regions, spec.lo, spec.resolution, spec.pad, should_stop)
        return pot
    fill_polygons(pot, regions, spec.lo, spec.resolution, spec.pad, should_stop)
    return pot


def fill_grown(spec: GridSpec, grown: GrownObstacles, hull: str, should_stop=None):
    """:func:`fill_obstacles` of :func:`obstacle_regions` of ``grown``; in 2D straight
    from the regions' one vertex array
    (:func:`~potplan.globalmap.grown.obstacle_regions_ragged`), no list of arrays
    between."""
    if spec.dim == 3:
        return fill_obstacles(spec, obstacle_regions(grown, hull), should_stop)
    pot = new_potential_array(spec.padded_shape, spec.pad)
    fill_ragged(pot, *obstacle_regions_ragged(grown, hull), spec.lo, spec.resolution,
                spec.pad, should_stop)
    return pot


def default_resolution(lo, hi, hint: float | None = None) -> float:
    """The automatic cell side: the occupancy grid's cell if aligned (``hint``), else
    1/200 (2D) or 1/100 (3D) of the longest workspace side."""
    if hint:
        return float(hint)
    longest = float(np.max(np.asarray(hi, dtype=float) - np.asarray(lo, dtype=float)))
    return longest / (200.0 if len(lo) == 2 else 100.0)


def check_cells(spec: GridSpec, max_cells: int | None) -> None:
    if max_cells is not None and spec.cells > max_cells:
        raise ValueError(f"a {'x'.join(map(str, spec.shape))} grid has {spec.cells:,} cells, "
                         f"over max_cells={max_cells:,}; raise the resolution")


def field_from_geometry(geometry: PlanningGeometry, resolution: float, directions: int,
                        hull: str = "convex", should_stop=None, max_cells: int | None = None,
                        potentials: Potentials = Potentials.EXACT, grown=None, checker=None,
                        order: WaveOrder = WaveOrder.DISTANCE, read_off: bool = True):
    """Steps 2-4 on the paper's inputs: grow, hull (or exact pieces), scan-line fill.

    Returns the :class:`PotentialField` and the exact :class:`GeometryChecker` of the
    grown obstacles.  ``grown``: the obstacles of a geometry without occupancy layers,
    already grown (:func:`modify_obstacles` of its polygons), and ``checker``, their
    :class:`GeometryChecker`, to reuse.  ``order``: the exact wave's :class:`WaveOrder`;
    ``read_off``: :class:`PotentialField`'s.
    """
    nb = neighbourhood(directions, geometry.dim)
    spec = GridSpec.covering(geometry.lo, geometry.hi, resolution, nb.radius)
    check_cells(spec, max_cells)
    aligned = [(lay, off) for lay in geometry.layers
               if (off := lay.aligned_with(spec.lo, spec.resolution)) is not None]
    others = [lay for lay in geometry.layers if all(lay is not a for a, _ in aligned)]
    polygons = dataclasses.replace(geometry, layers=tuple(others)).as_polygons() \
        if geometry.layers else geometry  # (a copy checks every obstacle again)
    grown = grown if grown is not None and not geometry.layers else modify_obstacles(polygons)
    template = fill_grown(spec, grown, hull, should_stop)
    if checker is None or geometry.layers:
        checker = GeometryChecker(grown, geometry.lo, geometry.hi)
    if not aligned:
        return PotentialField(spec, directions, template, potentials, order,
                              own_template=True, read_off=read_off), checker
    blocked = np.zeros(spec.shape, dtype=bool)
    for lay, (oi, oj) in aligned:  # the layer's cells on the planner's grid (clipped)
        src = lay.blocked[max(0, -oi):, max(0, -oj):]
        i0, j0 = max(0, oi), max(0, oj)
        w, h = min(src.shape[0], spec.shape[0] - i0), min(src.shape[1], spec.shape[1] - j0)
        if w > 0 and h > 0:
            blocked[i0:i0 + w, j0:j0 + h] |= src[:w, :h]
    mark_grown(template, blocked, footprint_kernel(geometry.robot, spec.resolution), spec.pad,
               OBSTACLE)
    checker = AllCheckers([checker, RasterChecker(blocked, spec.lo, spec.resolution,
                                                  geometry.robot)])
    return PotentialField(spec, directions, template, potentials, order,
                          own_template=True, read_off=read_off), checker
