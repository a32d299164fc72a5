"""Our extension: the paper's planner over (x, y, theta) by C-space slicing.

The paper (Gupta & Jaiswal 2013, 6.2) plans for a translating robot.  A rotating robot
is planned as C-space slicing does it (Lozano-Perez 1983; Latombe 1991, ch. 4):

1. **Slices.** ``K`` orientation slices, slice ``k`` centred at ``theta_k = 2 pi k / K``
   (wrapped to ``[-pi, pi)``) covering ``[theta_k - pi/K, theta_k + pi/K]``.
2. **Swept robot** (:func:`swept_robot`): the robot turned over its slice's interval lies
   in the union, over its convex pieces, of the hull of the piece at both interval ends
   grown by the sagitta ``r (1 - cos(pi/K))`` (``r`` the piece's largest vertex distance
   from the reference point): a point of an arc is within the sagitta of its chord, and
   a point of a convex piece is a convex combination of its vertices at every angle.
   Conservative: a cell free in a slice is free for every angle of it.
3. **The paper's steps per slice**: the obstacles grown by the swept robot (6.2.2.2), the
   convex hull or exact pieces (6.2.2.3), the scan-line fill (6.2.2.4), on one (x, y)
   grid: :func:`slice_masks`.
4. **Potentials and search over (x, y, theta)** (:class:`SliceGraph`): moves within a
   slice to the 4 or 8 neighbouring cells (no corner cutting), and between neighbouring
   slices in place (theta wraps around); costs in OMPL's SE(2) metric (cell distance plus
   0.5 times the turn).  The potentials are the exact distances to the goal over this
   graph (scipy's Dijkstra from the goal nodes: the exact-length wave of
   :mod:`potplan.globalmap.ours.exact_distance` on a graph with wrapping), and A* over
   exact potentials reduces to following the shortest-path tree they define, which is
   what :meth:`SliceGraph.path` does.
5. The path is certified segment by segment with the OMPL problem's own motion validator
   (:mod:`potplan.sliced`); a failing move is removed and the search runs again (the
   repair of :mod:`potplan.globalmap.pipeline`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from ..geometry import convex_hull_2d, convex_pieces
from ..grid import GridSpec
from ..pipeline import PlanningGeometry, fill_grown, modify_obstacles
from ..potentials import OBSTACLE

#: SO(2)'s weight in OMPL's SE2StateSpace distance
ANGLE_WEIGHT = 0.5


def slice_angles(k: int) -> np.ndarray:
    """The centre angle of each of ``k`` slices, wrapped to ``[-pi, pi)``."""
    a = 2 * math.pi * np.arange(k) / k
    return (a + math.pi) % (2 * math.pi) - math.pi


def _turned(points: np.ndarray, theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return points @ np.array([[c, s], [-s, c]])


def swept_robot(robot, lo: float, hi: float) -> np.ndarray:
    """A polygon containing the robot turned through every angle of ``[lo, hi]``
    (``hi - lo <= pi``), see the module docstring; its exterior's vertices."""
    half = (hi - lo) / 2
    parts = []
    for piece in convex_pieces(np.asarray(robot, dtype=float)):
        r = float(np.linalg.norm(piece, axis=1).max())
        hull = convex_hull_2d(np.vstack([_turned(piece, lo), _turned(piece, hi)]))
        parts.append(shapely.Polygon(hull).buffer(r * (1 - math.cos(half)),
                                                  join_style="mitre", mitre_limit=10.0))
    union = shapely.union_all(parts)
    if union.geom_type != "Polygon":  # pieces that only touch at a point: their hull
        union = union.convex_hull
    return np.asarray(union.exterior.coords)[:-1]


def slice_masks(geometry: PlanningGeometry, k: int, resolution: float, hull: str,
                should_stop=None):
    """(grid spec, blocked cells (k, nx, ny)) of every slice: the paper's growth, hull
    and fill with the slice's swept robot."""
    centres = slice_angles(k)
    half = math.pi / k
    spec = GridSpec.covering(geometry.lo, geometry.hi, resolution, 1)
    polygons = geometry.as_polygons()  # occupancy layers as their blocked rectangles
    pad, masks = spec.pad, []
    for theta in centres:
        if should_stop is not None and should_stop():
            raise TimeoutError("stopped while growing the orientation slices")
        geo = dataclasses.replace(polygons, robot=swept_robot(geometry.robot, theta - half,
                                                              theta + half))
        template = fill_grown(spec, modify_obstacles(geo), hull, should_stop)
        masks.append(template[pad:-pad, pad:-pad] == OBSTACLE)
    return spec, np.stack(masks)


