"""``SlicedPotentialAStar``: our extension of the paper's planner to a rotating robot in
the plane (OMPL's ``SE2StateSpace``), by C-space slicing.

The paper (Gupta & Jaiswal 2013, 6.2) plans for a translating robot; this planner runs
its steps on ``K`` orientation slices (:mod:`potplan.globalmap.ours.slices`: each slice's
obstacles grown by the robot swept over the slice's angle interval, hull, scan-line
fill) and searches the (x, y, theta) grid with theta wrapping around.  Every segment of
the result is certified by the OMPL problem's own motion validator (``si.checkMotion``),
a failing move is removed and the search repeated, so no colliding path is reported.
Deviations and choices (ours): moves to 4 or 8 neighbours only (no 16+ sets); the
potentials are exact graph distances in OMPL's SE(2) metric (the paper's move-count
wavefront has no meaning for turns); the planner needs the paper's inputs (a
:class:`~potplan.globalmap.pipeline.PlanningGeometry`): without them it refuses (ABORT,
with the reason), since sampling ``si.isValid`` at slice centres would not be
conservative over a slice's angles.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

from ompl import base as ob
from ompl import geometric as og

from .globalmap.findpath import FindPathResult
from .globalmap.ours.slices import SliceGraph, slice_masks
from .globalmap.pipeline import HULLS, PlanningGeometry
from .planner import _FAILURE_CODES, PotentialAStar, SpaceInformationChecker


@dataclass(frozen=True)
class SlicedConfig:
    """Parameters of :class:`SlicedPotentialAStar` (recorded with every result).

    orientations : K, the number of orientation slices (each covers 2 pi / K).
    resolution : cell side; None: 1/100 of the longest workspace side.
    directions : 4 or 8 neighbours in the plane.
    hull : "convex" (the paper's 6.2.2.3) or "exact", for each slice's grown obstacles.
    max_repairs : moves that may be forbidden after failing the exact check.
    max_cells : refuse more (x, y, theta) cells than this (memory and time).
    refine : when no path exists over the slices, halve the cell side and the slices'
        angle and search again, while the cells stay within ``max_cells`` (resolution
        refinement, ours: a slice sweeps a long robot wider than a passage with little
        slack, finer slices open it).
    """

    orientations: int = 32
    resolution: float | None = None
    directions: int = 8
    hull: str = "convex"
    max_repairs: int = 50
    max_cells: int = 2**22
    refine: bool = True

    def __post_init__(self):
        if not 4 <= self.orientations <= 1024:
            raise ValueError(f"orientations must be 4..1024, got {self.orientations}")
        if self.directions not in (4, 8):
            raise ValueError(f"directions must be 4 or 8, got {self.directions}")
        if self.hull not in HULLS:
            raise ValueError(f"hull must be one of {HULLS}, got {self.hull!r}")
        if self.resolution is not None and not (self.resolution > 0
                                                and math.isfinite(self.resolution)):
            raise ValueError(f"resolution must be a positive number, got {self.resolution}")
        if self.max_repairs < 0 or self.max_cells < 1:
            raise ValueError("max_repairs must be >= 0 and max_cells >= 1")

    def to_dict(self) -> dict:
        return asdict(self)


class SE2Checker(SpaceInformationChecker):
    """States and motions of an SE(2) problem through OMPL's own checkers."""

    @staticmethod
    def _set(st, q):
        st.setX(float(q[0]))
        st.setY(float(q[1]))
        st.setYaw(float(q[2]))


def _pose(st) -> tuple[float, float, float]:
    return float(st.getX()), float(st.getY()), float(st.getYaw())


def _planar_runs(states: list) -> list:
    """Keep the first and last state and every state where the move changes (a turn, or
    another planar direction): a straight planar run is one segment."""
    if len(states) <= 2:
        return list(states)
    keep = [states[0]]
    for prev, cur, nxt in zip(states, states[1:], states[2:]):
        d1 = (round(cur[0] - prev[0], 9), round(cur[1] - prev[1], 9), cur[2] != prev[2])
        d2 = (round(nxt[0] - cur[0], 9), round(nxt[1] - cur[1], 9), nxt[2] != cur[2])
        if d1 != d2 or d1[2]:
            keep.append(cur)
    keep.append(states[-1])
    return keep


class SlicedPotentialAStar(ob.Planner):
    """The paper's planner over (x, y, theta) for an ``SE2StateSpace`` (our extension; see
    the module docstring).  Same reporting protocol as :class:`~potplan.PotentialAStar`
    (``last_reason``, ``last_reason_code``, ``counters``)."""

    def __init__(self, si, config: SlicedConfig | None = None,
                 geometry: PlanningGeometry | None = None, name: str = "PotentialAStarSE2"):
        super().__init__(si, name)
        self.config = config if config is not None else SlicedConfig()
        self.geometry = geometry
        self._graph: SliceGraph | None = None
        self._built_level = 0
        self.last_result: FindPathResult | None = None
        self.timings: dict[str, float] = {}
        self._checker = SE2Checker(si)

    def clear(self):
        super().clear()
        self._graph = None

    def _fail(self, status: str, reason: str):
        self.last_result = FindPathResult(status, reason)
        return PotentialAStar._status(status)

    def _level(self, level: int) -> tuple[float, int, int]:
        """(cell side, slices, (x, y, theta) cells) of refinement ``level``."""
        geo, cfg = self.geometry, self.config
        longest = max(h - lo for lo, h in zip(geo.lo, geo.hi))
        res = (cfg.resolution or geo.cell_hint or longest / 100.0) / 2**level
        k = cfg.orientations * 2**level
        return res, k, k * math.prod(math.ceil((h - lo) / res) for lo, h in zip(geo.lo, geo.hi))

    def _build(self, should_stop, level: int = 0) -> None:
        res, k, cells = self._level(level)
        if cells > self.config.max_cells:
            raise ValueError(f"{cells:,} (x, y, theta) cells is over max_cells="
                             f"{self.config.max_cells:,}; raise the resolution or lower "
                             "orientations")
        spec, blocked = slice_masks(self.geometry, k, res, self.config.hull, should_stop)
        self._graph = SliceGraph(spec, blocked, self.config.directions)
        self._built_level = level

    def _join(self, q, to_node: bool) -> int | None:
        """The node a state joins the graph at by a certified motion (its cell and the
        neighbouring ones, in the two slices nearest its angle)."""
        g = self._graph
        own = g.spec.cell_of(q[:2])
        cells = [(own[0] + di, own[1] + dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)]
        cells = [c for c in cells if 0 <= c[0] < g.spec.shape[0] and 0 <= c[1] < g.spec.shape[1]]
        cells.sort(key=lambda c: math.dist(g.spec.center_of(c), q[:2]))
        for k in g.nearest_slices(q[2])[:2]:
            for c in cells:
                n = g.node(k, c)
                if n < 0:
                    continue
                there = g._states([n])[0]
                ok = (self._checker.segment_free(q, there) if to_node
                      else self._checker.segment_free(there, q))
                if ok:
                    return n
        return None

    def solve(self, ptc):
        si = self.getSpaceInformation()
        if not hasattr(si.allocState(), "getYaw"):
            return self._fail("abort", "the sliced planner plans in an SE2StateSpace (a "
                              "rotating robot in the plane); this space is not one")
        if self.geometry is None:
            return self._fail("abort", "the sliced planner needs the robot and obstacle "
                              "geometry (a PlanningGeometry), not only a validity checker")
        pis = self.getPlannerInputStates()
        pis.restart()
        s, g = pis.nextStart(), pis.nextGoal(ptc)
        if s is None:
            return self._fail("invalid_start", "no valid start state was given")
        if g is None:
            return self._fail("invalid_goal", "no valid goal state was given")
        start, goal = _pose(s), _pose(g)
        stop = lambda: bool(ptc())  # noqa: E731
        t0 = time.perf_counter()
        if self._graph is None:
            try:
                self._build(stop)
            except TimeoutError as e:
                return self._fail("timeout", str(e))
            except (MemoryError, ValueError) as e:
                return self._fail("abort", str(e))
        t1 = time.perf_counter()
        result = self._search(start, goal, stop)
        while (result.status == "no_path" and self.config.refine
               and self._level(self._built_level + 1)[2] <= self.config.max_cells):
            try:  # finer cells and slices (ours): see SlicedConfig.refine
                self._build(stop, self._built_level + 1)
            except TimeoutError as e:
                result = FindPathResult("timeout", str(e))
                break
            result = self._search(start, goal, stop)
        self.timings = {"grid_s": t1 - t0, "search_s": time.perf_counter() - t1,
                        "level": self._built_level}
        self.last_result = result
        if not result.solved:
            return PotentialAStar._status(result.status)
        path = og.PathGeometric(si)
        st = si.allocState()
        for q in result.path:
            SE2Checker._set(st, q)
            path.append(st)
        self.getProblemDefinition().addSolutionPath(path)
        return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION)

    def _search(self, start, goal, stop) -> FindPathResult:
        graph, check = self._graph, self._checker
        if not check.state_free(start):
            return FindPathResult("invalid_start", "the start state is in collision or "
                                                   "outside the workspace")
        if not check.state_free(goal):
            return FindPathResult("invalid_goal", "the goal state is in collision or outside "
                                                  "the workspace")
        goal_node = self._join(goal, to_node=False)
        if goal_node is None:
            return FindPathResult("invalid_goal", "no (x, y, theta) cell next to the goal is "
                                  "free in its slices and reachable by a certified motion")
        start_node = self._join(start, to_node=True)
        if start_node is None:
            return FindPathResult("no_path", "no (x, y, theta) cell next to the start is "
                                  "free in its slices and reachable by a certified motion")
        result = FindPathResult("no_path", cells=graph.nodes)
        for _ in range(self.config.max_repairs + 1):
            if stop():
                return FindPathResult("timeout", "stopped during the (x, y, theta) search")
            dist = graph.potentials([goal_node])
            if not math.isfinite(dist[start_node]):
                result.reason = "potential at the start is infinite (no path over the slices)"
                if result.repairs:
                    result.status = "uncertified"
                    result.reason += f" after forbidding {result.repairs} moves"
                return result
            result.start_potential = float(dist[start_node])
            states = [start] + graph.path(start_node) + [goal]
            states = [q for i, q in enumerate(states) if i == 0 or q != states[i - 1]]
            bad = self._first_bad_move(states)
            if bad is None:
                result.status, result.path = "exact", _planar_runs(states)
                return result
            if not graph.forbid(*bad):
                result.status = "uncertified"
                result.reason = "a join to the grid failed the exact check"
                return result
            result.repairs += 1
        result.status = "uncertified"
        result.reason = f"gave up after forbidding {result.repairs} moves that failed the check"
        return result

    def _first_bad_move(self, states):
        """The first unit move of the path that fails the exact check (None: all pass);
        straight planar runs are checked as one segment first."""
        runs = _planar_runs(states)
        index = {q: i for i, q in enumerate(states)}
        for a, b in zip(runs, runs[1:]):
            if self._checker.segment_free(a, b):
                continue
            for i in range(index[a], index[b]):
                if not self._checker.segment_free(states[i], states[i + 1]):
                    return states[i], states[i + 1]
            return a, b
        return None

    @property
    def last_reason(self) -> str:
        return self.last_result.reason if self.last_result is not None else ""

    @property
    def last_reason_code(self):
        status = self.last_result.status if self.last_result is not None else "exact"
        return _FAILURE_CODES[status]

    @property
    def counters(self) -> dict:
        out = {"cells": self._graph.nodes if self._graph is not None else 0, **self.timings}
        if self.last_result is not None:
            out["repairs"] = self.last_result.repairs
        out["own_segment_checks"] = self._checker.segment_checks
        return out

    def config_dict(self) -> dict:
        return self.config.to_dict()
