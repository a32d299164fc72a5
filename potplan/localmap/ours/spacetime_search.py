"""A space-time local search for the sub-goal local map: our extension, not in the paper.

The paper's local map (6.2.3) recomputes potentials and A* on a snapshot of the moving
obstacles; :mod:`potplan.localmap.ours.predict` replaces each obstacle by the whole region it may
sweep
over a horizon, which is safe while the prediction holds but blocks the way for longer
than needed (a crosser's whole lane is "occupied" for the horizon).  This module searches
over (cell, time step) instead, so the robot may pass behind a crosser or in front of it,
wait, or step aside, as the obstacles' predicted motion allows.

Per control cycle (:class:`SpaceTimeSearch.plan`), on the local window of the global grid:

1. **Predicted occupancy per step.**  Each observed obstacle, as its C-space region (a
   convex superset of its Minkowski sum with the reflected robot: the paper's growth
   6.2.2.2 and hull 6.2.2.3), is moved with its estimated velocity; step ``k`` (the
   interval ``[k tau, (k+1) tau]``) marks every cell whose centre lies within
   ``G + m_k`` of the hull swept during that interval.  ``G = h sqrt(2)`` covers a
   cell's whole box and the robot's offset from its cell's centre; ``m_k`` grows with
   the prediction error the obstacle's observed acceleration allows
   (``a (k+1)^2 tau^2 / 2``, plus ``unknown_speed * (k+1) tau`` for an obstacle seen
   for the first time, whose velocity is not known yet), capped at ``max_margin``.
   The obstacle's region is the 16-gon of its support function along 16 directions
   (:func:`cspace_support`), which contains the hull and lies within
   ``tan(pi/16) / 2`` (10%) of the hull's diameter of it (2% of the radius for a disc).
2. **Forward reachability.**  From the robot's cell, each step the robot stays or moves
   by an offset of at most its speed times ``tau``; a move is allowed when its end
   cells and every cell its segment touches are free of the static obstacles (the
   scan-line fill of the grown static map, 6.2.2.4) and of step ``k``'s occupancy.
3. **Choice.**  Among the cells reachable at the last step that any cell is reachable
   (the horizon when the robot can stay safe that long; after a whole horizon, those
   predicted free to stand on for another horizon if there are any: a safe harbour, so
   that the robot does not end its plan in an obstacle's way), the one of lowest cost-to-go:
   the window's wavefront potential to the current sub-goal (6.2.2.1), computed over the
   static map and the obstacles that stand still.  Then the path is traced back and its
   first move is driven (receding horizon: the search is repeated every cycle).

The search is conservative for obstacles that move as predicted; the execution loop
certifies what is driven exactly, so a wrong prediction shows as a collision.  2D only.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np

from ...globalmap.grid import _touched_cells

__all__ = ["MovingHull", "SpaceTimeSearch", "cspace_support"]


#: outward normals of the polygons the search rasterises: 16 directions
NORMALS = np.stack([np.cos(np.arange(16) * np.pi / 8), np.sin(np.arange(16) * np.pi / 8)], 1)


@dataclass(frozen=True)
class MovingHull:
    """An observed obstacle for the search: C-space region, velocity, prediction error.

    support : (16,) offsets ``b`` of the C-space region ``{x : NORMALS . x <= b}`` now:
        the 16-gon circumscribing the obstacle grown by the reflected robot.
    velocity : (2,) estimated velocity (m/s).
    accel : bound on the acceleration used to grow the prediction (m/s^2).
    unknown_speed : growth rate (m/s) for an obstacle whose velocity is not yet known.
    """

    support: np.ndarray
    velocity: np.ndarray
    accel: float = 0.0
    unknown_speed: float = 0.0


def cspace_support(polygon, robot) -> np.ndarray:
    """Support offsets along :data:`NORMALS` of ``polygon`` grown by the reflected
    ``robot`` (6.2.2.2): ``h(n) = max(o . n) - min(r . n)``.  The 16 halfspaces bound
    the convex hull of the grown obstacle (6.2.2.3) from outside: two adjacent support
    lines meet at most ``|pq| tan(pi/16) / 2`` off the hull's edge ``pq`` (10% of the
    diameter; for a disc 2% of the radius)."""
    o = np.asarray(polygon, dtype=float)[:, :2] @ NORMALS.T
    r = np.asarray(robot, dtype=float)[:, :2] @ NORMALS.T
    return o.max(axis=0) - r.min(axis=0)


@numba.njit(cache=True)
def _mark_steps(occ, x0, y0, h, normals, offsets, box, shift, grow, si, sj, reach, cap):
    """Mark in ``occ[k]`` the cells whose centre is within ``grow[k]`` of the region
    (halfspaces ``normals``/``offsets``, box ``box``) shifted by ``k * shift``; only
    cells the robot could touch by then: within ``min(k + 1, cap) * reach`` cells of
    its cell (si, sj)."""
    steps, nx, ny = occ.shape
    for k in range(steps):
        sx, sy, g = shift[0] * k, shift[1] * k, grow[k]
        near = min(k + 1, cap) * reach
        i0 = max(si - near, 0, int(math.ceil((box[0] + sx - g - x0) / h - 0.5)))
        i1 = min(si + near, nx - 1, int(math.floor((box[2] + sx + g - x0) / h - 0.5)))
        j0 = max(sj - near, 0, int(math.ceil((box[1] + sy - g - y0) / h - 0.5)))
        j1 = min(sj + near, ny - 1, int(math.floor((box[3] + sy + g - y0) / h - 0.5)))
        for i in range(i0, i1 + 1):
            px = x0 + (i + 0.5) * h
            for j in range(j0, j1 + 1):
                py = y0 + (j + 0.5) * h
                inside = True
                for f in range(normals.shape[0]):
                    lim = offsets[f] + normals[f, 0] * sx + normals[f, 1] * sy + g
                    if normals[f, 0] * px + normals[f, 1] * py > lim:
                        inside = False
                        break
                if inside:
                    occ[k, i, j] = True


@numba.njit(cache=True)
def _allowed(free, occ, k, i, j, m, moves, tstart, tcells):
    """Move ``m`` from cell (i, j) during step ``k``: its end and every cell its
    segment touches free of the static map and of step k's occupancy, and (after the
    first step) the cell it leaves too."""
    nx, ny = free.shape
    a, b = i + moves[m, 0], j + moves[m, 1]
    if a < 0 or b < 0 or a >= nx or b >= ny or not free[a, b] or occ[k, a, b]:
        return False
    if k > 0 and occ[k, i, j]:
        return False
    for t in range(tstart[m], tstart[m + 1]):
        c, d = i + tcells[t, 0], j + tcells[t, 1]
        if c < 0 or d < 0 or c >= nx or d >= ny or not free[c, d] or occ[k, c, d]:
            return False
    return True


def _reach(free, occ, si, sj, moves, tstart, tcells):
    """reach[k, i, j]: the robot can be at cell (i, j) at step k; and the last step
    with any reachable cell.  Whole-array operations per step and move: a move is
    allowed from the cells where its end and every touched cell are clear."""
    steps, nx, ny = occ.shape
    r = int(np.abs(moves).max()) if len(moves) else 0
    reach = np.zeros((steps + 1, nx, ny), dtype=bool)
    reach[0, si, sj] = True
    clear = np.zeros((nx + 2 * r, ny + 2 * r), dtype=bool)
    nxt = np.zeros_like(clear)
    last = 0
    for k in range(steps):
        clear[r:r + nx, r:r + ny] = free & ~occ[k]
        src = reach[k] if k == 0 else reach[k] & ~occ[k]
        i0, i1 = max(0, si - k * r), min(nx, si + k * r + 1)  # where src can be
        j0, j1 = max(0, sj - k * r), min(ny, sj + k * r + 1)
        src = src[i0:i1, j0:j1]
        if not src.any():
            break
        nxt[:] = False
        for m in range(len(moves)):
            ok = src.copy()
            for c in [moves[m]] + [tcells[t] for t in range(tstart[m], tstart[m + 1])]:
                ok &= clear[r + i0 + c[0]:r + i1 + c[0], r + j0 + c[1]:r + j1 + c[1]]
            dx, dy = moves[m]
            nxt[r + i0 + dx:r + i1 + dx, r + j0 + dy:r + j1 + dy] |= ok
        reach[k + 1] = nxt[r:r + nx, r:r + ny]
        if not reach[k + 1].any():
            break
        last = k + 1
    return reach, last


@numba.njit(cache=True)
def _trace(reach, free, occ, ei, ej, last, moves, tstart, tcells):
    """Cells from step 0 to ``last`` ending at (ei, ej); moves tried in order (stay
    first, so that waiting happens late and moving early)."""
    path = np.empty((last + 1, 2), dtype=np.int64)
    path[last, 0], path[last, 1] = ei, ej
    i, j = ei, ej
    for k in range(last - 1, -1, -1):
        for m in range(moves.shape[0]):
            pi, pj = i - moves[m, 0], j - moves[m, 1]
            if pi < 0 or pj < 0 or pi >= free.shape[0] or pj >= free.shape[1]:
                continue
            if reach[k, pi, pj] and _allowed(free, occ, k, pi, pj, m, moves, tstart, tcells):
                i, j = pi, pj
                break
        path[k, 0], path[k, 1] = i, j
    return path


@functools.lru_cache(maxsize=8)
def step_moves(reach_cells: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Offsets of at most ``reach_cells`` (stay first) and the CSR list of the cells
    each one's segment touches."""
    r = int(reach_cells)
    moves = [(0, 0)] + sorted(((dx, dy) for dx in range(-r, r + 1) for dy in range(-r, r + 1)
                               if 0 < dx * dx + dy * dy <= r * r),
                              key=lambda v: (-(v[0] ** 2 + v[1] ** 2), v))
    starts, cells = [0], []
    for v in moves:
        cells.extend(_touched_cells(v) if v != (0, 0) else [])
        starts.append(len(cells))
    tc = np.array(cells, dtype=np.int64).reshape(-1, 2)
    return np.array(moves, dtype=np.int64), np.array(starts, dtype=np.int64), tc


