"""``PotentialAStar``: the paper's planner as an OMPL planner (``ob.Planner`` subclass).

Gupta & Jaiswal, "Path Planning with Real Time Obstacle Avoidance", IJCA 70(5), 2013,
Section 6.2 and "Procedure Find Path"; the steps are in :mod:`potplan.globalmap.pipeline`.

Two ways to get the obstacle grid:

- **geometry** (a :class:`~potplan.globalmap.pipeline.PlanningGeometry`: obstacles as point sets,
  the robot polygon, the workspace): the paper's pipeline, Minkowski sum, convex hull
  (or exact pieces), scan-line fill; paths are certified by exact segment tests against
  the grown obstacles;
- **only the SpaceInformation**: each cell centre is classified by ``si.isValid`` and
  paths are certified with ``si.checkMotion``, so the planner works in any R^2/R^3 OMPL
  problem.

Planner data: call ``planner.fill_planner_data(ob.PlannerData(si))`` from Python (see
:meth:`PotentialAStar.fill_planner_data` for why it is not ``getPlannerData``).

OMPL contract (``base/Planner.h``): a planner belongs to one ``SpaceInformation``, so to one
map. ``setup()`` only warms the compiled kernels; the grid (grown obstacles, scan-line fill, or
the cells classified by ``si``) is built by the first ``solve()`` that the direct connection
(``config.direct``, ours: :mod:`potplan.globalmap.ours.direct`) does not answer (its cost is
part of that query's time) and kept for every later query: another ``solve()``, or a new
``ob.ProblemDefinition`` on the same ``si`` (``setProblemDefinition``). A query to the same goal
cell reuses the potentials (the wave only resumes when the new start lies beyond what it
settled; then A* runs); another goal recomputes the potentials on the same grid. ``clear()``
(also called by ``SimpleSetup.clear()``) drops the grid and the potentials: call it when the map
changes (another validity checker or geometry). ``solve(ptc)`` polls ``ptc`` between slices of
the wave, of A* and of the path repair, and returns TIMEOUT when it fires. Failure statuses
follow the paper's failure cases: INVALID_START / INVALID_GOAL for states in collision or out of
bounds (and a goal whose potential is negative at this resolution), INFEASIBLE when the start's
potential is infinite or negative (no path on the grid), ABORT when no path passed the exact
checks, UNRECOGNIZED_GOAL_TYPE for a goal it cannot sample; the reason is in ``last_reason``
(and ``last_result``), typed in ``last_reason_code``.

Goals: any ``ob.GoalSampleableRegion`` (``GoalState``, ``GoalStates``, ...).  Up to
``config.max_goal_samples`` valid goal states are taken from it; the wavefront is seeded
from all their cells and the path ends at whichever goal A* reaches first (our extension:
the paper has one goal).  A goal region that cannot be sampled (a bare ``GoalRegion``)
gets UNRECOGNIZED_GOAL_TYPE: the potentials need goal cells to start from.
"""

from __future__ import annotations

import time

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .config import PotentialAStarConfig
from .globalmap.findpath import FindPathResult, find_path
from .globalmap.grid import GridSpec, neighbourhood
from .globalmap.grown import GeometryChecker
from .globalmap.ours.direct import BoxChecker, candidate_paths, first_free, grown_near
from .globalmap.pipeline import (
    PlanningGeometry,
    PotentialField,
    check_cells,
    default_resolution,
    field_from_geometry,
)
from .globalmap.potentials import OBSTACLE, new_potential_array
from .problem import FailureCode
from .warm import warm_up

_FAILURE_CODES = {
    "exact": FailureCode.NONE, "invalid_start": FailureCode.INVALID_START,
    "invalid_goal": FailureCode.INVALID_GOAL, "unsupported_goal": FailureCode.UNSUPPORTED_GOAL,
    "no_path": FailureCode.NO_PATH, "uncertified": FailureCode.UNCERTIFIED,
    "abort": FailureCode.INVALID_INPUT, "timeout": FailureCode.TIMEOUT,
}


