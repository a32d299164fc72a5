"""The perception model of the execution loop: what a planner observes of moving obstacles.

:meth:`Observer.observe` answers, for the robot at ``q`` at time ``t``, with the
:class:`potplan.problem.Observation` list its :class:`potplan.problem.Perception` model
allows.  ``SENSOR``: an obstacle is seen when some point of its polygon within
``max_range`` of the robot's reference point is in line of sight (the segment to it
crosses no static obstacle); candidate points are the vertices of the polygon's part
inside the range disc and its nearest point, so a sliver seen only between two
candidates can be missed (conservative toward "unseen").  ``ORACLE``: every obstacle,
with its velocity (a central difference of its trajectory over 1 ms).  ``SONAR``
(:class:`SonarObserver`): the scene's range sensor, misreadings and all, read at the
robot's position each cycle.  ``LIDAR`` (:class:`LidarObserver`,
:mod:`benchmarks.harness.lidar`): a planar scan, partial outlines,
occlusion, no identities, noise and latency.  2D only: 3D scenes have no moving
obstacles in the shipped sets, and in 3D every obstacle is reported as by ``ORACLE``
without velocity.
"""

from __future__ import annotations

import collections
import dataclasses
import math
import time

import numpy as np
import shapely
from shapely.geometry import LineString, Point
from shapely.geometry import Polygon as ShapelyPolygon
from shapely.ops import nearest_points

from baselines.sensor import PolygonCaster, RangeSensor
from potplan.problem import Observation, Perception, SensorConfig

from ..world.scene import MISREAD_RATES
from . import lidar

_DT = 1e-3  # central difference for the oracle's velocities


def make_observer(scene, mode: Perception, sensor: SensorConfig | None, seed: int):
    """The observer of ``scene`` under ``mode``; ``sensor`` (default: SensorConfig()) sets
    the range of SENSOR and is the sonar of SONAR, whose misreadings come from ``seed``."""
    sensor = sensor or SensorConfig()
    if Perception(mode) is Perception.SONAR and scene.dim == 2:
        return SonarObserver(scene, sensor, seed)
    if Perception(mode) is Perception.LIDAR:
        if scene.dim != 2:  # no planar scan in 3D: the sensor model stands in
            return Observer(scene, Perception.SENSOR, sensor.max_range)
        latency = scene.sensor.latency_s if scene.sensor is not None else 0.0
        return LidarObserver(scene, sensor.max_range, sensor.noise_sigma, latency, seed)
    return Observer(scene, mode, sensor.max_range)


class Observer:
    """Observations of a scene's moving obstacles under one perception model."""

    def __init__(self, scene, mode: Perception, max_range: float):
        self.scene = scene
        self.mode = Perception(mode)
        self.max_range = float(max_range)
        self._walls_built, self._walls = False, None
        self.spent_s = 0.0  # wall time spent simulating perception (not the planner's)
        self.misreads: dict[str, int] = {}

    def observe(self, q, t: float) -> list[Observation]:
        t0 = time.perf_counter()
        try:
            return self._observe(q, t)
        finally:
            self.spent_s += time.perf_counter() - t0

    def _observe(self, q, t: float) -> list[Observation]:
        out = []
        for k, mo in enumerate(self.scene.moving_obstacles):
            if not mo.present_at(t):
                continue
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


#: how deep behind an unexplained echo the sonar observer puts its obstacle (m)
ECHO_DEPTH_M = 0.1


