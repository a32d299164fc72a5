"""The global plan DWA follows, as navigation stacks give their local planner one: a
shortest path on an occupancy grid of the static map (ROS's ``navfn``/Nav2's NavFn
planner: Dijkstra over the costmap's free cells; Marder-Eppstein, Berger, Foote, Gerkey &
Konolige, "The Office Marathon", ICRA 2010, Sec. IV), and the point of it the local
planner steers for (DWB's path-following critics, Nav2: the local goal a look-ahead
distance along the plan from the point of it nearest the robot).

A cell is free when its centre lies outside the static obstacles grown by the robot's
radius (the costmap's lethal inflation; GEOS's buffer, its arcs as 16-segment chords per
quarter circle, so within 0.2% of the radius inside the exact offset: the plan only
guides, DWA's clearance term is exact) and inside the workspace; 8-connected moves of
cost 1 and sqrt(2) between free cells, a diagonal only when both cells it cuts are free;
the robot's start and goal are joined to their nearest free cell.  Baseline code: shares
nothing with potplan or the judge.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

#: the costmap's finest resolution (m): Nav2's default costmap resolution is 0.05 m;
#: 0.1 m keeps the plan of a 20 m room within a few ms
CELL_M = 0.1
#: cells along the workspace's longer side at most (a MovingAI map of 500 m gets 1.25 m
#: cells, not 25 million of 0.1 m)
MAX_CELLS = 400
#: the look-ahead of the local goal along the plan (m): DWB's
#: ``forward_point_distance`` default (0.325 m) is for a scoring point ahead of the robot;
#: the local goal of the path-align critics is taken farther along, here 1 m
LOOKAHEAD_M = 1.0


def grid_plan(static, radius: float, lo, hi, start, goal, cell: float | None = None):
    """The static map's shortest 8-connected grid path from ``start`` to ``goal`` as an
    (n, 2) array (start and goal included), or None when the goal is not reachable on the
    grid.  ``static`` : a shapely geometry of the obstacles (or None); ``cell`` : the
    grid's side (default :data:`CELL_M`, coarser for workspaces over
    :data:`MAX_CELLS` of it)."""
    lo, hi = np.asarray(lo, float)[:2], np.asarray(hi, float)[:2]
    cell = cell or max(CELL_M, float((hi - lo).max()) / MAX_CELLS)
    shape = np.maximum(1, np.floor((hi - lo) / cell).astype(int))
    xs = lo[0] + (np.arange(shape[0]) + 0.5) * cell
    ys = lo[1] + (np.arange(shape[1]) + 0.5) * cell
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    free = np.ones(shape, dtype=bool)
    if static is not None and not static.is_empty:
        grown = static.buffer(radius, quad_segs=16)  # the C-space obstacles, disc robot
        shapely.prepare(grown)
        free = ~shapely.contains_xy(grown, gx.ravel(), gy.ravel()).reshape(shape)
    if not free.any():
        return None
    s, g = (_nearest_free(free, gx, gy, p) for p in (start, goal))
    graph = _graph(free)
    dist, pred = dijkstra(graph, indices=s, return_predecessors=True)
    if not math.isfinite(dist[g]):
        return None
    chain = [g]
    while chain[-1] != s:
        chain.append(int(pred[chain[-1]]))
    idx = np.array(chain[::-1])
    pts = np.stack([gx.ravel()[idx], gy.ravel()[idx]], axis=1)
    return np.vstack([np.asarray(start, float)[:2], pts, np.asarray(goal, float)[:2]])


def local_goal(plan: np.ndarray, q, lookahead: float = LOOKAHEAD_M, at=None) -> np.ndarray:
    """The point ``lookahead`` along ``plan`` from the point of it nearest ``q`` (``at``:
    that point as :func:`nearest_on` gives it, if known)."""
    k, p = at if at is not None else nearest_on(plan, q)
    left = lookahead
    for j in range(k, len(plan) - 1):
        d = float(np.linalg.norm(plan[j + 1] - p))
        if d >= left:
            return p + (plan[j + 1] - p) * (left / max(d, 1e-18))
        left -= d
        p = plan[j + 1]
    return plan[-1].copy()


def remaining(plan: np.ndarray, q, at=None) -> float:
    """The plan's length from the point of it nearest ``q`` to its end."""
    k, foot = at if at is not None else nearest_on(plan, q)
    seg = np.linalg.norm(np.diff(plan, axis=0), axis=1)
    return float(np.linalg.norm(plan[k + 1] - foot) + seg[k + 1:].sum())


