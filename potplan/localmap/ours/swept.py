"""The swept-region local map: the paper's local map planning around where the moving
obstacles may be over a horizon.  Our extension, not in the paper (``potplan-swept``).

The paper's local map (6.2.3, :class:`potplan.localmap.snapshot.SnapshotLocalMap`)
plans on a snapshot of the moving obstacles and so drives into the place an obstacle is
about to take.  :class:`SweptRegionLocalMap` runs the same cycle (sub-goals, their
relocation, the window A*) with each observed obstacle replaced by the region it may
sweep over ``prediction_horizon_s`` (:class:`potplan.localmap.ours.predict.MotionPredictor`);
when the robot stands inside such a region it first steps out of it, toward the sub-goal
where it can, instead of waiting there.
"""

from __future__ import annotations

import math

import numpy as np

from ..protocol import Motion
from ..snapshot import SnapshotLocalMap
from .predict import MotionPredictor

__all__ = ["SweptRegionLocalMap"]


class SweptRegionLocalMap(SnapshotLocalMap):
    """The paper's sub-goal cycle against the obstacles' swept regions (ours; 2D and 3D).

    Takes the parameters of :class:`~potplan.localmap.snapshot.SnapshotLocalMap`; the
    horizon is ``config.prediction_horizon_s`` (> 0).
    """

    def __init__(self, geometry, config=None, **kwargs):
        super().__init__(geometry, config, **kwargs)
        if not self.config.prediction_horizon_s > 0:
            raise ValueError("the swept-region local map needs prediction_horizon_s > 0")
        self.predictor = MotionPredictor(self.config.prediction_horizon_s)

    def _cycle(self, position, observed, t: float) -> Motion:
        now = [np.asarray(o.polygon, float) for o in observed]
        predicted = self.predictor.regions(observed, t)
        return self._escape(position, predicted, now) or \
            self._replan_around(position, predicted)

    def _escape(self, position, predicted, now) -> Motion | None:
        """A step out of the predicted regions when the robot stands inside one: the free
        candidate nearest the sub-goal among 16 directions at 1, 2 and 4 robot radii,
        reached by a segment that is free of the obstacles as they are now."""
        if not predicted or not self.subgoals:
            return None
        safe = self.static.with_sensed(predicted)
        if safe.state_free(position):
            return None
        current = self.static.with_sensed(now)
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