class SpaceInformationChecker:
    """State and motion tests through OMPL's own validity checker and motion validator."""

    def __init__(self, si):
        self.si = si
        self.dim = si.getStateDimension()
        self._a, self._b = si.allocState(), si.allocState()
        self.segment_checks = 0

    def _set(self, st, q):
        for k in range(self.dim):
            st[k] = float(q[k])

    def state_free(self, q) -> bool:
        self._set(self._a, q)
        return bool(self.si.satisfiesBounds(self._a) and self.si.isValid(self._a))

    def segment_free(self, a, b) -> bool:
        self.segment_checks += 1
        self._set(self._a, a)
        self._set(self._b, b)
        if not (self.si.satisfiesBounds(self._a) and self.si.satisfiesBounds(self._b)):
            return False
        if not (self.si.isValid(self._a) and self.si.isValid(self._b)):
            return False
        return bool(self.si.checkMotion(self._a, self._b))


def bounds_of(si) -> tuple[tuple, tuple]:
    b = si.getStateSpace().getBounds()
    dim = si.getStateDimension()
    return tuple(b.low[k] for k in range(dim)), tuple(b.high[k] for k in range(dim))


class PotentialAStar(ob.Planner):
    """Potential field + A* planner of Gupta & Jaiswal (IJCA 70(5), 2013, Section 6.2).

    Parameters
    ----------
    si : ob.SpaceInformation
        An R^2 or R^3 real vector state space.
    config : PotentialAStarConfig, optional
    geometry : PlanningGeometry, optional
        The paper's inputs; without it the grid is built from ``si``'s validity checker.
    name : str

    Attributes
    ----------
    last_result : FindPathResult or None
        Status, reason and counters (cells, expanded, repairs) of the last solve.
    timings : dict
        Seconds of the last solve: building the grid (``grid_s``: growth and fill), the
        wave (``wave_s``), the search (``search_s``: A*, the joins, the path's points),
        certifying the grid paths (``certify_s``; after a direct connection, all of its
        time), a direct connection tried first that failed (``direct_s``; it grew what
        the grid then uses).

    Examples
    --------
    >>> from ompl import base as ob, geometric as og
    >>> space = ob.RealVectorStateSpace(2)
    >>> space.setBounds(0.0, 10.0)
    >>> ss = og.SimpleSetup(space)
    >>> ss.setStateValidityChecker(lambda s: not (4 < s[0] < 6 and s[1] < 8))
    >>> si = ss.getSpaceInformation()
    >>> start, goal = si.allocState(), si.allocState()
    >>> start[0], start[1], goal[0], goal[1] = 1.0, 1.0, 9.0, 1.0
    >>> ss.setStartAndGoalStates(start, goal)
    >>> ss.setPlanner(PotentialAStar(si, PotentialAStarConfig(resolution=0.1)))
    >>> print(ss.solve(5.0))
    Exact solution
    """

    def __init__(self, si, config: PotentialAStarConfig | None = None,
                 geometry: PlanningGeometry | None = None, name: str = "PotentialAStar"):
        super().__init__(si, name)
        self.config = config if config is not None else PotentialAStarConfig()
        self.geometry = geometry
        self._field: PotentialField | None = None
        self._checker = None
        self._grown = None  # the grown obstacles (point-set maps), once computed
        self._grown_checker = None  # and their exact checker
        self._direct_checks = 0
        self.last_result: FindPathResult | None = None
        self.timings: dict[str, float] = {}
        self._path_states: list = []

    # -- OMPL interface ---------------------------------------------------------------
    def setup(self):
        super().setup()
        warm_up()

    def clear(self):
        super().clear()
        self._field = None
        self._checker = None
        self._grown = None
        self._grown_checker = None
        self._path_states = []

    def solve(self, ptc):
        warm_up()
        si = self.getSpaceInformation()
        dim = si.getStateDimension()
        pis = self.getPlannerInputStates()
        pis.restart()  # every solve() answers the problem definition's current query
        s = pis.nextStart()
        if s is None:
            return self._fail("invalid_start", "no valid start state was given")
        start = tuple(float(s[k]) for k in range(dim))
        goals = self._goal_states(pis, ptc, dim)
        if not goals:
            if not self._goal_sampleable():
                return self._fail("unsupported_goal", "potplan seeds its wavefront from goal "
                                  "states, and this goal cannot be sampled (it is no "
                                  "ob.GoalSampleableRegion)")
            return self._fail("invalid_goal", "no valid goal state was given")
        goal = goals[0] if len(goals) == 1 else goals
        direct_s = -time.perf_counter()
        if self._field is None and len(goals) == 1 and self._solve_direct(si, start, goal):
            return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION)
        direct_s, grid_s = direct_s + time.perf_counter(), 0.0
        if self._field is None:
            t0 = time.perf_counter()
            try:
                self._build(si, lambda: bool(ptc()))
            except TimeoutError as e:
                return self._fail("timeout", str(e))
            except (MemoryError, ValueError) as e:
                return self._fail("abort", str(e))
            grid_s = time.perf_counter() - t0
        t1 = time.perf_counter()
        cfg = self.config
        result = find_path(self._field, start, goal, self._checker, mode=cfg.mode,
                           smooth=cfg.smooth, max_repairs=cfg.max_repairs,
                           should_stop=lambda: bool(ptc()),
                           descent_weights=(cfg.descent_visited_weight,
                                            cfg.descent_surround_weight))
        t2 = time.perf_counter()
        wave = self._field.wave_time_s
        certify = result.certify_s
        self.timings = {"grid_s": grid_s, "wave_s": wave, "search_s": t2 - t1 - wave - certify,
                        "certify_s": certify, "direct_s": direct_s}
        if not result.solved and cfg.hull == "convex" and "negative" in result.reason:
            result.reason += ("; with hull='convex' the convex hull of a grown obstacle can "
                              "cover a concave pocket (paper 6.2.2.3), hull='exact' keeps it open")
        self.last_result = result
        if not result.solved:
            return self._status(result.status)
        self._add_solution(si, result.path)
        return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION)

    def _add_solution(self, si, points) -> None:
        dim = si.getStateDimension()
        path = og.PathGeometric(si)
        st = si.allocState()
        for q in points:
            for k in range(dim):
                st[k] = q[k]
            path.append(st)
        self._path_states = list(points)
        self.getProblemDefinition().addSolutionPath(path)

    def _grown_near(self, geo, paths):
        """The grown obstacles to certify ``paths`` against: none (``[]``) when the robot
        can touch no obstacle on them (:func:`~potplan.globalmap.ours.direct.grown_near`),
        else all of them, kept for the pipeline should the paths fail (growing only the
        near ones would grow those twice when the paths fail)."""
        if self._grown is None:
            self._grown = grown_near(geo, paths)
        return self._grown if self._grown is not None else []

    def _solve_direct(self, si, start, goal) -> bool:
        """The direct connection (``config.direct``, our extension:
        :mod:`potplan.globalmap.ours.direct`): the neighbour set's shortest moves from
        the start to the goal (one straight segment with ``smooth``), certified by the
        exact checker, before any grid is built.  Only in ``astar`` mode and on maps of
        point sets or of ``si`` alone (an occupancy layer's grid semantics stay the
        grid's)."""
        cfg, geo = self.config, self.geometry
        if not cfg.direct or cfg.mode != "astar" or (geo is not None and geo.layers):
            return False
        t0 = time.perf_counter()
        dim = si.getStateDimension()
        moves = None if cfg.smooth else neighbourhood(cfg.directions_for(dim), dim).offsets
        paths = candidate_paths(start, goal, moves)
        if geo is None:
            checker = SpaceInformationChecker(si)
        else:
            grown = self._grown_near(geo, paths)
            if grown is self._grown:  # the pipeline's checker, should the paths fail
                checker = self._grown_checker = GeometryChecker(grown, geo.lo, geo.hi)
            else:  # no obstacle near the paths: the workspace box alone
                checker = BoxChecker(geo.lo, geo.hi)
        points = first_free(checker, paths)
        self.timings = {"grid_s": 0.0, "wave_s": 0.0, "search_s": 0.0,
                        "certify_s": time.perf_counter() - t0}
        self._direct_checks = checker.segment_checks
        if points is None:
            return False
        self.last_result = FindPathResult("exact", path=points, direct=True)
        self._add_solution(si, points)
        return True

    def fill_planner_data(self, data) -> None:
        """Add the last path to an ``ob.PlannerData`` as a chain of vertices and edges.

        This is ``getPlannerData`` under another name: the ompl 2.0.1 wheel aborts the
        process ("Critical nanobind error") when C++ (``SimpleSetup.getPlannerData``,
        ``ot.Benchmark``) calls a Python override of ``getPlannerData``, so the planner
        does not override it and OMPL's base version (no vertices) answers C++ callers.
        """
        si = self.getSpaceInformation()
        dim = si.getStateDimension()
        prev = None
        for i, q in enumerate(self._path_states):
            st = si.allocState()
            for k in range(dim):
                st[k] = q[k]
            v = ob.PlannerDataVertex(st)
            if i == 0:
                data.addStartVertex(v)
            elif i == len(self._path_states) - 1:
                data.addGoalVertex(v)
            else:
                data.addVertex(v)
            idx = data.vertexIndex(v)
            if prev is not None:
                data.addEdge(prev, idx)
            prev = idx

    # -- internals ------------------------------------------------------------------------
    def _goal_states(self, pis, ptc, dim: int) -> list[tuple]:
        """Up to ``max_goal_samples`` valid goal states of the query (OMPL's
        PlannerInputStates: the first may wait for ``ptc``, the others are taken as the
        goal region yields them)."""
        g = pis.nextGoal(ptc)
        goals = []
        while g is not None:
            q = tuple(float(g[k]) for k in range(dim))
            if q not in goals:
                goals.append(q)
            if len(goals) >= self.config.max_goal_samples:
                break
            g = pis.nextGoal()
        return goals

    def _goal_sampleable(self) -> bool:
        goal = self.getProblemDefinition().getGoal()
        return goal is not None and goal.hasType(ob.GoalType.GOAL_SAMPLEABLE_REGION)

    def _fail(self, status: str, reason: str):
        self.last_result = FindPathResult(status, reason)
        return self._status(status)

    @staticmethod
    def _status(status: str):
        code = {
            "invalid_start": ob.PlannerStatus.INVALID_START,
            "invalid_goal": ob.PlannerStatus.INVALID_GOAL,
            "unsupported_goal": ob.PlannerStatus.UNRECOGNIZED_GOAL_TYPE,
            "no_path": ob.PlannerStatus.INFEASIBLE,
            "uncertified": ob.PlannerStatus.ABORT,
            "abort": ob.PlannerStatus.ABORT,
            "timeout": ob.PlannerStatus.TIMEOUT,
        }[status]
        return ob.PlannerStatus(code)

    def resolution_for(self, lo, hi) -> float:
        if self.config.resolution is not None:
            return self.config.resolution
        return default_resolution(lo, hi, getattr(self.geometry, "cell_hint", None))

    def _build(self, si, should_stop=None) -> None:
        """Build the obstacle grid (steps 2-4), from geometry or from si's checker."""
        dim = si.getStateDimension()
        if dim not in (2, 3):
            raise ValueError(f"PotentialAStar plans in R^2 or R^3, not R^{dim}")
        directions = self.config.directions_for(dim)
        geo = self.geometry
        if geo is not None:
            self._field, self._checker = field_from_geometry(
                geo, self.resolution_for(geo.lo, geo.hi), directions, self.config.hull,
                should_stop, self.config.max_cells, self.config.potentials, self._grown,
                self._grown_checker, order=self.config.wave_order,
                read_off=self.config.reads_off)
            if self._checker is self._grown_checker:  # it counted the direct checks too
                self._direct_checks = 0
            return
        lo, hi = bounds_of(si)
        spec = GridSpec.covering(lo, hi, self.resolution_for(lo, hi),
                                 neighbourhood(directions, dim).radius)
        check_cells(spec, self.config.max_cells)
        template = self._template_from_checker(si, spec, should_stop)
        self._checker = SpaceInformationChecker(si)
        self._field = PotentialField(spec, directions, template, self.config.potentials,
                                     self.config.wave_order, own_template=True,
                                     read_off=self.config.reads_off)

    @staticmethod
    def _template_from_checker(si, spec: GridSpec, should_stop=None) -> np.ndarray:
        """Cells whose centre ``si`` calls invalid get potential -1.

        When the problem's validity checker has a batch method ``valid_many(points)``
        (an (n, dim) array of states -> n booleans; the suite's own checker has one),
        the grid is classified in slices of 2**16 cells, one call each (``ptc`` polled
        between slices); otherwise cell by cell through ``si.isValid``.
        """
        template = new_potential_array(spec.padded_shape, spec.pad)
        axes = [spec.centers(k) for k in range(spec.dim)]
        inner = template[tuple(slice(spec.pad, s - spec.pad) for s in spec.padded_shape)]
        batch = getattr(si.getStateValidityChecker(), "valid_many", None)
        if batch is not None:
            grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, spec.dim)
            free = np.empty(len(grid), dtype=bool)
            for k in range(0, len(grid), 1 << 16):
                if should_stop is not None and should_stop():
                    raise TimeoutError("stopped while classifying cells")
                free[k:k + (1 << 16)] = batch(grid[k:k + (1 << 16)])
            inner[~free.reshape(spec.shape)] = OBSTACLE
            return template
        st = si.allocState()
        for n, idx in enumerate(np.ndindex(*spec.shape)):
            if n % 4096 == 0 and should_stop is not None and should_stop():
                raise TimeoutError("stopped while classifying cells")
            for k in range(spec.dim):
                st[k] = float(axes[k][idx[k]])
            if not si.isValid(st):
                inner[idx] = OBSTACLE
        return template

    # -- the suite's planner protocol (potplan.problem.ReportingPlanner) --------------------
    @property
    def last_reason(self) -> str:
        """Why the last solve found no exact solution ("" when it did)."""
        return self.last_result.reason if self.last_result is not None else ""

    @property
    def last_reason_code(self) -> FailureCode:
        """The last failure as a :class:`~potplan.problem.FailureCode`."""
        status = self.last_result.status if self.last_result is not None else "exact"
        return _FAILURE_CODES[status]

    # -- conveniences for users and reports -------------------------------------------------
    @property
    def counters(self) -> dict:
        """Work done by the last solve: grid cells, wave and A* expansions, repairs, the
        exact segment checks the planner made itself, and where its time went
        (:attr:`timings`: growing and filling the grid, the wave, the search with the
        joins and the path's points, the exact checks of the grid paths), and the wave's
        speed, ``wave_cells_per_ms`` (when it settled any cell)."""
        r = self.last_result
        out = {"cells": self._field.spec.cells if self._field is not None else 0}
        out.update(self.timings)
        if r is not None:
            out.update(expanded=r.expanded, wave_expanded=r.wave_expanded, repairs=r.repairs)
            if r.wave_expanded and self.timings.get("wave_s", 0.0) > 0:
                out["wave_cells_per_ms"] = r.wave_expanded / (self.timings["wave_s"] * 1e3)
            out["direct"] = int(r.direct)
        checks = self._direct_checks + (self._checker.segment_checks if self._checker else 0)
        if checks or self._checker is not None:
            out["own_segment_checks"] = checks
        return out

    @property
    def field(self) -> PotentialField | None:
        """The grid and (after a solve) the potentials of the last goal."""
        return self._field

    def config_dict(self) -> dict:
        return self.config.to_dict()