class SonarObserver(Observer):
    """Moving obstacles as a sonar ring perceives them (``Perception.SONAR``).

    Each cycle the scene's :class:`~baselines.sensor.RangeSensor` reads from the robot's
    position (its first beam along the last direction of travel, toward the goal at
    first), against the static obstacles and the moving ones at time ``t``, with the
    scene's noise and misreadings from the run's seed.  The robot knows the static map
    (the paper's global map), so an echo the map explains (within ``tolerance`` of the
    range the map alone gives on that beam: 5 cm or three noise sigmas) is a wall seen
    again and observes nothing; an echo shorter than that is something the map does not
    have, observed as the part of the beam's cone from the echo's range to
    ``ECHO_DEPTH_M`` behind it.  A sonar tells no identities: each echo is a new
    observation (so motion prediction has nothing to track) and no velocity.  A dropout
    or a specular reflection off a moving obstacle hides it on that beam; a crosstalk
    ghost is an obstacle where there is none.  The simulated reading and this
    interpretation count as perception time, not the planner's compute.
    """

    def __init__(self, scene, sensor: SensorConfig, seed: int):
        super().__init__(scene, Perception.SONAR, sensor.max_range)
        statics = [np.asarray(p, float) for p in scene.planning_geometry(moving=False).polygons()]
        movers = scene.moving_obstacles
        self.sonar = RangeSensor(sensor, PolygonCaster(
            statics, lambda t: [m.points_at(t) for m in movers if m.present_at(t)]),
            np.random.default_rng([seed, 0x50AA]))
        faultless = dataclasses.replace(sensor, noise_sigma=0.0,
                                        **dict.fromkeys(MISREAD_RATES, 0.0))
        self.map_sonar = RangeSensor(faultless, PolygonCaster(statics), np.random.default_rng(0))
        self.tolerance = max(0.05, 3 * sensor.noise_sigma)
        self.half_width = math.radians(sensor.beam_width_deg) / 2
        self.misreads = self.sonar.misreads
        self._last, self._heading = None, None
        self._next_ident = 0

    def _observe(self, q, t: float) -> list[Observation]:
        heading = self._heading_at(q)
        reading = self.sonar.read(q, heading, t)
        expected = self.map_sonar.read(q, heading, t).ranges
        unexplained = reading.hits & (reading.ranges < expected - self.tolerance)
        out = []
        for angle, r in zip(reading.angles[unexplained], reading.ranges[unexplained]):
            out.append(Observation(self._next_ident, echo_patch(q, angle, r, self.half_width)))
            self._next_ident += 1
        return out

    def _heading_at(self, q) -> float:
        q = (float(q[0]), float(q[1]))
        if self._heading is None:
            g = self.scene.goal
            self._heading = math.atan2(g[1] - q[1], g[0] - q[0])
        elif self._last is not None and math.dist(self._last, q) > 1e-9:
            self._heading = math.atan2(q[1] - self._last[1], q[0] - self._last[0])
        self._last = q
        return self._heading


class LidarObserver(Observer):
    """Moving obstacles as a planar laser scanner perceives them (``Perception.LIDAR``;
    the model is described in :mod:`benchmarks.harness.lidar`)."""

    def __init__(self, scene, max_range: float, noise_sigma: float, latency_s: float,
                 seed: int):
        super().__init__(scene, Perception.LIDAR, max_range)
        angles = np.arange(lidar.RAYS) * (2 * math.pi / lidar.RAYS)
        self.directions = np.c_[np.cos(angles), np.sin(angles)]
        self.static = lidar.edges(scene.planning_geometry(moving=False).polygons())
        self.sigma = float(noise_sigma)
        self.tolerance = max(0.05, 3 * self.sigma)
        self.latency_s = float(latency_s)
        self.rng = np.random.default_rng([seed, 0x11DA])
        self._scans: collections.deque = collections.deque()

    def _observe(self, q, t: float) -> list[Observation]:
        self._scans.append((t, self.scan(q, t)))
        ready = None
        while self._scans and self._scans[0][0] <= t - self.latency_s + 1e-9:
            ready = self._scans.popleft()
        if ready is not None and self.latency_s > 0:
            self._scans.appendleft(ready)  # it stays the latest one old enough
        return ready[1] if ready is not None else []

    def scan(self, q, t: float) -> list[Observation]:
        """The observations of a scan from ``q`` at time ``t`` (no latency)."""
        movers = [m.points_at(t) for m in self.scene.moving_obstacles if m.present_at(t)]
        near = [p for p in movers
                if np.linalg.norm(np.asarray(p, float)[:, :2] - np.asarray(q)[:2],
                                  axis=1).min() <= self.max_range + 1.0]
        walls = lidar.cast(q, self.directions, self.static, self.max_range)
        ranges = np.minimum(walls, lidar.cast(q, self.directions, lidar.edges(near),
                                              self.max_range))
        hit = ranges < self.max_range
        if self.sigma > 0:
            ranges = np.where(hit, np.maximum(0.0, ranges + self.rng.normal(
                0.0, self.sigma, len(ranges))), ranges)
        unexplained = hit & (ranges < walls - self.tolerance)
        return [Observation(None, band)
                for band in lidar.bands(q, self.directions, ranges, unexplained)]


def echo_patch(q, angle: float, r: float, half_width: float,
               depth: float = ECHO_DEPTH_M) -> np.ndarray:
    """The part of a beam's cone (axis ``angle``, half-width ``half_width``) from range
    ``r`` to ``r + depth`` seen from ``q``: a polygon with three points on each arc.

    >>> echo_patch((0.0, 0.0), 0.0, 1.0, 0.1).round(3)[:3].tolist()
    [[0.995, -0.1], [1.0, 0.0], [0.995, 0.1]]
    """
    a = angle + np.array([-half_width, 0.0, half_width])
    near = np.c_[np.cos(a), np.sin(a)] * max(r, 1e-3)
    far = np.c_[np.cos(a[::-1]), np.sin(a[::-1])] * (max(r, 1e-3) + depth)
    return np.asarray(q, float)[None, :2] + np.vstack([near, far])