def nearest_on(plan: np.ndarray, q) -> tuple[int, np.ndarray]:
    """(segment index, foot point) of the point of ``plan`` nearest ``q``."""
    q = np.asarray(q, float)[:2]
    seg = np.diff(plan, axis=0)
    n2 = np.maximum((seg * seg).sum(axis=1), 1e-18)
    f = np.clip(((q - plan[:-1]) * seg).sum(axis=1) / n2, 0.0, 1.0)
    foot = plan[:-1] + f[:, None] * seg
    k = int(np.argmin(np.linalg.norm(foot - q, axis=1)))
    return k, foot[k]


def distance_to_plan(plan: np.ndarray, pts: np.ndarray, at=None,
                     reach: float = 3.0) -> np.ndarray:
    """Distance of each point of ``pts`` (..., 2) to the polyline ``plan`` (with ``at``,
    the point of the plan nearest the robot as :func:`nearest_on` gives it: to the part
    of the plan within ``reach`` along it of that point, where a local planner's
    trajectories end)."""
    if at is not None and len(plan) > 2:
        k = at[0]
        seg = np.linalg.norm(np.diff(plan, axis=0), axis=1)
        ahead = np.cumsum(seg[k:])
        back = np.cumsum(seg[:k][::-1])
        plan = plan[k - int(np.searchsorted(back, reach)):
                    k + int(np.searchsorted(ahead, reach)) + 2]
    flat = pts.reshape(-1, 2)
    line = shapely.LineString(plan) if len(plan) > 1 else shapely.Point(plan[0])
    return shapely.distance(line, shapely.points(flat)).reshape(pts.shape[:-1])


def _nearest_free(free, gx, gy, p) -> int:
    idx = np.flatnonzero(free.ravel())
    d = (gx.ravel()[idx] - p[0]) ** 2 + (gy.ravel()[idx] - p[1]) ** 2
    return int(idx[np.argmin(d)])


def _graph(free: np.ndarray):
    """The 8-connected graph of the free cells (no corner cutting)."""
    nx, ny = free.shape
    ids = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, cost = [], [], []
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        i0, i1 = max(0, -dx), nx - max(0, dx)
        j0, j1 = max(0, -dy), ny - max(0, dy)
        ok = free[i0:i1, j0:j1] & free[i0 + dx:i1 + dx, j0 + dy:j1 + dy]
        if dx and dy:
            ok &= _corner_free(free, dx, dy)
        src = ids[i0:i1, j0:j1][ok]
        dst = src + dx * ny + dy
        rows += [src, dst]
        cols += [dst, src]
        cost += [np.full(src.size, math.sqrt(2.0) if dx and dy else 1.0)] * 2
    r, c, w = (np.concatenate(x) for x in (rows, cols, cost))
    return coo_matrix((w, (r, c)), shape=(nx * ny, nx * ny)).tocsr()


def _corner_free(free: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """For the diagonal move (i, j) -> (i + dx, j + dy) from every cell that has one:
    are (i + dx, j) and (i, j + dy) free?"""
    nx, ny = free.shape
    i0, i1 = max(0, -dx), nx - max(0, dx)
    j0, j1 = max(0, -dy), ny - max(0, dy)
    side_x = free[i0 + dx:i1 + dx, j0:j1]
    side_y = free[i0:i1, j0 + dy:j1 + dy]
    return side_x & side_y
