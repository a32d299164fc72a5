"""The paper's local map for moving obstacles, as written (Gupta & Jaiswal 2013, 6.2.3):
sub-goals and windowed replanning on a snapshot of the obstacles.

The paper: on the way, the potentials are recomputed "considering the current node as
initial node and the next sub goal as the new goal node", so a node newly occupied by a
moving obstacle is dropped and the path to that sub-goal is redefined; a sub-goal made
unreachable is replaced by a free one between the previous and the next sub-goal; and
"if a change occurs in the global map then again A* is applied to find the most optimal
path between two sub-goals".

:class:`SnapshotLocalMap` does exactly that, each control cycle (the
:class:`potplan.localmap.protocol.LocalPlanner` protocol): the local potentials are
computed on a window grid spanning the current position and the current sub-goal (plus
a margin), with the static obstacles and the obstacles as observed now, all grown by
the robot's shape.  The local path is kept while the observed obstacles leave it free
and recomputed when they block it.  Each cycle's compute time is measured.
"""

from __future__ import annotations

import math

import numpy as np

from ..globalmap.findpath import find_path
from ..globalmap.pipeline import GeometryChecker, PlanningGeometry, PotentialField  # noqa: F401
from .protocol import Motion
from .subgoals import SubGoalLocalPlanner

__all__ = ["SnapshotLocalMap"]


class SnapshotLocalMap(SubGoalLocalPlanner):
    """Sub-goal local map of Gupta & Jaiswal (2013, Section 6.2.3), on the snapshot of
    the moving obstacles each cycle (``prediction_horizon_s = 0``: ``potplan-paper``).

    Takes the parameters of :class:`~potplan.localmap.subgoals.SubGoalLocalPlanner`.

    Examples
    --------
    >>> import numpy as np
    >>> robot = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    >>> lm = SnapshotLocalMap(PlanningGeometry((), robot, (0.0, 0.0), (10.0, 10.0)))
    >>> lm.plan_global((1.0, 1.0), (9.0, 1.0))
    True
    >>> m = lm.step((1.0, 1.0), [], 0.0)
    >>> m.status, len(lm.subgoals) >= 2
    ('move', True)
    """

    # -- one control cycle -------------------------------------------------------------------
    def _cycle(self, position, observed, t: float) -> Motion:
        return self._replan_around(position, [np.asarray(o.polygon, float) for o in observed])

    def _replan_around(self, position, sensed) -> Motion:
        """The paper's cycle against the obstacles ``sensed`` (point sets): keep the local
        path while it is free, else move the sub-goal if it is taken and plan the window
        to it again."""
        ended = self.route.ended(position)
        if ended is not None:
            return ended
        if self.route.advance(position):
            self.local_path = []
        checker = self.static.with_sensed(sensed)
        replanned = False
        if not self._local_path_free(position, checker):
            subgoal_index = self.route.free_subgoal(checker)
            if subgoal_index is None:
                return Motion(position, "wait", self.route.target, self.index,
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
        return Motion(waypoint, "move", self.route.target, self.index,
                      replanned=replanned, local_path=list(self.local_path))

    def _local_path_free(self, position, checker) -> bool:
        """The kept local path (waypoints ahead of the robot) is still free."""
        if not self.local_path:
            return False
        pts = [position] + list(self.local_path)
        return all(checker.segment_free(a, b) for a, b in zip(pts, pts[1:]))

    def _plan_window(self, position, subgoal, sensed, checker):
        """Potentials and A* on a window from the position to the sub-goal (6.2.3)."""
        geo = self.geometry
        lo = np.maximum(np.minimum(position, subgoal) - self.window_margin, geo.lo)
        hi = np.minimum(np.maximum(position, subgoal) + self.window_margin, geo.hi)
        spec, template = self.static.window_fill(lo, hi, sensed)
        field_ = PotentialField(spec, self.directions, template, self.config.potentials,
                                read_off=self.config.reads_off)
        h = self.resolution
        window_checker = _Windowed(checker, spec.lo,
                                   np.asarray(spec.lo) + np.asarray(spec.shape) * h)
        result = find_path(field_, position, subgoal, window_checker, mode=self.config.mode,
                           max_repairs=self.config.max_repairs)
        return result.path if result.solved else None

    def _next_waypoint(self, position):
        """The first local-path vertex ahead of the robot (dropping those it reached or
        passed: a robot on the segment after a vertex has passed that vertex)."""
        while len(self.local_path) > 1 and (
                math.dist(position, self.local_path[0]) <= 1e-9 or
                _on_segment(position, self.local_path[0], self.local_path[1])):
            self.local_path.pop(0)
        return tuple(self.local_path[0]) if self.local_path else position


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
