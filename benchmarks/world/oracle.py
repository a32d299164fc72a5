"""A space-time oracle for scenes with moving obstacles: the robot's earliest arrival.

With full knowledge of every trajectory, the robot (speed limit ``speed``, waiting
allowed) searches over (cell, time step): the grid's cells are ``speed * step / 3``
apart and aligned so the start is a cell centre; each step the robot stays or moves by
one of the 28 cell offsets ``(dx, dy)`` with ``dx^2 + dy^2 <= 9`` (at most the speed limit;
(3, 0) is full speed along an axis, (2, 2) 94% of it along a diagonal).  A move is
allowed when

- the cells at both ends and the cells its segment passes (sampled every half cell) are
  free of the static obstacles (the cell centre outside the exact C-space obstacles, the
  union of the obstacles' Minkowski sums with the reflected robot);
- neither end nor the middle of the move lies in the region a moving obstacle sweeps
  during the step (its outline at the start, middle and end of the step, hulled), grown
  by the robot's circumradius plus half a cell diagonal.

The first step at which the goal's cell is reached, plus the straight move from that
cell's centre onto the goal, is the arrival time.  The search is conservative (growth by
the circumradius, a grid, 8 directions), so the time is an upper bound on the true
earliest arrival; the path found is then certified move by move with the exact swept
test against the obstacles' motion over each step (:meth:`CollisionWorld.segment_valid`
with times), so a scene with a certified oracle path is proven solvable.  A run's
``arrival_ratio`` is its arrival time over the oracle's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from .collision import CollisionWorld
from .reference import cspace_union
from .scene import Scene

_REACH = 3  # cells per step at full speed
_MOVES = [(0, 0)] + [(dx, dy) for dx in range(-_REACH, _REACH + 1)
                     for dy in range(-_REACH, _REACH + 1)
                     if 0 < dx * dx + dy * dy <= _REACH * _REACH]


@dataclass(frozen=True)
class Arrival:
    """The oracle's answer for one scene.

    time_s : earliest arrival found (``inf``: none within the horizon).
    certified : every move of ``path`` passed the exact swept test.
    path : (time, x, y) of every step, start to goal.
    resolution_m, step_s : the search grid and time step.
    """

    time_s: float
    certified: bool
    path: tuple
    resolution_m: float
    step_s: float

    @property
    def solvable(self) -> bool:
        return self.certified and math.isfinite(self.time_s)


_CACHE: dict[int, Arrival] = {}


def earliest_arrival(scene: Scene, speed: float = 1.0, step_s: float = 0.1,
                     horizon_s: float = 60.0) -> Arrival:
    """The space-time oracle of a 2D scene (see the module docstring), cached per scene."""
    key = hash((scene, speed, step_s, horizon_s))
    if key not in _CACHE:
        _CACHE[key] = _search(scene, speed, step_s, horizon_s)
    return _CACHE[key]


def _grid(scene: Scene, r: float):
    lo, hi = np.asarray(scene.workspace.min[:2]), np.asarray(scene.workspace.max[:2])
    start = np.asarray(scene.start[:2], dtype=float)
    first = start - np.floor((start - lo) / r) * r
    xs = np.arange(first[0], hi[0] + 1e-9, r)
    ys = np.arange(first[1], hi[1] + 1e-9, r)
    return xs, ys


def _static_moves(scene: Scene, xs, ys) -> np.ndarray:
    """ok[m, i, j]: move m from cell (i, j) keeps clear of the static obstacles."""
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    # the robot at a cell centre collides exactly where the centre meets the C-space
    # obstacles (boundary included: touching is a collision)
    free = ~shapely.intersects_xy(cspace_union(scene), gx, gy)
    ok = np.zeros((len(_MOVES),) + free.shape, dtype=bool)
    for m, (dx, dy) in enumerate(_MOVES):
        ok[m] = free.copy()
        n = 2 * max(abs(dx), abs(dy))
        for s in range(1, n + 1):  # the cells the move's segment passes, every half cell
            cx, cy = round(dx * s / n), round(dy * s / n)
            ok[m] &= _shift(free, -cx, -cy)
    return ok


def _shift(a: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """out[i, j] = a[i - dx, j - dy] (False outside)."""
    out = np.zeros_like(a)
    h, w = a.shape
    out[max(dx, 0):h + min(dx, 0), max(dy, 0):w + min(dy, 0)] = \
        a[max(-dx, 0):h + min(-dx, 0), max(-dy, 0):w + min(-dy, 0)]
    return out


def _blocked(scene: Scene, t: float, step: float, grow: float, xs, ys) -> np.ndarray:
    """Cells within ``grow`` of the region the moving obstacles sweep during the step."""
    blocked = np.zeros((len(xs), len(ys)), dtype=bool)
    for mo in scene.moving_obstacles:
        during = mo.present_during(t, t + step)
        if during is None:
            continue
        a, b = during
        pts = np.vstack([mo.points_at(a + f * (b - a))[:, :2] for f in (0.0, 0.5, 1.0)])
        region = shapely.MultiPoint(pts).convex_hull.buffer(grow, 16)
        x0, y0, x1, y1 = region.bounds
        i0, i1 = np.searchsorted(xs, [x0, x1])
        j0, j1 = np.searchsorted(ys, [y0, y1])
        if i0 >= i1 or j0 >= j1:
            continue
        gx, gy = np.meshgrid(xs[i0:i1], ys[j0:j1], indexing="ij")
        blocked[i0:i1, j0:j1] |= shapely.contains_xy(region, gx, gy)
    return blocked


def _search(scene: Scene, speed: float, step_s: float, horizon_s: float) -> Arrival:
    if scene.dim != 2:
        raise ValueError("the space-time oracle is for 2D scenes")
    r = speed * step_s / _REACH
    xs, ys = _grid(scene, r)
    world = CollisionWorld(scene)
    static_ok = _static_moves(scene, xs, ys)
    robot = np.asarray(scene.robot.points(), dtype=float)[:, :2]
    grow = float(np.linalg.norm(robot, axis=1).max()) + r * math.sqrt(2) / 2
    start = (int(round((scene.start[0] - xs[0]) / r)), int(round((scene.start[1] - ys[0]) / r)))
    goal = (int(np.argmin(np.abs(xs - scene.goal[0]))), int(np.argmin(np.abs(ys - scene.goal[1]))))
    reach = np.zeros((len(xs), len(ys)), dtype=bool)
    reach[start] = True
    came = []  # per step: the move that reached each cell (-1: not reached)
    for k in range(int(round(horizon_s / step_s))):
        if reach[goal]:
            return _certify(scene, world, xs, ys, came, goal, k, r, step_s, speed)
        blocked = _blocked(scene, k * step_s, step_s, grow, xs, ys)
        nxt = np.zeros_like(reach)
        move = np.full(reach.shape, -1, dtype=np.int8)
        for m, (dx, dy) in enumerate(_MOVES):
            ok = (reach & static_ok[m] & ~blocked & ~_shift(blocked, -dx, -dy)
                  & ~_shift(blocked, -(dx // 2), -(dy // 2)))
            arrive = _shift(ok, dx, dy) & ~nxt
            move[arrive] = m
            nxt |= arrive
        came.append(move)
        reach = nxt
        if not reach.any():
            break
    return Arrival(math.inf, False, (), r, step_s)


def _certify(scene, world, xs, ys, came, goal, k, r, step_s, speed) -> Arrival:
    cells = [goal]
    for move in reversed(came):
        i, j = cells[-1]
        dx, dy = _MOVES[int(move[i, j])]
        cells.append((i - dx, j - dy))
    cells.reverse()
    path = [(n * step_s, float(xs[i]), float(ys[j])) for n, (i, j) in enumerate(cells)]
    last = path[-1]
    tail = math.dist(last[1:], scene.goal[:2]) / speed
    path.append((last[0] + tail, float(scene.goal[0]), float(scene.goal[1])))
    path[0] = (0.0, float(scene.start[0]), float(scene.start[1]))
    certified = all(world.segment_valid(a[1:], b[1:], a[0], b[0]) if b[0] > a[0] else
                    world.is_valid(a[1:], a[0]) for a, b in zip(path, path[1:]))
    return Arrival(path[-1][0], certified, tuple(path), r, step_s)
