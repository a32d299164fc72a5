"""The judge's own geometry: hulls, convex pieces, widths and Minkowski sums from the
field's libraries, sharing no code with the planners it judges.

The certifier (:mod:`benchmarks.world.collision`), the references and the space-time
oracle build every shape here: 2D hulls and unions from GEOS (shapely), 3D hulls from
qhull (``scipy.spatial.ConvexHull``), convex pieces from shapely's constrained Delaunay
triangulation merged while their union stays convex, Minkowski sums of convex pieces as
the hull of the pairwise vertex sums.  potplan has its own versions of these steps (the
paper's 6.2.2.2-6.2.2.3); a bug in those must not be able to pass its own
certification, so none of them is used here (``tests/test_architecture.py``).
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPoint, Polygon

__all__ = ["batch_state_checker", "cell_rectangles", "convex_parts", "grown", "hull_2d",
           "hull_3d", "small_hull_2d", "width_2d"]


def hull_2d(points) -> np.ndarray:
    """Vertices of the convex hull of 2D points, counter-clockwise (GEOS); fewer than
    three rows when the points are collinear or coincide.

    Examples
    --------
    >>> hull_2d([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2]]).shape
    (4, 2)
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    h = MultiPoint(pts).convex_hull
    if h.geom_type != "Polygon":
        return np.unique(pts, axis=0)
    h = shapely.orient_polygons(h) if hasattr(shapely, "orient_polygons") else \
        shapely.geometry.polygon.orient(h, 1.0)
    return np.asarray(h.exterior.coords, dtype=float)[:-1]


def small_hull_2d(points) -> list[tuple[float, float]]:
    """:func:`hull_2d` for the few points of one swept robot piece, on Python floats:
    gift wrapping (Jarvis 1973), counter-clockwise from the lowest, then leftmost, point,
    collinear points dropped.  GEOS's call overhead is several times the work on eight
    points, and the certifier builds one hull per checked segment;
    ``tests/test_shapes.py`` checks this one against GEOS on random point sets.

    Examples
    --------
    >>> small_hull_2d([(0, 0), (2, 0), (1, 1), (2, 2), (0, 2)])
    [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]
    """
    pts = list({(float(x), float(y)) for x, y in points})
    if len(pts) <= 2:
        return sorted(pts)
    first = min(pts, key=lambda p: (p[1], p[0]))
    hull, here = [], first
    while True:
        hull.append(here)
        best = None
        for p in pts:
            if p == here:
                continue
            if best is None:
                best = p
                continue
            turn = ((best[0] - here[0]) * (p[1] - here[1]) -
                    (best[1] - here[1]) * (p[0] - here[0]))
            # p lies clockwise of the best candidate (right of here->best), or on that
            # ray farther out: it wraps tighter
            if turn < 0 or (turn == 0 and (p[0] - here[0]) ** 2 + (p[1] - here[1]) ** 2 >
                            (best[0] - here[0]) ** 2 + (best[1] - here[1]) ** 2):
                best = p
        here = best
        if here == first or len(hull) > len(pts):
            return hull


