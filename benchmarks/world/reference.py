"""Reference (optimal) path lengths, to score every planner's path against.

- 2D polygon scenes: the exact shortest path of the robot's reference point among the
  C-space obstacles (the union of the Minkowski sums of the obstacles with the reflected
  robot), inside the workspace box.  The shortest path in a polygonal domain runs along
  straight segments between the start, the goal and vertices of the free space's
  boundary, so it is the shortest path in the visibility graph of those points
  (Lozano-Perez & Wesley 1979).  Kind ``"exact"``.
- MovingAI scenarios: the exact shortest path as above (the map's blocked cells are
  the obstacles) when the map has at most :data:`MAX_VISIBILITY_CELLS` cells, kind
  ``"exact"``; the scenario's optimal octile length, the optimum of the 8-connected grid
  graph (an any-angle path is shorter), is kept beside it as ``grid_optimum``.  On
  larger maps the octile length is the reference, kind ``"scenario"``: a bound for grid
  planners only.
- 3D scenes: an upper bound independent of potplan, kind ``"visibility-3d"``: the
  refined shortest path through a visibility graph on points subdividing the C-space
  obstacles' edges, certified by the exact swept check
  (:mod:`benchmarks.world.reference3d`), with the straight-line distance as the lower
  bound (``Reference.lower``).  (Until the evidence issue this was potplan's own grid
  path at a finer resolution: neither independent nor a bound.)
- 2D scenes with a grid layer of more than :data:`MAX_VISIBILITY_CELLS` cells and no
  scenario length: none (NaN, kind ``"none"``): the visibility graph of thousands of
  grown cells is quadratic in their vertices (hours at 1024^2), and a reference from a
  grid planner would not be independent of potplan.

``math.inf`` means the goal cannot be reached.  Results are cached per scene content.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
import shapely

from .scene import Scene


@dataclass(frozen=True)
class Reference:
    length: float
    kind: str  # "exact", "scenario", "visibility-3d" (an upper bound), "none"
    path: tuple = ()
    lower: float = math.nan  # a lower bound where the reference is only an upper one
    grid_optimum: float = math.nan  # MovingAI: the 8-connected grid graph's optimum


_CACHE: dict[int, Reference] = {}
#: the largest grid layer (cells) whose visibility-graph reference is computed
MAX_VISIBILITY_CELLS = 128 * 128
#: a rotating robot's lower bound: the most obstacle vertices its visibility graph takes
MAX_LOWER_BOUND_VERTICES = 1500


def cspace_union(scene: Scene):
    """Union of the exact C-space obstacles of the static 2D obstacles and grid cells."""
    geo = scene.planning_geometry(moving=False)
    from .shapes import grown as grow

    grown = [grow(o, geo.robot) for o in geo.polygons()]
    return shapely.union_all(grown) if grown else shapely.Polygon()


def visibility_shortest_path(blocked, box, start, goal, eps: float = 1e-9):
    """Shortest path from start to goal avoiding the interior of ``blocked`` within ``box``.

    Returns (length, points); ``(inf, ())`` when unreachable.

    Examples
    --------
    >>> wall = shapely.box(4, 0, 6, 8)
    >>> length, pts = visibility_shortest_path(wall, shapely.box(0, 0, 10, 10), (1, 1), (9, 1))
    >>> round(length, 6) == round(2 * math.hypot(3, 7) + 2, 6), pts[1]
    (True, (4.0, 8.0))
    """
    free = box.difference(blocked)
    closure = free.buffer(eps)  # segments may run along the free space's boundary
    shapely.prepare(closure)
    nodes = [tuple(map(float, start)), tuple(map(float, goal))]
    for poly in getattr(free, "geoms", [free]):
        if poly.is_empty:
            continue
        for ring in [poly.exterior, *poly.interiors]:
            nodes.extend(tuple(map(float, c)) for c in np.asarray(ring.coords)[:-1])
    nodes = list(dict.fromkeys(nodes))
    pts = np.asarray(nodes)
    n = len(pts)
    # all pairs at once: a pair sees each other if the segment avoids the interior
    ii, jj = np.triu_indices(n, k=1)
    segs = shapely.linestrings(np.stack([pts[ii], pts[jj]], axis=1))
    ok = shapely.covers(closure, segs)
    adj: list[list[tuple[int, float]]] = [[] for _ in range(n)]
    for a, b in zip(ii[ok], jj[ok]):
        d = float(np.linalg.norm(pts[a] - pts[b]))
        adj[a].append((b, d))
        adj[b].append((a, d))
    dist = [math.inf] * n
    prev = [-1] * n
    dist[0] = 0.0
    todo = [(0.0, 0)]
    while todo:
        d, u = heapq.heappop(todo)
        if d > dist[u]:
            continue
        if u == 1:
            break
        for v, w in adj[u]:
            if d + w < dist[v]:
                dist[v], prev[v] = d + w, u
                heapq.heappush(todo, (d + w, v))
    if not math.isfinite(dist[1]):
        return math.inf, ()
    path = [1]
    while path[-1] != 0:
        path.append(prev[path[-1]])
    return dist[1], tuple(nodes[k] for k in reversed(path))


def reference(scene: Scene) -> Reference:
    """The reference length of a scene (see the module docstring), cached."""
    key = hash(scene)  # scenes are frozen values: equal scenes share one reference
    if key in _CACHE:
        return _CACHE[key]
    large_grid = scene.dim == 2 and scene.grid is not None and \
        len(scene.grid.rows) * len(scene.grid.rows[0]) > MAX_VISIBILITY_CELLS
    if scene.rotates:
        ref = _rigid_bounds(scene)
    elif scene.reference_length is not None:
        octile = (scene.reference_length if scene.reference_length > 0 or
                  scene.start == scene.goal else math.inf)
        if large_grid or not math.isfinite(octile):
            ref = Reference(octile, "scenario", grid_optimum=octile)
        else:
            ref = _exact_2d(scene, grid_optimum=octile)
    elif large_grid:
        ref = Reference(math.nan, "none")
    elif scene.dim == 2:
        ref = _exact_2d(scene)
    else:
        ref = _bounds_3d(scene)
    _CACHE[key] = ref
    return ref


def _rigid_bounds(scene: Scene) -> Reference:
    """A rotating robot's bounds on its reference point's travel: the scene's
    ``reference_length`` (a path certified when the scene was made or imported: an upper
    bound, kind ``"rigid-upper"``; none: kind ``"none"``) and a lower bound, in 2D the
    shortest path of a point kept off the obstacles by the largest disc about the
    reference point inside the robot (it lies inside the robot at every orientation),
    in 3D the straight line."""
    length = scene.reference_length if scene.reference_length is not None else math.nan
    kind = "rigid-upper" if scene.reference_length is not None else "none"
    lower = math.dist(scene.start[:scene.dim], scene.goal[:scene.dim])
    if scene.dim == 2:
        from .scene import grid_rectangles, shape_polygon

        robot = shapely.Polygon(scene.robot.points())
        inside = robot.contains(shapely.Point(0, 0))
        r_in = float(robot.exterior.distance(shapely.Point(0, 0))) if inside else 0.0
        polys = [shape_polygon(o) for o in scene.obstacles]
        if scene.grid is not None:
            polys += [shapely.box(*r) for r in grid_rectangles(scene.grid)]
        # the buffer's polygon lies inside the disc-grown obstacle: still a lower bound
        blocked = shapely.union_all([p.buffer(r_in, quad_segs=1) if r_in else p
                                     for p in polys])
        if shapely.get_num_coordinates(blocked) <= MAX_LOWER_BOUND_VERTICES:
            lo, hi = scene.workspace.min, scene.workspace.max
            low, _ = visibility_shortest_path(blocked, shapely.box(*lo, *hi),
                                              scene.start[:2], scene.goal[:2])
            lower = max(lower, low) if math.isfinite(low) else lower
    return Reference(length, kind, lower=lower)


def _exact_2d(scene: Scene, grid_optimum: float = math.nan) -> Reference:
    """The exact shortest path among the 2D C-space obstacles (visibility graph)."""
    lo, hi = scene.workspace.min, scene.workspace.max
    length, path = visibility_shortest_path(cspace_union(scene), shapely.box(*lo, *hi),
                                            scene.start, scene.goal)
    return Reference(length, "exact", path, grid_optimum=grid_optimum)


def _bounds_3d(scene: Scene) -> Reference:
    """The 3D upper bound (certified) and the straight-line lower bound."""
    from .collision import CollisionWorld
    from .reference3d import visibility_upper_bound

    lower = float(np.linalg.norm(np.subtract(scene.goal, scene.start)))
    length, path = visibility_upper_bound(scene)
    if not math.isfinite(length):  # the finite graph missed a way: no proof there is none
        return Reference(math.nan, "none", (), lower)
    if not CollisionWorld(scene).path_valid([np.asarray(p) for p in path]):
        return Reference(math.nan, "none", (), lower)  # never a bound that is no path
    return Reference(length, "visibility-3d", path, lower)
