"""The paper's planner as a pipeline of named steps (Gupta & Jaiswal 2013, Section 6.2).

1. Inputs (6.2.1.1): obstacles as point sets, the robot polygon, the workspace
   rectangle (box in 3D), the angle resolution -> :class:`PlanningGeometry`.
2. Modify obstacles (6.2.2.2): Minkowski sum with the reflected robot
   -> :func:`modify_obstacles`.
3. Convex hull of each modified obstacle (6.2.2.3) -> :func:`obstacle_regions` with
   ``hull="convex"`` (the paper's choice) or ``hull="exact"`` (the union of convex
   pieces; the hull closes concave traps).
4. Scan-line fill (6.2.2.4): obstacle cells get potential -1 -> :func:`fill_obstacles`.
5. Potentials (6.2.2.1, 6.2.2.4): goal 0, increasing outward -> :class:`PotentialField`.
6. Failure when the potential at start or goal is infinite or negative ("Procedure Find
   Path") -> :func:`potplan.findpath.find_path` returns a
   :class:`~potplan.findpath.FindPathResult` with the reason.
7. A* over the potentials (6.2.2.5), or the paper's descent rule (``mode="descent"``)
   -> :mod:`potplan.findpath`, on the search kernels of :mod:`potplan.astar`.
8. The sub-goal local map for moving obstacles (6.2.3) -> :mod:`potplan.local`.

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
  (:func:`potplan.potentials.move_allowed`), for the wave and for A*.  The paper moves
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
- The local map (6.2.3, :mod:`potplan.local`) reads a sub-goal it cannot reach right now
  (no free local path in its window) like an occupied one, and when every candidate
  sub-goal is occupied or unreachable the robot waits in place for the obstacles to move
  instead of failing: the paper says how to replace an occupied sub-goal but not what
  the robot does when no replacement is free.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from .astar import AStarSearch
from .geometry import convex_hull_2d, convex_hull_3d, convex_pieces, minkowski_sum_convex, reflect
from .grid import GridSpec, neighbourhood
from .layers import AllCheckers, RasterChecker, footprint_kernel, grow_layer
from .potentials import OBSTACLE, UNREACHED, Wavefront, new_potential_array
from .scanline import fill_convex_3d, fill_polygon

HULLS = ("convex", "exact")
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
    layers : occupancy grids (:class:`potplan.layers.OccupancyLayer`, 2D), grown by
        raster operations on the planner's grid when aligned with it, else taken as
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


# -- steps 2 and 3 --
def modify_obstacles(geometry: PlanningGeometry) -> list[list[np.ndarray]]:
    """Grow every obstacle by the robot's shape (paper 6.2.2.2).

    Returns, per obstacle, the convex pieces of ``O (+) (-R)``: the Minkowski sums of
    each convex piece of the obstacle with each convex piece of the reflected robot.
    Their union is exactly the set of reference-point positions where the robot
    overlaps the obstacle.
    """
    if geometry.dim == 2:
        robot_pieces = [reflect(p) for p in convex_pieces(np.asarray(geometry.robot, float))]
        out = []
        for obs in geometry.obstacles:
            out.append([minkowski_sum_convex(o, r) for o in convex_pieces(np.asarray(obs, float))
                        for r in robot_pieces])
        return out
    robot = reflect(convex_hull_3d(geometry.robot)[0])
    return [[minkowski_sum_convex(convex_hull_3d(obs)[0], robot)] for obs in geometry.obstacles]


def obstacle_regions(grown: list[list[np.ndarray]], hull: str = "convex") -> list[np.ndarray]:
    """The regions to fill: the convex hull of each grown obstacle (paper 6.2.2.3), or
    with ``hull="exact"`` the grown obstacle's convex pieces themselves."""
    if hull not in HULLS:
        raise ValueError(f"hull must be one of {HULLS}, got {hull!r}")
    if hull == "exact":
        return [p for pieces in grown for p in pieces]
    out = []
    for pieces in grown:
        pts = np.vstack(pieces)
        out.append(convex_hull_2d(pts) if pts.shape[1] == 2 else convex_hull_3d(pts)[0])
    return out


