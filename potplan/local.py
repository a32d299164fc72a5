"""The local map for moving obstacles (paper 6.2.3): sub-goals and windowed replanning.

The paper: the robot first computes the potentials of the global map and the path to
the goal, "but divides the whole path into smaller number (which depends on the area in
which path is to be planned) of parts and thereby converts the whole path into a series
of sub-goals".  On the way, the potentials are recomputed "considering the current node
as initial node and the next sub goal as the new goal node", so a node newly occupied
by a moving obstacle is dropped and the path to that sub-goal is redefined; "if a sub
goal is now unreachable due to movement of obstacles, then a new sub-goal is defined
between the previous and the next sub-goal in such a way that there is no obstacle at
that point"; and "if a change occurs in the global map then again A* is applied to find
the most optimal path between two sub-goals".

:class:`LocalMap` does exactly that, as an API an execution loop calls every control
cycle: ``step(position, sensed_obstacles, t) -> Motion``.  The local potentials are
computed on a window grid spanning the current position and the current sub-goal (plus
a margin), with the static obstacles and the obstacles as currently sensed, all grown
by the robot's shape.  The local path is kept while the sensed obstacles leave it free
and recomputed when they block it.  Each call's compute time is measured.

Sub-goal count: ``ceil(path length / spacing)``, the spacing defaulting to a fifth of
the square root of the workspace area (the paper ties the count to the area but gives no
formula; this is our choice, a parameter).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .config import LocalSearch, PotentialAStarConfig
from .findpath import find_path
from .geometry import path_length
from .grid import GridSpec, neighbourhood
from .local_spacetime import SpaceTimeSteps
from .motion import Motion
from .pipeline import (
    GeometryChecker,
    PlanningGeometry,
    PotentialField,
    default_resolution,
    fill_obstacles,
    modify_obstacles,
    obstacle_regions,
)
from .predict import MotionPredictor
from .problem import Observation

__all__ = ["LocalMap", "Motion", "split_into_subgoals"]


def point_along(points, s: float) -> tuple:
    """The point at arc length ``s`` along a polyline."""
    p = np.asarray(points, dtype=float)
    for a, b in zip(p, p[1:]):
        seg = float(np.linalg.norm(b - a))
        if s <= seg:
            return tuple(a + (b - a) * (s / seg if seg > 0 else 0.0))
        s -= seg
    return tuple(p[-1])


def split_into_subgoals(points, spacing: float) -> list[tuple]:
    """Sub-goals evenly spaced (at most ``spacing`` apart) along the global path; the
    last one is the goal (paper 6.2.3)."""
    total = path_length(points)
    count = max(1, math.ceil(total / spacing - 1e-9))
    inner = [point_along(points, total * k / count) for k in range(1, count)]
    return inner + [tuple(float(x) for x in points[-1])]


class LocalMap(SpaceTimeSteps):
    """Sub-goal local map of Gupta & Jaiswal (2013, Section 6.2.3).

    Parameters
    ----------
    geometry : PlanningGeometry
        The static (global) map: obstacles, robot, workspace.
    config : PotentialAStarConfig
        Resolution, directions, hull and mode used for the global and the local plans;
        ``subgoal_spacing`` sets the sub-goal spacing.
    window_margin : float
        Extra room around the current position and sub-goal in the local window.
    arrive_tol : float
        Distance at which a sub-goal counts as reached.

    Examples
    --------
    >>> import numpy as np
    >>> robot = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    >>> lm = LocalMap(PlanningGeometry((), robot, (0.0, 0.0), (10.0, 10.0)))
    >>> lm.plan_global((1.0, 1.0), (9.0, 1.0))
    True
    >>> m = lm.step((1.0, 1.0), [], 0.0)
    >>> m.status, len(lm.subgoals) >= 2
    ('move', True)
    """

    def __init__(self, geometry: PlanningGeometry, config: PotentialAStarConfig | None = None,
                 window_margin: float = 1.0, arrive_tol: float | None = None,
                 speed_mps: float = 1.0, period_s: float = 0.1):
        geometry = geometry.as_polygons()  # the window fills take polygons only
        self.geometry = geometry
        self.speed_mps, self.period_s = float(speed_mps), float(period_s)
        self.config = config if config is not None else PotentialAStarConfig()
        self.dim = geometry.dim
        self.directions = self.config.directions_for(self.dim)
        lo, hi = np.asarray(geometry.lo, float), np.asarray(geometry.hi, float)
        self.resolution = self.config.resolution or default_resolution(lo, hi,
                                                                        geometry.cell_hint)
        self.window_margin = window_margin
        self.arrive_tol = arrive_tol if arrive_tol is not None else 1.01 * self.resolution
        self.spacing = self.config.subgoal_spacing or math.sqrt(float(np.prod(hi - lo))) / 5
        grown = modify_obstacles(geometry)
        self._static_regions = obstacle_regions(grown, self.config.hull)
        self._static_pieces = [p for ps in grown for p in ps]
        self._static_boxes = [(r.min(axis=0), r.max(axis=0)) for r in self._static_regions]
        self.global_path: list = []
        self.subgoals: list[tuple] = []
        self.index = 0
        self.local_path: list = []
        self.replans = 0
        self.global_reason = ""
        self.cycles = 0
        self.compute_s: list[float] = []
        horizon = self.config.prediction_horizon_s
        self.predictor = MotionPredictor(horizon) if horizon > 0 else None
        self.spacetime = (self.predictor is not None and self.dim == 2 and
                          self.config.local_search is LocalSearch.SPACETIME)
        self._static_checker = GeometryChecker(self._static_pieces, geometry.lo, geometry.hi)
        self._last_plan: list = []

    # -- global plan, then sub-goals -------------------------------------------------------
    def plan_global(self, start, goal) -> bool:
        """A* over the static map; split the path into sub-goals.  False if no path."""
        geo = self.geometry
        nb = neighbourhood(self.directions, self.dim)
        spec = GridSpec.covering(geo.lo, geo.hi, self.resolution, nb.radius)
        field_ = PotentialField(spec, self.directions, fill_obstacles(spec, self._static_regions),
                                self.config.potentials)
        result = find_path(field_, start, goal, self._static_checker, mode=self.config.mode,
                           max_repairs=self.config.max_repairs)
        self.start, self.goal = tuple(start), tuple(goal)
        if not result.solved:
            self.global_path, self.subgoals = [], []
            self.global_reason = result.reason
            return False
        self.global_path = result.path
        self.subgoals = split_into_subgoals(result.path, self.spacing)
        self.index = 0
        self.local_path = []
        return True

    # -- one control cycle -------------------------------------------------------------------
    def step(self, position, sensed_obstacles, t: float = 0.0) -> Motion:
        """Next motion from ``position`` given the obstacles observed now at time ``t``.

        ``sensed_obstacles`` are point sets, or :class:`potplan.problem.Observation`.
        With ``config.prediction_horizon_s == 0`` the local map plans on the current
        snapshot, as the paper does.  Otherwise (our extension, :mod:`potplan.predict`)
        each observed obstacle is replaced by the region it may sweep over the horizon;
        when the robot stands inside such a region it steps out of it (toward the
        sub-goal where it can) instead of waiting there.
        """
        t0 = time.perf_counter()
        self.cycles += 1
        position = tuple(float(x) for x in position)
        observed = [o if isinstance(o, Observation) else Observation(k, np.asarray(o, float))
                    for k, o in enumerate(sensed_obstacles)]
        now = [np.asarray(o.polygon, float) for o in observed]
        if self.predictor is None:
            motion = self._step(position, now)
        elif self.spacetime:
            motion = self._step_spacetime(position, observed, t)
        else:
            predicted = self.predictor.regions(observed, t)
            motion = self._escape(position, predicted, now) or self._step(position, predicted)
        motion.compute_s = time.perf_counter() - t0
        self.compute_s.append(motion.compute_s)
        return motion

    def _escape(self, position, predicted, now) -> Motion | None:
        """A step out of the predicted regions when the robot stands inside one: the free
        candidate nearest the sub-goal among 16 directions at 1, 2 and 4 robot radii,
        reached by a segment that is free of the obstacles as they are now."""
        if not predicted or not self.subgoals:
            return None
        safe = self._checker(predicted)
        if safe.state_free(position):
            return None
        current = self._checker(now)
        radius = max(self.resolution, float(np.abs(self.geometry.robot).max()))
        target = self.subgoals[min(self.index, len(self.subgoals) - 1)]
        best = None
        for r in (radius, 2 * radius, 4 * radius):
            for a in np.linspace(0.0, 2 * math.pi, 16, endpoint=False):
                c = tuple(position[k] + r * (math.cos(a) if k == 0 else math.sin(a))
                          if k < 2 else position[k] for k in range(self.dim))
                if safe.state_free(c) and current.segment_free(position, c):
                    d = math.dist(c, target)
                    if best is None or d < best[0]:
                        best = (d, c)
            if best is not None:
                break
        if best is None:
            return None
        self.local_path = [best[1]]
        return Motion(best[1], "move", target, self.index, replanned=True,
                      local_path=[best[1]], reason="stepping out of a predicted obstacle")

    def _step(self, position, sensed) -> Motion:
        if not self.subgoals:
            if not self.global_path and not getattr(self, "goal", None):
                return Motion(position, "failed", reason="plan_global was not called")
            return Motion(position, "failed", reason=self.global_reason or "no path")
        if math.dist(position, self.goal) <= 1e-9:
            return Motion(position, "arrived", self.goal, len(self.subgoals) - 1)
        while self.index < len(self.subgoals) - 1 and \
                math.dist(position, self.subgoals[self.index]) <= self.arrive_tol:
            self.index += 1
            self.local_path = []
        checker = self._checker(sensed)
        replanned = False
        if not self._local_path_free(position, checker):
            subgoal_index = self._free_subgoal(checker)
            if subgoal_index is None:
                return Motion(position, "wait", self.subgoals[self.index], self.index,
                              reason="every candidate sub-goal is occupied")
            path = self._plan_window(position, self.subgoals[subgoal_index], sensed, checker)
            self.replans += 1
            replanned = True
            if path is None:
                self.local_path = []
                return Motion(position, "wait", self.subgoals[subgoal_index], subgoal_index,
                              replanned=True, reason="no free local path to the sub-goal now")
            self.local_path = path[1:] or [path[-1]]  # waypoints ahead (drop the position)
        waypoint = self._next_waypoint(position)
        return Motion(waypoint, "move", self.subgoals[self.index], self.index,
                      replanned=replanned, local_path=list(self.local_path))

    def _checker(self, sensed) -> GeometryChecker:
        if not sensed:
            return self._static_checker
        geo = self.geometry
        moved = PlanningGeometry(tuple(sensed), geo.robot, geo.lo, geo.hi)
        pieces = list(self._static_pieces) + [p for ps in modify_obstacles(moved) for p in ps]
        return GeometryChecker(pieces, geo.lo, geo.hi)

    def _local_path_free(self, position, checker) -> bool:
        """The kept local path (waypoints ahead of the robot) is still free."""
        if not self.local_path:
            return False
        pts = [position] + list(self.local_path)
        return all(checker.segment_free(a, b) for a, b in zip(pts, pts[1:]))

    def _free_subgoal(self, checker) -> int | None:
        """The current sub-goal, or a free substitute between the previous and next."""
        i = self.index
        target = self.subgoals[i]
        if checker.state_free(target):
            return i
        prev = self.subgoals[i - 1] if i > 0 else self.start
        nxt = self.subgoals[i + 1] if i + 1 < len(self.subgoals) else None
        if nxt is None:
            return None  # the goal itself is occupied: wait for it to clear
        # candidates along the global path between prev and next, nearest to target first
        s_prev, s_next = self._arc(prev), self._arc(nxt)
        cands = [point_along(self.global_path, s) for s in
                 np.linspace(s_prev, s_next, 41)[1:-1]]
        cands.sort(key=lambda q: math.dist(q, target))
        for q in cands:
            if checker.state_free(q):
                self.subgoals[i] = q
                return i
        return None

    def _arc(self, q) -> float:
        """Arc length along the global path of its point nearest to ``q``."""
        p = np.asarray(self.global_path, dtype=float)
        best, best_s, acc = math.inf, 0.0, 0.0
        for a, b in zip(p, p[1:]):
            d = b - a
            seg = float(np.linalg.norm(d))
            u = 0.0 if seg == 0 else float(np.clip((np.asarray(q) - a) @ d / seg**2, 0, 1))
            dist = float(np.linalg.norm(a + u * d - q))
            if dist < best:
                best, best_s = dist, acc + u * seg
            acc += seg
        return best_s

    def _plan_window(self, position, subgoal, sensed, checker):
        """Potentials and A* on a window from the position to the sub-goal (6.2.3)."""
        geo = self.geometry
        lo = np.maximum(np.minimum(position, subgoal) - self.window_margin, geo.lo)
        hi = np.minimum(np.maximum(position, subgoal) + self.window_margin, geo.hi)
        spec, template = self._window_fill(lo, hi, sensed)
        field_ = PotentialField(spec, self.directions, template, self.config.potentials)
        h = self.resolution
        window_checker = _Windowed(checker, spec.lo,
                                   np.asarray(spec.lo) + np.asarray(spec.shape) * h)
        result = find_path(field_, position, subgoal, window_checker, mode=self.config.mode,
                           max_repairs=self.config.max_repairs)
        return result.path if result.solved else None

    def _window_fill(self, lo, hi, extra):
        """The window ``[lo, hi]`` aligned with the global grid (so cells coincide), and
        its scan-line fill (6.2.2.4) of the static regions it overlaps plus ``extra``
        obstacles grown and hulled (6.2.2.2-6.2.2.3)."""
        geo, h = self.geometry, self.resolution
        lo = np.asarray(geo.lo) + np.floor((np.asarray(lo) - np.asarray(geo.lo)) / h) * h
        nb = neighbourhood(self.directions, self.dim)
        spec = GridSpec.covering(tuple(lo), tuple(hi), h, nb.radius)
        regions = [r for r, (a, b) in zip(self._static_regions, self._static_boxes)
                   if np.all(b >= lo) and np.all(a <= hi)]
        if extra:
            moved = PlanningGeometry(tuple(extra), geo.robot, geo.lo, geo.hi)
            regions += obstacle_regions(modify_obstacles(moved), self.config.hull)
        return spec, fill_obstacles(spec, regions)

    def _next_waypoint(self, position):
        """The first local-path vertex ahead of the robot (dropping those it reached or
        passed: a robot on the segment after a vertex has passed that vertex)."""
        while len(self.local_path) > 1 and (
                math.dist(position, self.local_path[0]) <= 1e-9 or
                _on_segment(position, self.local_path[0], self.local_path[1])):
            self.local_path.pop(0)
        return tuple(self.local_path[0]) if self.local_path else position

    def timing(self) -> dict:
        """Compute time per control cycle: mean, p95 and max in seconds."""
        stats = cycle_statistics(self.compute_s)
        return {"mean_s": stats["cycle_mean_s"], "p95_s": stats["cycle_p95_s"],
                "max_s": stats["cycle_max_s"], "cycles": self.cycles, "replans": self.replans}


def cycle_statistics(cycles, period: float | None = None) -> dict:
    """Compute time per control cycle: mean, p95 and max (s), and with ``period`` the
    fraction of cycles over it.  An empty list counts as one cycle of 0 s."""
    c = np.asarray(cycles, dtype=float) if len(cycles) else np.zeros(1)
    out = {"cycle_mean_s": float(c.mean()), "cycle_p95_s": float(np.percentile(c, 95)),
           "cycle_max_s": float(c.max())}
    if period is not None:
        out["over_period_fraction"] = float((c > period).mean())
    return out


def _on_segment(q, a, b, tol: float = 1e-9) -> bool:
    q, a, b = (np.asarray(v, dtype=float) for v in (q, a, b))
    d = b - a
    n = float(d @ d)
    if n == 0:
        return False
    u = float((q - a) @ d) / n
    return 0.0 < u <= 1.0 and float(np.linalg.norm(a + u * d - q)) <= tol


class _Windowed:
    """A checker restricted to the local window's box."""

    def __init__(self, inner: GeometryChecker, lo, hi):
        self.inner, self.lo, self.hi = inner, np.asarray(lo), np.asarray(hi)

    def _inside(self, q) -> bool:
        q = np.asarray(q)
        return bool(np.all(q >= self.lo - 1e-12) and np.all(q <= self.hi + 1e-12))

    def state_free(self, q) -> bool:
        return self._inside(q) and self.inner.state_free(q)

    def segment_free(self, a, b) -> bool:
        return self._inside(a) and self._inside(b) and self.inner.segment_free(a, b)
