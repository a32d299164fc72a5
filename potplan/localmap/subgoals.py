"""The sub-goal bookkeeping of the paper's local map (Gupta & Jaiswal 2013, 6.2.3), a
helper every local planner holds.

The paper: the robot first computes the potentials of the global map and the path to
the goal, "but divides the whole path into smaller number (which depends on the area in
which path is to be planned) of parts and thereby converts the whole path into a series
of sub-goals"; "if a sub goal is now unreachable due to movement of obstacles, then a new
sub-goal is defined between the previous and the next sub-goal in such a way that there
is no obstacle at that point".

- :class:`GrownStaticMap`: the static map grown by the robot once (6.2.2.2-6.2.2.3), the
  exact checker of it plus what is sensed now, and the scan-line fill (6.2.2.4) of a
  window aligned with the global grid.
- :class:`SubGoalRoute`: the global path (A* over the static map, 6.2.2.5), its
  sub-goals, the one being driven to, and the relocation of a sub-goal an obstacle
  stands on.
- :class:`SubGoalLocalPlanner`: the base of every local planner here: it holds the two
  helpers, plans the route, exposes what the loop reads and times each cycle; a method
  is its ``_cycle``.

Sub-goal count: ``ceil(path length / spacing)``, the spacing defaulting to a fifth of
the square root of the workspace area (the paper ties the count to the area but gives no
formula; this is our choice, a parameter).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..config import PotentialAStarConfig
from ..globalmap.findpath import find_path
from ..globalmap.geometry import path_length
from ..globalmap.grid import GridSpec, neighbourhood
from ..globalmap.pipeline import (
    GeometryChecker,
    PlanningGeometry,
    PotentialField,
    default_resolution,
    fill_obstacles,
    modify_obstacles,
    obstacle_regions,
)
from ..problem import Observation
from .protocol import Motion, cycle_statistics, observations

__all__ = ["GrownStaticMap", "SubGoalLocalPlanner", "SubGoalRoute", "point_along",
           "split_into_subgoals"]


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


class GrownStaticMap:
    """The static obstacles grown by the robot once, and what the local plans build on
    them: exact checkers with the sensed obstacles added, window fills."""

    def __init__(self, geometry: PlanningGeometry, config: PotentialAStarConfig):
        self.geometry = geometry.as_polygons()  # the window fills take polygons only
        self.config = config
        self.dim = self.geometry.dim
        self.directions = config.directions_for(self.dim)
        lo, hi = np.asarray(self.geometry.lo, float), np.asarray(self.geometry.hi, float)
        self.resolution = config.resolution or default_resolution(lo, hi,
                                                                  self.geometry.cell_hint)
        grown = modify_obstacles(self.geometry)
        self.regions = obstacle_regions(grown, config.hull)
        self.pieces = [p for ps in grown for p in ps]
        self.boxes = [(r.min(axis=0), r.max(axis=0)) for r in self.regions]
        self.checker = GeometryChecker(self.pieces, self.geometry.lo, self.geometry.hi)

    def global_field(self) -> PotentialField:
        """The potential field of the whole workspace over the static map."""
        geo = self.geometry
        nb = neighbourhood(self.directions, self.dim)
        spec = GridSpec.covering(geo.lo, geo.hi, self.resolution, nb.radius)
        return PotentialField(spec, self.directions, fill_obstacles(spec, self.regions),
                              self.config.potentials, read_off=self.config.reads_off)

    def with_sensed(self, sensed) -> GeometryChecker:
        """The exact checker of the static map plus the ``sensed`` point sets, grown."""
        if not sensed:
            return self.checker
        geo = self.geometry
        moved = PlanningGeometry(tuple(sensed), geo.robot, geo.lo, geo.hi)
        pieces = list(self.pieces) + [p for ps in modify_obstacles(moved) for p in ps]
        return GeometryChecker(pieces, geo.lo, geo.hi)

    def window_fill(self, lo, hi, extra):
        """The window ``[lo, hi]`` aligned with the global grid (so cells coincide), and
        its scan-line fill (6.2.2.4) of the static regions it overlaps plus ``extra``
        obstacles grown and hulled (6.2.2.2-6.2.2.3)."""
        geo, h = self.geometry, self.resolution
        lo = np.asarray(geo.lo) + np.floor((np.asarray(lo) - np.asarray(geo.lo)) / h) * h
        nb = neighbourhood(self.directions, self.dim)
        spec = GridSpec.covering(tuple(lo), tuple(hi), h, nb.radius)
        regions = [r for r, (a, b) in zip(self.regions, self.boxes)
                   if np.all(b >= lo) and np.all(a <= hi)]
        if extra:
            moved = PlanningGeometry(tuple(extra), geo.robot, geo.lo, geo.hi)
            regions += obstacle_regions(modify_obstacles(moved), self.config.hull)
        return spec, fill_obstacles(spec, regions)


class SubGoalRoute:
    """The global path, its sub-goals and the index of the one being driven to."""

    def __init__(self, spacing: float, arrive_tol: float):
        self.spacing, self.arrive_tol = float(spacing), float(arrive_tol)
        self.global_path: list = []
        self.subgoals: list[tuple] = []
        self.index = 0
        self.reason = ""
        self.start: tuple | None = None
        self.goal: tuple | None = None

    def plan(self, static: GrownStaticMap, start, goal) -> bool:
        """A* over the static map (6.2.2.5); split the path into sub-goals.  False if no
        path (``reason`` says why)."""
        result = find_path(static.global_field(), start, goal, static.checker,
                           mode=static.config.mode, max_repairs=static.config.max_repairs)
        self.start, self.goal = tuple(start), tuple(goal)
        if not result.solved:
            self.global_path, self.subgoals = [], []
            self.reason = result.reason
            return False
        self.global_path = result.path
        self.subgoals = split_into_subgoals(result.path, self.spacing)
        self.index = 0
        return True

    @property
    def target(self) -> tuple:
        """The sub-goal being driven to."""
        return self.subgoals[self.index]

    def ended(self, position) -> Motion | None:
        """The motion when there is nothing to drive: "failed" (no global path, or it
        was never planned) or "arrived" (at the goal); None otherwise."""
        if not self.subgoals:
            if not self.global_path and self.goal is None:
                return Motion(position, "failed", reason="plan_global was not called")
            return Motion(position, "failed", reason=self.reason or "no path")
        if math.dist(position, self.goal) <= 1e-9:
            return Motion(position, "arrived", self.goal, len(self.subgoals) - 1)
        return None

    def advance(self, position) -> bool:
        """Move on past every sub-goal the robot has reached; True if it moved on."""
        moved = False
        while self.index < len(self.subgoals) - 1 and \
                math.dist(position, self.subgoals[self.index]) <= self.arrive_tol:
            self.index += 1
            moved = True
        return moved

    def free_subgoal(self, checker) -> int | None:
        """The current sub-goal, or a free substitute between the previous and next
        (6.2.3); None when none is free (or the goal itself is occupied)."""
        i = self.index
        target = self.subgoals[i]
        if checker.state_free(target):
            return i
        prev = self.subgoals[i - 1] if i > 0 else self.start
        nxt = self.subgoals[i + 1] if i + 1 < len(self.subgoals) else None
        if nxt is None:
            return None  # the goal itself is occupied: wait for it to clear
        # candidates along the global path between prev and next, nearest to target first
        s_prev, s_next = self.arc(prev), self.arc(nxt)
        cands = [point_along(self.global_path, s) for s in
                 np.linspace(s_prev, s_next, 41)[1:-1]]
        cands.sort(key=lambda q: math.dist(q, target))
        for q in cands:
            if checker.state_free(q):
                self.subgoals[i] = q
                return i
        return None

    def arc(self, q) -> float:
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


class SubGoalLocalPlanner:
    """What every sub-goal local planner shares: the grown static map and the route
    (composed helpers), the global plan, the attributes the loop reads
    (:class:`potplan.localmap.protocol.LocalPlanner`) and the timed step.  A method is
    its ``_cycle(position, observations, t) -> Motion``; nothing else is inherited.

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
        Distance at which a sub-goal counts as reached (default: 1.01 cells).
    speed_mps, period_s : the robot's speed and the control period of the loop.
    accel_mps2 : the robot's acceleration limit (inf: it changes velocity at once, as the
        paper's robot does; a method that can use it says how).
    """

    #: the workspace dimensions the method handles
    dims: tuple = (2, 3)
    #: the loop may drive along the local path past the waypoint within one cycle
    follows_local_path: bool = True

    def __init__(self, geometry: PlanningGeometry, config: PotentialAStarConfig | None = None,
                 window_margin: float = 1.0, arrive_tol: float | None = None,
                 speed_mps: float = 1.0, period_s: float = 0.1,
                 accel_mps2: float = math.inf):
        self.config = config if config is not None else PotentialAStarConfig()
        self.static = GrownStaticMap(geometry, self.config)
        self.geometry, self.dim = self.static.geometry, self.static.dim
        if self.dim not in self.dims:
            raise ValueError(f"{type(self).__name__} plans in {self.dims}D, not {self.dim}D")
        self.directions, self.resolution = self.static.directions, self.static.resolution
        self.speed_mps, self.period_s = float(speed_mps), float(period_s)
        self.accel_mps2 = float(accel_mps2)
        self.window_margin = window_margin
        lo, hi = np.asarray(self.geometry.lo, float), np.asarray(self.geometry.hi, float)
        spacing = self.config.subgoal_spacing or math.sqrt(float(np.prod(hi - lo))) / 5
        self.route = SubGoalRoute(spacing, arrive_tol if arrive_tol is not None
                                  else 1.01 * self.resolution)
        self.local_path: list = []
        self.replans = 0
        self.cycles = 0
        self.compute_s: list[float] = []

    # -- what the loop reads (the route's) ---------------------------------------------------
    @property
    def subgoals(self) -> list[tuple]:
        return self.route.subgoals

    @property
    def index(self) -> int:
        return self.route.index

    @property
    def global_path(self) -> list:
        return self.route.global_path

    @property
    def global_reason(self) -> str:
        return self.route.reason

    @property
    def goal(self) -> tuple | None:
        return self.route.goal

    @property
    def spacing(self) -> float:
        return self.route.spacing

    @property
    def arrive_tol(self) -> float:
        return self.route.arrive_tol

    # -- global plan, then sub-goals ---------------------------------------------------------
    def plan_global(self, start, goal) -> bool:
        """A* over the static map; split the path into sub-goals.  False if no path."""
        if not self.route.plan(self.static, start, goal):
            return False
        self.local_path = []
        return True

    # -- one control cycle -------------------------------------------------------------------
    def step(self, position, sensed_obstacles, t: float = 0.0) -> Motion:
        """Next motion from ``position`` given the obstacles observed now at time ``t``
        (point sets, or :class:`potplan.problem.Observation`); its compute time is
        measured into ``compute_s`` and the motion."""
        t0 = time.perf_counter()
        self.cycles += 1
        position = tuple(float(x) for x in position)
        motion = self._cycle(position, observations(sensed_obstacles), t)
        motion.compute_s = time.perf_counter() - t0
        self.compute_s.append(motion.compute_s)
        return motion

    def _cycle(self, position: tuple, observed: list[Observation], t: float) -> Motion:
        raise NotImplementedError(f"{type(self).__name__} has no control cycle")

    def timing(self) -> dict:
        """Compute time per control cycle: mean, p95 and max in seconds."""
        stats = cycle_statistics(self.compute_s)
        return {"mean_s": stats["cycle_mean_s"], "p95_s": stats["cycle_p95_s"],
                "max_s": stats["cycle_max_s"], "cycles": self.cycles, "replans": self.replans}