# -- step 4 --
def fill_obstacles(spec: GridSpec, regions: list[np.ndarray], should_stop=None) -> np.ndarray:
    """Scan-line fill of every region (paper 6.2.2.4) into a fresh padded potential array:
    obstacle cells -1, other inside cells "infinity", padding "infinity" (6.2.2.1).

    Raises TimeoutError when ``should_stop()`` becomes true between two regions.
    """
    pot = new_potential_array(spec.padded_shape, spec.pad)
    for region in regions:
        if should_stop is not None and should_stop():
            raise TimeoutError("stopped while filling obstacles")
        if spec.dim == 2:
            fill_polygon(pot, region, spec.lo, spec.resolution, spec.pad)
        else:
            fill_convex_3d(pot, region, spec.lo, spec.resolution, spec.pad)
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
                        hull: str = "convex", should_stop=None, max_cells: int | None = None):
    """Steps 2-4 on the paper's inputs: grow, hull (or exact pieces), scan-line fill.

    Returns the :class:`PotentialField` and the exact :class:`GeometryChecker` of the
    grown obstacles.
    """
    nb = neighbourhood(directions, geometry.dim)
    spec = GridSpec.covering(geometry.lo, geometry.hi, resolution, nb.radius)
    check_cells(spec, max_cells)
    aligned = [(lay, off) for lay in geometry.layers
               if (off := lay.aligned_with(spec.lo, spec.resolution)) is not None]
    others = [lay for lay in geometry.layers if all(lay is not a for a, _ in aligned)]
    polygons = dataclasses.replace(geometry, layers=tuple(others)).as_polygons()
    grown = modify_obstacles(polygons)
    template = fill_obstacles(spec, obstacle_regions(grown, hull), should_stop)
    checker = GeometryChecker([p for ps in grown for p in ps], geometry.lo, geometry.hi)
    if not aligned:
        return PotentialField(spec, directions, template), checker
    blocked = np.zeros(spec.shape, dtype=bool)
    for lay, (oi, oj) in aligned:  # the layer's cells on the planner's grid (clipped)
        src = lay.blocked[max(0, -oi):, max(0, -oj):]
        i0, j0 = max(0, oi), max(0, oj)
        w, h = min(src.shape[0], spec.shape[0] - i0), min(src.shape[1], spec.shape[1] - j0)
        if w > 0 and h > 0:
            blocked[i0:i0 + w, j0:j0 + h] |= src[:w, :h]
    raster = grow_layer(blocked, footprint_kernel(geometry.robot, spec.resolution))
    pad = spec.pad
    template[pad:-pad, pad:-pad][raster] = OBSTACLE
    checker = AllCheckers([checker, RasterChecker(blocked, spec.lo, spec.resolution,
                                                  geometry.robot)])
    return PotentialField(spec, directions, template), checker


# -- exact segment checks --
class GeometryChecker:
    """Exact state and segment tests against convex C-space pieces (Cyrus-Beck clipping).

    A segment collides when it enters a piece's interior by more than ``tol``; touching
    a boundary is free.  Segments must also stay in the workspace box.
    """

    def __init__(self, pieces: list[np.ndarray], lo, hi, tol: float = 1e-9):
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.tol = tol
        normals, offsets, owner = [], [], []
        for k, p in enumerate(pieces):
            n, d = _halfspaces(p)
            normals.append(n)
            offsets.append(d)
            owner.append(np.full(len(d), k))
        self.count = len(pieces)
        dim = len(self.lo)
        self.normals = np.vstack(normals) if normals else np.zeros((0, dim))
        self.offsets = np.concatenate(offsets) if offsets else np.zeros(0)
        self.owner = np.concatenate(owner) if owner else np.zeros(0, dtype=int)
        self.segment_checks = 0

    def in_bounds(self, q) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lo - 1e-12) and np.all(q <= self.hi + 1e-12))

    def state_free(self, q) -> bool:
        return self.segment_free(q, q)

    def segment_free(self, a, b) -> bool:
        self.segment_checks += 1
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        if not (self.in_bounds(a) and self.in_bounds(b)):
            return False
        if self.count == 0:
            return True
        # n.(a + t(b-a)) <= d - tol for the interior: num + t*den <= 0
        num = self.normals @ a - self.offsets + self.tol
        den = self.normals @ (b - a)
        t_enter = np.zeros(self.count)
        t_exit = np.ones(self.count)
        par = np.abs(den) < 1e-15
        outside_par = par & (num > 0)
        dead = np.zeros(self.count, dtype=bool)
        np.logical_or.at(dead, self.owner[outside_par], True)
        t = np.where(par, 0.0, -num / np.where(par, 1.0, den))
        entering = (~par) & (den < 0)
        exiting = (~par) & (den > 0)
        np.maximum.at(t_enter, self.owner[entering], t[entering])
        np.minimum.at(t_exit, self.owner[exiting], t[exiting])
        hit = (~dead) & (t_enter < t_exit)
        return not bool(hit.any())