def hull_3d(points) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, outward counter-clockwise triangles) of a 3D point set's hull (qhull).

    Examples
    --------
    >>> v, f = hull_3d([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)])
    >>> len(v), len(f)
    (8, 12)
    """
    from scipy.spatial import ConvexHull, QhullError

    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    try:
        hull = ConvexHull(pts)
    except (QhullError, ValueError) as e:
        raise ValueError(f"the points span no volume ({e.__class__.__name__})") from None
    index = {int(v): k for k, v in enumerate(hull.vertices)}
    verts = pts[hull.vertices]
    centre = verts.mean(axis=0)
    faces = []
    for tri in hull.simplices:
        a, b, c = (index[int(i)] for i in tri)
        n = np.cross(verts[b] - verts[a], verts[c] - verts[a])
        faces.append((a, b, c) if np.dot(n, verts[a] - centre) > 0 else (a, c, b))
    return verts, np.asarray(faces, dtype=np.int64)


def _is_convex(poly: Polygon, tol: float = 1e-12) -> bool:
    return poly.convex_hull.area - poly.area <= tol * max(1.0, poly.area)


def convex_parts(polygon) -> list[np.ndarray]:
    """Convex pieces whose union is the simple polygon: its constrained Delaunay
    triangles (shapely), merged pairwise along shared edges while the union stays
    convex.  A convex polygon is its own hull.

    Examples
    --------
    >>> u = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
    >>> parts = convex_parts(u)
    >>> len(parts) >= 3, round(sum(Polygon(p).area for p in parts), 9)
    (True, 7.0)
    """
    poly = polygon if isinstance(polygon, Polygon) else Polygon(np.asarray(polygon, float))
    if _is_convex(poly):
        return [hull_2d(np.asarray(poly.exterior.coords))]
    pieces = [t for t in shapely.constrained_delaunay_triangles(poly).geoms if t.area > 0]
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                shared = pieces[i].intersection(pieces[j])
                if shared.length <= 0:
                    continue
                union = pieces[i].union(pieces[j])
                if union.geom_type == "Polygon" and _is_convex(union):
                    pieces[i] = union
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    return [hull_2d(np.asarray(p.exterior.coords)) for p in pieces]


def width_2d(vertices) -> float:
    """The minimum width of a convex polygon: over the edges of its hull, the largest
    distance of a vertex from the edge's line, the smallest of those.

    Examples
    --------
    >>> width_2d([[0, 0], [4, 0], [4, 1], [0, 1]])
    1.0
    """
    h = hull_2d(vertices)
    if len(h) < 3:
        return 0.0
    e = np.roll(h, -1, axis=0) - h
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]
    d = np.abs(np.einsum("kj,ij->ki", n, h) - np.einsum("kj,kj->k", n, h)[:, None])
    return float(d.max(axis=1).min())


def grown(obstacle, robot) -> Polygon:
    """The C-space obstacle ``O (+) (-R)`` of a 2D obstacle for a 2D robot (vertices
    relative to its reference point), exact: the union over pairs of convex pieces of
    the hull of the pairwise vertex sums.

    Examples
    --------
    >>> round(grown([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...             [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]).area, 9)
    4.0
    """
    parts = []
    for o in convex_parts(np.asarray(obstacle, dtype=float)[:, :2]):
        for r in convex_parts(np.asarray(robot, dtype=float)[:, :2]):
            sums = (o[:, None, :] - r[None, :, :]).reshape(-1, 2)
            parts.append(MultiPoint(sums).convex_hull)
    return shapely.union_all(parts)


class batch_state_checker:  # noqa: N801 -- named for what it answers, like a function
    """``states_free(points)`` of a 2D robot against polygons: a state collides when
    it lies inside a C-space obstacle by more than ``tol`` (touching is free; a negative
    ``tol`` asks for a clearance of ``-tol``), its reference point within the workspace
    ``lo``-``hi`` (the state space's bounds, as the collision world's ``in_bounds``).
    GEOS's vectorised point-in-polygon on the union of the grown obstacles; with a
    ``raster`` (a grid map's :class:`~benchmarks.world.raster.OccupancyRaster`) each
    state's robot pieces are also asked of the raster, which calls touching a collision
    and grows the cells by ``-tol`` when ``tol`` is negative.
    """

    def __init__(self, obstacles, robot, lo, hi, tol: float = 1e-9, raster=None):
        cspace = shapely.union_all([grown(o, robot) for o in obstacles]) if obstacles \
            else Polygon()
        self.region = cspace.buffer(-tol) if tol else cspace
        shapely.prepare(self.region)
        self.lo = np.asarray(lo, dtype=float)[:2]
        self.hi = np.asarray(hi, dtype=float)[:2]
        self.raster, self.grow = raster, max(0.0, -tol)
        self.pieces = convex_parts(np.asarray(robot, dtype=float)[:, :2])

    def states_free(self, points) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        free = np.all((p >= self.lo - 1e-12) & (p <= self.hi + 1e-12), axis=1)
        if not self.region.is_empty:
            free &= ~shapely.contains_xy(self.region, p[:, 0], p[:, 1])
        if self.raster is not None and free.any():
            free[free] = ~self.raster.states_hit(self.pieces, p[free], self.grow)
        return free


def cell_rectangles(blocked_xy: np.ndarray, origin, cell: float) -> np.ndarray:
    """Blocked cells (``blocked_xy[i, j]``: column i from the left, row j from the
    bottom) as few rectangles ``(x0, y0, x1, y1)`` whose union is exactly those cells:
    each column's vertical runs, a run extended over the next columns that have the same
    run.

    Examples
    --------
    >>> b = np.zeros((3, 3), dtype=bool); b[0:2, 1] = True
    >>> cell_rectangles(b, (0.0, 0.0), 1.0).tolist()
    [[0.0, 1.0, 2.0, 2.0]]
    """
    b = np.asarray(blocked_xy, dtype=bool)
    open_runs: dict[tuple[int, int], int] = {}  # (j0, j1) -> first column
    out = []
    for i in range(b.shape[0] + 1):
        col = b[i] if i < b.shape[0] else np.zeros(b.shape[1], dtype=bool)
        edges = np.flatnonzero(np.diff(np.r_[0, col.astype(np.int8), 0]))
        runs = set(zip(edges[::2].tolist(), edges[1::2].tolist()))
        for run in [r for r in open_runs if r not in runs]:
            out.append((open_runs.pop(run), run[0], i, run[1]))
        for run in runs:
            open_runs.setdefault(run, i)
    ox, oy = float(origin[0]), float(origin[1])
    rects = [(ox + i0 * cell, oy + j0 * cell, ox + i1 * cell, oy + j1 * cell)
             for i0, j0, i1, j1 in sorted(out)]
    return np.asarray(rects, dtype=float).reshape(-1, 4)


def box_polygon(x0: float, y0: float, x1: float, y1: float) -> Polygon:
    """The axis-aligned rectangle ``[x0, x1] x [y0, y1]``."""
    return Polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


class PolygonClearance:
    """Exact distances (GEOS) from a 2D robot, translated to a state, to fixed polygons
    and to moving ones placed at their offsets: the judge's clearance metric.

    fcl's GJK distance between prisms with parallel faces answers with a vertex-to-vertex
    distance (1.58 m for a 1.5 m gap between aligned squares), so the certifier measures
    2D clearance here instead.
    """

    def __init__(self, polygons, robot_points):
        from shapely.strtree import STRtree

        self._tree = STRtree(list(polygons)) if len(polygons) else None
        self._robot = Polygon(np.asarray(robot_points, dtype=float)[:, :2])

    def at(self, q, movers=()) -> float:
        """Distance of the robot at ``q`` to the nearest polygon (0 when touching or
        overlapping; ``inf`` with nothing); ``movers`` are (polygon, offset) pairs."""
        from shapely.affinity import translate

        robot = translate(self._robot, float(q[0]), float(q[1]))
        best = np.inf
        if self._tree is not None:
            _, distance = self._tree.query_nearest(robot, return_distance=True,
                                                   all_matches=False)
            best = float(np.min(distance))
        for polygon, offset in movers:
            best = min(best, robot.distance(translate(polygon, float(offset[0]),
                                                      float(offset[1]))))
        return max(float(best), 0.0)