@dataclasses.dataclass
class SliceGraph:
    """The (x, y, theta) graph of the free cells of every slice (see the module
    docstring); ``removed`` holds the edges the repair forbade."""

    spec: object
    blocked: np.ndarray  # (k, nx, ny)
    directions: int = 8

    def __post_init__(self):
        if self.directions not in (4, 8):
            raise ValueError("the sliced planner moves to 4 or 8 neighbours in the plane")
        free = ~self.blocked
        self.k = free.shape[0]
        self.ids = np.full(free.shape, -1, dtype=np.int64)
        self.ids[free] = np.arange(int(free.sum()))
        self.nodes = int(free.sum())
        self._where = np.nonzero(free)  # node n is at (k, i, j) = self._where[.][n]
        self.angles = slice_angles(self.k)
        src, dst, w = self._edges(free)
        self.src, self.dst, self.w = src, dst, w
        self.alive = np.ones(len(src), dtype=bool)
        self._dist = self._pred = None

    def _edges(self, free: np.ndarray):
        h = self.spec.resolution
        moves = [(1, 0), (0, 1)] + ([(1, 1), (1, -1)] if self.directions == 8 else [])
        k, nx, ny = free.shape
        ids = self.ids
        src, dst, w = [], [], []
        for di, dj in moves:  # each undirected move once: source block -> shifted block
            i0, i1 = max(0, -di), nx - max(0, di)
            j0, j1 = max(0, -dj), ny - max(0, dj)
            here = (slice(None), slice(i0, i1), slice(j0, j1))
            there = (slice(None), slice(i0 + di, i1 + di), slice(j0 + dj, j1 + dj))
            ok = free[here] & free[there]
            if di and dj:  # no corner cutting: both orthogonal cells free
                ok &= free[:, i0 + di:i1 + di, j0:j1] & free[:, i0:i1, j0 + dj:j1 + dj]
            src.append(ids[here][ok])
            dst.append(ids[there][ok])
            w.append(np.full(len(src[-1]), h * math.hypot(di, dj)))
        nxt = free & np.roll(free, -1, axis=0)  # a turn in place to the next slice (wraps)
        src.append(ids[nxt])
        dst.append(np.roll(ids, -1, axis=0)[nxt])
        w.append(np.full(len(src[-1]), ANGLE_WEIGHT * 2 * math.pi / k))
        return np.concatenate(src), np.concatenate(dst), np.concatenate(w)

    def node(self, slice_k: int, cell) -> int:
        return int(self.ids[slice_k, cell[0], cell[1]])

    def _states(self, nodes: list[int]) -> list[tuple[float, float, float]]:
        n = np.asarray(nodes)
        k, i, j = (w[n] for w in self._where)
        lo, h = self.spec.lo, self.spec.resolution
        return [(float(lo[0] + (a + 0.5) * h), float(lo[1] + (b + 0.5) * h),
                 float(self.angles[c])) for c, a, b in zip(k, i, j)]

    def potentials(self, goals: list[int]) -> np.ndarray:
        """Exact distances to the nearest goal node over the graph (inf: unreachable)."""
        alive = self.alive
        g = csr_matrix((self.w[alive], (self.src[alive], self.dst[alive])),
                       shape=(self.nodes, self.nodes))
        self._dist, self._pred, _ = dijkstra(g, directed=False, indices=goals, min_only=True,
                                             return_predecessors=True)
        return self._dist

    def path(self, start: int) -> list[tuple[float, float, float]]:
        """The states from ``start`` down the shortest-path tree to a goal node."""
        nodes = [start]
        while self._pred[nodes[-1]] >= 0:
            nodes.append(int(self._pred[nodes[-1]]))
        return self._states(nodes)

    def forbid(self, a, b) -> bool:
        """Remove the edge between the nodes at states ``a`` and ``b``; False if none."""
        na, nb = self._node_at(a), self._node_at(b)
        hit = ((self.src == na) & (self.dst == nb)) | ((self.src == nb) & (self.dst == na))
        found = bool((hit & self.alive).any())
        self.alive &= ~hit
        return found

    def _node_at(self, q) -> int:
        return self.node(self.nearest_slices(q[2])[0], self.spec.cell_of(q[:2]))

    def nearest_slices(self, theta: float) -> list[int]:
        """The slices by the distance of their centre angle from ``theta``."""
        gap = np.abs(np.angle(np.exp(1j * (self.angles - theta))))
        return [int(k) for k in np.argsort(gap, kind="stable")]