def _halfspaces(piece: np.ndarray):
    """Outward normals ``n`` and offsets ``d`` with ``piece = {x : n.x <= d}``."""
    if piece.shape[1] == 2:
        h = convex_hull_2d(piece)  # counter-clockwise
        e = np.roll(h, -1, axis=0) - h
        n = np.c_[e[:, 1], -e[:, 0]]
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        return n, np.einsum("ij,ij->i", n, h)
    v, f = convex_hull_3d(piece)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return n, np.einsum("ij,ij->i", n, v[f[:, 0]])


# -- step 5: the potential field --
class PotentialField:
    """Obstacle grid plus the wavefront potentials for the current goal cell.

    Keeps the obstacle mask (1 byte a cell) and one potential array (4 bytes) for the
    last goal, so further queries to that goal reuse the potentials.
    """

    def __init__(self, spec: GridSpec, directions: int, template: np.ndarray):
        self.spec = spec
        self.nb = neighbourhood(directions, spec.dim)
        if spec.pad < self.nb.radius:
            raise ValueError("grid padding is smaller than the neighbourhood radius")
        self.offsets = spec.offsets_flat(self.nb)
        self.tstart, self.tcells = spec.touched_flat(self.nb)
        self.lengths = np.asarray(self.nb.lengths)
        self.blocked_mask = (template == OBSTACLE).reshape(-1)
        self.outside_mask = None
        self.padded_shape = spec.padded_shape
        self.goal_cell: int | None = None
        self.pot: np.ndarray | None = None
        self.wave_expanded = 0
        self.wave_time_s = 0.0
        reverse = [self.nb.offsets.index(tuple(-x for x in v)) for v in self.nb.offsets]
        self.search = AStarSearch(self.padded_shape, self.offsets, self.lengths, self.tstart,
                                  self.tcells, reverse, self.nb.offsets)

    @classmethod
    def from_occupancy(cls, occupied: np.ndarray, directions: int = 8,
                       lo=None, resolution: float = 1.0) -> PotentialField:
        """A field over a boolean occupancy array indexed ``[x, y(, z)]`` (True blocked)."""
        occupied = np.asarray(occupied, dtype=bool)
        dim = occupied.ndim
        nb = neighbourhood(directions, dim)
        lo = tuple(0.0 for _ in range(dim)) if lo is None else tuple(lo)
        spec = GridSpec(lo, float(resolution), occupied.shape, nb.radius)
        template = new_potential_array(spec.padded_shape, spec.pad)
        inner = tuple(slice(spec.pad, s - spec.pad) for s in spec.padded_shape)
        template[inner][occupied] = OBSTACLE
        return cls(spec, directions, template)

    def fresh_potentials(self) -> np.ndarray:
        pot = new_potential_array(self.padded_shape, self.spec.pad).reshape(-1)
        pot[self.blocked_mask] = OBSTACLE
        return pot

    def potentials(self, goal, should_stop=None) -> np.ndarray:
        """Flat potentials with ``goal`` at 0 (computed once per goal cell).

        ``goal`` is one flat cell or a tuple of them (a wavefront seeded from several
        goals: each cell's potential counts the moves to the nearest goal).

        Raises
        ------
        TimeoutError
            If ``should_stop()`` becomes true first.
        """
        cells = sorted({int(g) for g in np.atleast_1d(goal)})
        goal = cells[0] if len(cells) == 1 else tuple(cells)
        if self.goal_cell == goal and self.pot is not None:
            return self.pot
        t0 = time.perf_counter()
        self.pot = None
        pot = self.fresh_potentials()
        if np.any(pot[np.atleast_1d(goal)] != UNREACHED):
            raise ValueError("the goal cell is not a free cell inside the workspace")
        wave = Wavefront(pot, goal, self.offsets, self.tstart, self.tcells)
        if not wave.run(should_stop):
            raise TimeoutError("wavefront stopped by the termination condition")
        self.pot, self.goal_cell = pot, goal
        self.wave_expanded = wave.expanded
        self.wave_time_s = time.perf_counter() - t0
        return pot

    def potential_grid(self) -> np.ndarray | None:
        """Potentials of the inside cells, indexed [x, y(, z)] (None before a query)."""
        if self.pot is None:
            return None
        p = self.spec.pad
        arr = self.pot.reshape(self.padded_shape)
        return arr[tuple(slice(p, s - p) for s in self.padded_shape)]

    def bytes_per_cell(self) -> float:
        """Memory held per inside cell by the field and its A* (measured from arrays)."""
        s = self.search
        held = self.blocked_mask.nbytes + s.g.nbytes + s.parent.nbytes + s.seen.nbytes
        held += s.hf.nbytes + s.hg.nbytes + s.hi.nbytes + s.blocked.nbytes
        if self.pot is not None:
            held += self.pot.nbytes
        return held / self.spec.cells