@dataclass(frozen=True)
class SpaceTimePlan:
    """cells : (K+1, 2) window cells from now to the last safe step.  safe_steps : K.
    waypoint : where to drive this cycle (a cell centre, or the robot's own position)."""

    cells: np.ndarray
    safe_steps: int
    waypoint: tuple
    points: list


class SpaceTimeSearch:
    """The per-cycle search of the module docstring over one window.

    Parameters
    ----------
    lo : lower corner of the window (aligned with the global grid); h : cell side.
    free : (nx, ny) bool, the cells free of the static obstacles.
    position : the robot's position (its cell is where the search starts).
    steps : horizon in steps; tau : step duration (s); reach_cells : cells per step.
    max_margin : cap (m) on the growth for prediction error ``m_k``.
    stand_steps : steps after the horizon during which a preferred end cell must stay
        free (a "safe harbour"; default: the horizon again).
    robot_margin : extra growth (m) of every obstacle at every step, not capped: the
        robot's own stopping distance when its acceleration is limited (the plan's moves
        assume it stops and turns at once; :class:`SpaceTimeLocalMap` passes it).
    """

    def __init__(self, lo, h: float, free: np.ndarray, position, steps: int, tau: float,
                 reach_cells: int, max_margin: float = 0.5, stand_steps: int | None = None,
                 robot_margin: float = 0.0):
        self.max_margin = float(max_margin)
        self.robot_margin = float(robot_margin)
        self.reach_cells = int(reach_cells)
        self.stand_steps = int(steps if stand_steps is None else stand_steps)
        self.lo, self.h, self.free = (float(lo[0]), float(lo[1])), float(h), free
        self.steps, self.tau = int(steps), float(tau)
        self.moves, self.tstart, self.tcells = step_moves(reach_cells)
        self.start = self.cell_of(position)
        self._hulls: list[MovingHull] = []
        self.occ = np.zeros((self.steps + self.stand_steps,) + free.shape, dtype=np.bool_)

    def mark(self, hulls) -> None:
        """Mark the predicted occupancy of exactly these obstacles (clearing any earlier)."""
        self.occ[:] = False
        self._hulls = []
        for ob in hulls:
            self.add(ob)

    def add(self, ob: MovingHull) -> None:
        """Mark the obstacle's predicted occupancy of every step (step 1 above)."""
        self._hulls.append(ob)
        shift = np.asarray(ob.velocity, dtype=float) * self.tau
        offsets = ob.support + np.maximum(0.0, NORMALS @ shift)  # swept over one step
        box = np.array([-offsets[8], -offsets[12], offsets[0], offsets[4]])  # -x, -y, x, y
        t_end = (np.arange(len(self.occ)) + 1) * self.tau
        error = np.minimum(0.5 * ob.accel * t_end ** 2 + ob.unknown_speed * t_end,
                           self.max_margin)
        grow = self.h * math.sqrt(2) + error + self.robot_margin
        _mark_steps(self.occ, self.lo[0], self.lo[1], self.h, NORMALS, offsets, box,
                    shift, grow, self.start[0], self.start[1], self.reach_cells, self.steps)

    def clearance(self, k: int) -> np.ndarray:
        """Per cell, the support-function distance (``max_f n_f . x - b_f``, negative
        inside) to the nearest obstacle's region as predicted (constant velocity) at
        step ``k``."""
        xs = self.lo[0] + (np.arange(self.free.shape[0]) + 0.5) * self.h
        ys = self.lo[1] + (np.arange(self.free.shape[1]) + 0.5) * self.h
        proj_x, proj_y = NORMALS[:, 0], NORMALS[:, 1]
        out = np.full(self.free.shape, np.inf)
        for ob in self._hulls:
            b = ob.support + NORMALS @ (np.asarray(ob.velocity) * self.tau * k)
            d = (xs[:, None, None] * proj_x + ys[None, :, None] * proj_y - b).max(axis=2)
            np.minimum(out, d, out=out)
        return out

    def flee(self, position, cost: np.ndarray) -> tuple:
        """The move for when no step is predicted safe: of the moves the static map
        allows from the robot's cell, the one whose end is farthest outside every
        obstacle's region predicted one step ahead (:meth:`clearance`), the cheaper one
        on ties; the position if none."""
        si, sj = self.start
        nx, ny = self.free.shape
        clear = self.clearance(1)
        best, choice = None, tuple(float(x) for x in position)
        for (dx, dy) in self.moves:
            i, j = si + dx, sj + dy
            if not (0 <= i < nx and 0 <= j < ny and self.free[i, j]):
                continue
            key = (round(float(clear[i, j]), 6), -float(cost[i, j]))
            if best is None or key > best:
                best = key
                choice = self.center((i, j)) if (dx, dy) != (0, 0) else choice
        return tuple(float(x) for x in choice)

    def cell_of(self, q) -> tuple[int, int]:
        nx, ny = self.free.shape
        i = min(nx - 1, max(0, int(math.floor((q[0] - self.lo[0]) / self.h))))
        j = min(ny - 1, max(0, int(math.floor((q[1] - self.lo[1]) / self.h))))
        return i, j

    def center(self, cell) -> tuple[float, float]:
        return (self.lo[0] + (cell[0] + 0.5) * self.h, self.lo[1] + (cell[1] + 0.5) * self.h)

    def plan(self, position, cost: np.ndarray) -> SpaceTimePlan:
        """Steps 2 and 3: reachability, the cheapest end cell (preferring, after a
        whole horizon, cells predicted free to stand on for ``stand_steps`` more), the
        path to it."""
        si, sj = self.start
        occ = self.occ[:self.steps]
        reach, last = _reach(self.free, occ, si, sj, self.moves, self.tstart, self.tcells)
        ends = reach[last]
        if last == self.steps and self.stand_steps:
            harbour = ends & ~self.occ[self.steps:].any(axis=0)
            ends = harbour if harbour.any() else ends
        if last == self.steps or not self._hulls:
            end = np.where(ends, cost, np.inf)
        else:  # doomed within the horizon as predicted: end as far from them as can be
            end = np.where(ends, -self.clearance(last + 1) + 1e-6 * cost, np.inf)
        ei, ej = np.unravel_index(int(np.argmin(end)), end.shape)
        cells = _trace(reach, self.free, occ, ei, ej, last, self.moves, self.tstart,
                       self.tcells)
        points = [self.center(c) for c in cells]
        if last == 0 or tuple(cells[1]) == (si, sj):
            waypoint = tuple(float(x) for x in position)
        else:
            waypoint = points[1]
        return SpaceTimePlan(cells, last, waypoint, points)
