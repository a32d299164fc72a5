"""The space-time local map: the paper's sub-goals and window potentials, its local A*
replaced by a search over (cell, time step) against the observed obstacles' predicted
motion.  Our extension, not in the paper (``potplan``'s default local map; the search is
:mod:`potplan.localmap.ours.spacetime_search`).

The paper's parts stay: the sub-goals of the global path, their relocation when an
obstacle stands on one, and the window potentials to the current sub-goal (6.2.3,
6.2.2.1), which here are the search's cost-to-go.  2D only (a 3D scene with this
configuration gets :class:`potplan.localmap.ours.swept.SweptRegionLocalMap`, the table
of :mod:`potplan.localmap` says so).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...globalmap.pipeline import PotentialField
from ...globalmap.potentials import INFINITE, OBSTACLE, Potentials
from ..protocol import Motion
from ..subgoals import SubGoalLocalPlanner
from .predict import MotionPredictor
from .spacetime_search import MovingHull, SpaceTimeSearch, cspace_support

__all__ = ["SpaceTimeLocalMap"]


class SpaceTimeLocalMap(SubGoalLocalPlanner):
    """Sub-goals of 6.2.3 driven by a space-time search against predicted motion (ours).

    Takes the parameters of :class:`~potplan.localmap.subgoals.SubGoalLocalPlanner`; the
    horizon is ``config.prediction_horizon_s`` (> 0).
    """

    dims = (2,)
    #: a plan over (cell, time step) holds at its own times: only its next cell is driven
    follows_local_path = False

    def __init__(self, geometry, config=None, **kwargs):
        super().__init__(geometry, config, **kwargs)
        if not self.config.prediction_horizon_s > 0:
            raise ValueError("the space-time local map needs prediction_horizon_s > 0")
        self.predictor = MotionPredictor(self.config.prediction_horizon_s)
        self._last_plan: list = []
        self._previous: tuple | None = None  # (t, position) of the last cycle

    def _cycle(self, position, observed, t: float) -> Motion:
        """One cycle of the space-time local search (:mod:`potplan.localmap.ours.spacetime_search`,
        ours):
        sub-goals and window potentials as in 6.2.3, the local A* replaced by a search
        over (cell, time step) against the observed obstacles' predicted motion."""
        ended = self.route.ended(position)  # "failed" or "arrived"
        if ended is not None:
            return ended
        self.route.advance(position)
        hulls, still = self._moving_hulls(observed, t)
        if still:  # a sub-goal taken by an obstacle standing on it is moved (6.2.3)
            self.route.free_subgoal(self.static.with_sensed(still))
        search, spec, template = self._window_search(position, still,
                                                     self._stopping_distance(position, t))
        search.mark(hulls)
        cost = self._cost_to_go(spec, template, search, still)
        plan = search.plan(position, cost)
        if plan.safe_steps < search.steps and any(h.accel or h.unknown_speed for h in hulls):
            # nothing safe for the whole horizon under the grown prediction: a plan safe
            # for the whole horizon under the plain constant-velocity one, if there is
            search.mark([dataclasses.replace(h, accel=0.0, unknown_speed=0.0) for h in hulls])
            relaxed = search.plan(position, cost)
            if relaxed.safe_steps == search.steps:
                plan = relaxed
        waypoint = plan.waypoint if plan.safe_steps else search.flee(position, cost)
        if len(plan.cells) > 1 and tuple(plan.cells[1]) == search.cell_of(self.goal) and \
                math.dist(position, self.goal) <= self.speed_mps * self.period_s + 1e-9:
            waypoint = self.goal
        if waypoint != position and not self.static.checker.segment_free(position, waypoint):
            waypoint = position
        # a replan: the plan is not the last one continued (the robot drove its first move)
        points = [tuple(p) for p in plan.points]
        replanned = points[:-1] != self._last_plan[1:len(points)] or len(points) < 2
        self.replans += int(replanned)
        self._last_plan = points
        target = self.subgoals[self.index]
        self.local_path = [waypoint]
        status = "move" if waypoint != position else "wait"
        reason = "" if plan.safe_steps else "no step is predicted safe: fleeing"
        if status == "wait":
            reason = "waiting: no safe move now" if plan.safe_steps else \
                "no step is predicted safe and no move gains clearance"
        return Motion(waypoint, status, target, self.index, replanned=replanned,
                      local_path=points, reason=reason)

    def _moving_hulls(self, observed, t: float):
        """Each observation's C-space region with its estimated motion; and the polygons
        of those that stand still or are seen for the first time (they also enter the
        window's potentials and may move a sub-goal)."""
        hulls, still = [], []
        cap = self.config.prediction_max_accel_mps2
        for o in self.predictor.associate(observed, t):
            poly = np.asarray(o.polygon, dtype=float)
            v, accel = self.predictor.estimate(o.ident, poly.mean(axis=0), t, o.velocity)
            known = v is not None
            v = v if known else np.zeros(2)
            hull = MovingHull(cspace_support(poly, self.geometry.robot), v, min(accel, cap),
                              0.0 if known else self.speed_mps)
            hulls.append(hull)
            if float(np.linalg.norm(v)) <= 1e-6:  # standing, or not known yet to move
                still.append(poly)
        return hulls, still

    def _stopping_distance(self, position, t: float) -> float:
        """``v dt + v^2 / (2 a)`` for the robot's speed ``v`` over the last cycle (0 with
        no acceleration limit): how far it may be carried past where a plan stops or
        turns (one period before a new command takes effect, then braking)."""
        prev, self._previous = self._previous, (t, tuple(position))
        if not math.isfinite(self.accel_mps2) or prev is None or t <= prev[0]:
            return 0.0
        v = math.dist(position, prev[1]) / (t - prev[0])
        return v * self.period_s + v * v / (2.0 * self.accel_mps2)

    def _window_search(self, position, still, robot_margin: float = 0.0):
        """The window around the position, its reach over the horizon and the sub-goal,
        aligned with the global grid; the static map (and what stands still) filled."""
        geo, h = self.geometry, self.resolution
        tau = max(self.period_s, h / self.speed_mps)
        steps = max(1, math.ceil(self.config.prediction_horizon_s / tau))
        reach = self.speed_mps * tau * steps + self.window_margin
        target = self.subgoals[self.index]
        p = np.asarray(position, dtype=float)
        lo = np.maximum(np.minimum(p - reach, target), geo.lo)
        hi = np.minimum(np.maximum(p + reach, target), geo.hi)
        spec, template = self.static.window_fill(lo, hi, still)
        pad = spec.pad
        free = template[pad:-pad, pad:-pad] != OBSTACLE
        cells = max(1, int(math.floor(self.speed_mps * tau / h + 1e-9)))
        search = SpaceTimeSearch(spec.lo, h, free, position, steps, tau, cells,
                                 self.config.prediction_max_margin_m,
                                 robot_margin=robot_margin)
        return search, spec, template

    def _cost_to_go(self, spec, template, search, still) -> np.ndarray:
        """Wavefront potentials (6.2.2.1) to the sub-goal in the window, in moves, with a
        small Euclidean tie-break; the Euclidean distance alone where the wave does not
        reach (the sub-goal walled in by obstacles standing still)."""
        target = self.subgoals[self.index]
        xs, ys = spec.centers(0), spec.centers(1)
        euclid = np.hypot(xs[:, None] - target[0], ys[None, :] - target[1]) / self.resolution
        field_ = PotentialField(spec, self.directions, template, Potentials.WAVEFRONT)
        cell = spec.cell_of(target)
        if not search.free[cell]:
            return euclid
        field_.potentials(spec.flat(cell))
        pot = field_.potential_grid().astype(float)
        ok = (pot != OBSTACLE) & (pot < INFINITE)
        if not ok.any():
            return euclid
        return np.where(ok, pot + 1e-3 * euclid, 1e6 + euclid)
