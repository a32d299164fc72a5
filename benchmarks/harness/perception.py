"""The perception model of the execution loop: what a planner observes of moving obstacles.

:func:`observe` answers, for the robot at ``q`` at time ``t``, with the
:class:`potplan.problem.Observation` list its :class:`potplan.problem.Perception` model
allows.  ``SENSOR``: an obstacle is seen when some point of its polygon within
``max_range`` of the robot's reference point is in line of sight (the segment to it
crosses no static obstacle); candidate points are the vertices of the polygon's part
inside the range disc and its nearest point, so a sliver seen only between two
candidates can be missed (conservative toward "unseen").  ``ORACLE``: every obstacle,
with its velocity (a central difference of its trajectory over 1 ms).  2D only: 3D
scenes have no moving obstacles in the shipped sets, and in 3D every obstacle is
reported as by ``ORACLE`` without velocity.
"""

from __future__ import annotations

import time

import numpy as np
import shapely
from shapely.geometry import LineString, Point
from shapely.geometry import Polygon as ShapelyPolygon
from shapely.ops import nearest_points

from potplan.problem import Observation, Perception

_DT = 1e-3  # central difference for the oracle's velocities


class Observer:
    """Observations of a scene's moving obstacles under one perception model."""

    def __init__(self, scene, mode: Perception, max_range: float):
        self.scene = scene
        self.mode = Perception(mode)
        self.max_range = float(max_range)
        self._walls_built, self._walls = False, None
        self.spent_s = 0.0  # wall time spent simulating perception (not the planner's)

    def observe(self, q, t: float) -> list[Observation]:
        t0 = time.perf_counter()
        try:
            return self._observe(q, t)
        finally:
            self.spent_s += time.perf_counter() - t0

    def _observe(self, q, t: float) -> list[Observation]:
        out = []
        for k, mo in enumerate(self.scene.moving_obstacles):
            poly = np.asarray(mo.points_at(t), dtype=float)
            if self.mode is Perception.ORACLE:
                v = (mo.trajectory.position(t + _DT) - mo.trajectory.position(max(0.0, t - _DT)))
                v = v / (t + _DT - max(0.0, t - _DT))
                out.append(Observation(k, poly, np.asarray(v, dtype=float)))
            elif self.scene.dim != 2 or self.visible(q, poly):
                out.append(Observation(k, poly, None))
        return out

    def visible(self, q, poly: np.ndarray) -> bool:
        """Some point of ``poly`` within range and in line of sight from ``q``."""
        here = Point(float(q[0]), float(q[1]))
        shape = ShapelyPolygon(poly[:, :2])
        seen = shape.intersection(here.buffer(self.max_range, 64))
        if seen.is_empty:
            return False
        candidates = [nearest_points(seen, here)[0]]
        for geom in getattr(seen, "geoms", [seen]):
            boundary = getattr(geom, "exterior", None)
            if boundary is not None:
                candidates += [Point(c) for c in boundary.coords[:-1]]
        return any(self._clear(here, p) for p in candidates)

    def _walls_union(self):
        """The static obstacles as one shape (built on the first line-of-sight test)."""
        if not self._walls_built:
            statics = [ShapelyPolygon(p) for p in
                       self.scene.planning_geometry(moving=False).polygons()]
            self._walls = shapely.union_all(statics) if statics else None
            self._walls_built = True
        return self._walls

    def _clear(self, a: Point, b: Point) -> bool:
        walls = self._walls_union()
        if walls is None or a.distance(b) < 1e-12:
            return True
        sight = LineString([a, b])
        return not sight.crosses(walls) and not sight.within(walls)
