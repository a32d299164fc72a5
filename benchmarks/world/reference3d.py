"""An independent reference length for 3D scenes: bounds that share no code with potplan.

The shortest path among polyhedra in 3D bends only on the obstacles' edges, at points
that are not known in advance (finding it is NP-hard in general; Canny & Reif 1987), so
no exact reference is computed.  Instead, two bounds:

- **upper bound** (kind ``"visibility-3d"``): the C-space obstacles are the Minkowski
  sums of each (convex) obstacle with the reflected robot (the convex hull of all
  pairwise vertex differences, from ``scipy.spatial.ConvexHull``); their edges are
  subdivided into pieces no longer than ``spacing``, every vertex and subdivision point
  is moved outward by a relative :data:`MARGIN`, and the shortest path through the
  visibility graph of those points (lazy A*: a node's visible neighbours are found
  when it is settled, by a vectorised slab test of each segment against every
  obstacle's half-spaces) is then *refined*: each bend slides along its edge to shorten
  the path (coordinate descent on a convex function), keeping every segment free.  The
  result is certified by the benchmark's exact swept check (fcl); it is a real path, so
  its length is an upper bound on the optimum.
- **lower bound**: the straight-line distance from start to goal.

Only what is stated in ``Reference.kind`` is claimed: a planner's certified path may be
shorter than an upper bound (by at most the subdivision's error), never shorter than the
lower bound.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

#: the nodes sit this far (relative to the obstacle's size) outside the C-space obstacle
MARGIN = 1e-5
#: the longest piece of a subdivided edge (m)
SPACING = 0.25


class Polytope:
    """A convex C-space obstacle: vertices, edges and half-spaces ``A x + b <= 0``."""

    def __init__(self, points: np.ndarray):
        from scipy.spatial import ConvexHull

        hull = ConvexHull(points)
        self.vertices = points[hull.vertices]
        self.A, self.b = hull.equations[:, :3], hull.equations[:, 3]
        self.center = self.vertices.mean(axis=0)
        self.edges = _hull_edges(hull, points)

    def pushed(self, p: np.ndarray) -> np.ndarray:
        """``p`` moved outward from the centre by the relative margin."""
        return self.center + (p - self.center) * (1.0 + MARGIN)


def _hull_edges(hull, points) -> list[tuple[np.ndarray, np.ndarray]]:
    """The polytope's edges: pairs of vertices shared by two facets of different planes
    (qhull triangulates faces; a diagonal of a flat face is no edge)."""
    facets_of: dict[tuple[int, int], list[int]] = {}
    for f, simplex in enumerate(hull.simplices):
        for i in range(3):
            a, b = sorted((int(simplex[i]), int(simplex[(i + 1) % 3])))
            facets_of.setdefault((a, b), []).append(f)
    out = []
    for (a, b), fs in facets_of.items():
        if len(fs) == 2 and not np.allclose(hull.equations[fs[0]], hull.equations[fs[1]],
                                            atol=1e-9):
            out.append((points[a], points[b]))
    return out


def cspace_polytopes(scene) -> list[Polytope]:
    """Minkowski sums of every static obstacle with the reflected robot."""
    robot = np.asarray(scene.robot.shape.points(), float)
    out = []
    for o in scene.obstacles:
        pts = np.asarray(o.points(), float)
        out.append(Polytope((pts[:, None, :] - robot[None, :, :]).reshape(-1, 3)))
    return out


class Planes:
    """Every polytope's half-spaces stacked, for one vectorised test of many segments."""

    def __init__(self, polys: list[Polytope]):
        self.A = np.vstack([p.A for p in polys]) if polys else np.zeros((0, 3))
        self.b = np.concatenate([p.b for p in polys]) if polys else np.zeros(0)
        sizes = [len(p.b) for p in polys]
        self.starts = np.cumsum([0] + sizes[:-1]).astype(int)


def segments_free(p: np.ndarray, qs: np.ndarray, planes: Planes) -> np.ndarray:
    """Which segments ``p -> qs[i]`` avoid the interior of every polytope (slab test:
    the parameter interval inside all half-spaces of one polytope is empty)."""
    if not len(planes.b):
        return np.ones(len(qs), bool)
    d = qs - p
    num = -(planes.A @ p + planes.b)  # per plane: inside where t * (A d) < num
    den = d @ planes.A.T  # (n, planes)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = num[None, :] / den
    enter = np.where(den < 0, t, -np.inf)
    leave = np.where(den > 0, t, np.inf)
    # a plane the segment runs parallel to and outside of excludes the whole segment
    never = (den == 0) & (num[None, :] <= 0)
    enter = np.where(never, np.inf, enter)
    enter = np.maximum(np.maximum.reduceat(enter, planes.starts, axis=1), 0.0)
    leave = np.minimum(np.minimum.reduceat(leave, planes.starts, axis=1), 1.0)
    return ~np.any(leave - enter > 1e-12, axis=1)


def graph_nodes(polys: list[Polytope], lo, hi, spacing: float):
    """Points on (just outside) every C-space edge, with the edge each lies on."""
    pts, on_edge = [], []
    for poly in polys:
        for a, b in poly.edges:
            a2, b2 = poly.pushed(a), poly.pushed(b)
            k = max(1, int(math.ceil(np.linalg.norm(b - a) / spacing)))
            for s in np.linspace(0.0, 1.0, k + 1):
                pts.append(a2 + s * (b2 - a2))
                on_edge.append((a2, b2))
    pts = np.asarray(pts).reshape(-1, 3)
    keep = np.all((pts >= lo) & (pts <= hi), axis=1)
    for poly in polys:  # a node inside another obstacle is no node
        keep &= ~np.all(pts @ poly.A.T + poly.b < -1e-12, axis=1)
    return pts[keep], [e for e, k in zip(on_edge, keep) if k]


def lazy_astar(nodes: np.ndarray, planes: Planes, start: int, goal: int) -> list[int] | None:
    """Shortest node sequence from start to goal in the visibility graph (A* with the
    straight-line distance to the goal, consistent); a node's visible neighbours are
    computed when it is settled."""
    dist = np.full(len(nodes), np.inf)
    prev = np.full(len(nodes), -1)
    h = np.linalg.norm(nodes - nodes[goal], axis=1)
    dist[start] = 0.0
    done = np.zeros(len(nodes), bool)
    heap = [(float(h[start]), start)]
    while heap:
        _, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        d = dist[u]
        if u == goal:
            path = [u]
            while path[-1] != start:
                path.append(int(prev[path[-1]]))
            return path[::-1]
        todo = np.flatnonzero(~done)
        seen = todo[segments_free(nodes[u], nodes[todo], planes)]
        nd = d + np.linalg.norm(nodes[seen] - nodes[u], axis=1)
        better = nd < dist[seen]
        for v, dv in zip(seen[better], nd[better]):
            dist[v], prev[v] = dv, u
            heapq.heappush(heap, (float(dv + h[v]), int(v)))
    return None


def refine(path: np.ndarray, edges: list, planes: Planes, rounds: int = 60) -> np.ndarray:
    """Slide each bend along its edge to shorten the path (golden-section search per
    bend, in turns), accepting only moves that keep both adjacent segments free."""
    path = path.copy()
    for _ in range(rounds):
        gained = 0.0
        for i in range(1, len(path) - 1):
            a, b = edges[i]
            before = np.linalg.norm(path[i] - path[i - 1]) + np.linalg.norm(path[i + 1] - path[i])
            s = _best_on_segment(path[i - 1], path[i + 1], a, b)
            q = a + s * (b - a)
            after = np.linalg.norm(q - path[i - 1]) + np.linalg.norm(path[i + 1] - q)
            if after < before - 1e-12 and segments_free(path[i - 1], q[None], planes)[0] and \
                    segments_free(q, path[i + 1][None], planes)[0]:
                path[i], gained = q, gained + before - after
        if gained < 1e-10:
            break
    return path


def _best_on_segment(p, r, a, b, iters: int = 60) -> float:
    """argmin over s in [0, 1] of |p - x(s)| + |x(s) - r|, x(s) = a + s (b - a) (convex)."""
    def f(s):
        x = a + s * (b - a)
        return np.linalg.norm(x - p) + np.linalg.norm(r - x)

    lo, hi, g = 0.0, 1.0, (math.sqrt(5) - 1) / 2
    for _ in range(iters):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if f(m1) < f(m2):
            hi = m2
        else:
            lo = m1
    return (lo + hi) / 2


def visibility_upper_bound(scene, spacing: float = SPACING):
    """(length, path points) of the refined visibility-graph path, or (inf, ()) when the
    graph does not connect start and goal."""
    polys = cspace_polytopes(scene)
    lo, hi = np.asarray(scene.workspace.min, float), np.asarray(scene.workspace.max, float)
    nodes, edges = graph_nodes(polys, lo, hi, spacing)
    s, g = np.asarray(scene.start, float), np.asarray(scene.goal, float)
    nodes = np.vstack([s, g, nodes])
    edges = [(s, s), (g, g), *edges]
    planes = Planes(polys)
    seq = lazy_astar(nodes, planes, 0, 1)
    if seq is None:
        return math.inf, ()
    path = refine(nodes[seq], [edges[k] for k in seq], planes)
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()), tuple(map(tuple, path))
