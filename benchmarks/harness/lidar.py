"""Moving obstacles as a planar laser scanner perceives them (``Perception.LIDAR``).

Each cycle :data:`RAYS` rays leave the robot's reference point evenly spaced over the
full circle, each stopped by the nearest edge of a static obstacle or of a moving
obstacle present at that time, within the sensor's ``max_range``: a moving obstacle
behind another (or behind a wall) is not seen, and of one that is seen only the part of
its outline the rays hit.  Each range gets Gaussian noise of the sensor's
``noise_sigma`` from the run's seed.  The robot knows the static map (the paper's global
map), so a ray whose range is shorter than the map alone gives on it (by 5 cm or three
noise sigmas) hit something the map does not have; neighbouring such rays whose hit points
lie within :data:`CLUSTER_GAP_M` of each other form one observation: the band from the hit
points to :data:`DEPTH_M` behind them along their rays (what the scan shows is occupied).
Observations carry no identity (``ident`` None: the planner associates them, e.g.
:meth:`potplan.localmap.ours.predict.MotionPredictor.associate`) and no velocity.  With
the sensor's ``latency_s`` the planner receives the scan taken that long before (none
before the first one is that old).  Scanning is perception time, not the planner's
compute.  In 3D the ``sensor`` model stands in (there is no planar scan).
"""

from __future__ import annotations

import collections
import math
import time

import numpy as np

from potplan.problem import Observation, Perception

#: rays per scan (a 1 degree resolution)
RAYS = 360
#: hit points farther apart than this start a new observation (m)
CLUSTER_GAP_M = 0.3
#: how deep behind the hit points an observation reaches (m)
DEPTH_M = 0.1


def edges(polygons) -> np.ndarray:
    """Rows (ax, ay, bx, by) of every edge of ``polygons`` (closed)."""
    rows = [np.hstack([p, np.roll(p, -1, axis=0)]) for p in
            (np.asarray(q, dtype=float)[:, :2] for q in polygons) if len(p) >= 2]
    return np.vstack(rows) if rows else np.zeros((0, 4))


def cast(q, directions: np.ndarray, segs: np.ndarray, max_range: float) -> np.ndarray:
    """Range along each direction to the nearest segment (``max_range``: nothing)."""
    out = np.full(len(directions), float(max_range))
    if not len(segs):
        return out
    a, ab = segs[:, :2] - np.asarray(q, float)[:2], segs[:, 2:] - segs[:, :2]
    dx, dy = directions[:, 0][:, None], directions[:, 1][:, None]
    denom = dx * ab[:, 1][None] - dy * ab[:, 0][None]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (a[:, 0][None] * ab[:, 1][None] - a[:, 1][None] * ab[:, 0][None]) / denom
        u = (a[:, 0][None] * dy - a[:, 1][None] * dx) / denom
    hit = (np.abs(denom) > 1e-12) & (s >= 0) & (u >= 0) & (u <= 1)
    s = np.where(hit, s, np.inf)
    return np.minimum(out, s.min(axis=1))


class LidarObserver:
    """See the module docstring; the loop reads :meth:`observe` and ``spent_s`` of it as
    of :class:`benchmarks.harness.perception.Observer`."""

    def __init__(self, scene, max_range: float, noise_sigma: float, latency_s: float,
                 seed: int):
        self.scene, self.mode, self.max_range = scene, Perception.LIDAR, float(max_range)
        self.spent_s = 0.0  # wall time spent simulating perception (not the planner's)
        self.misreads: dict[str, int] = {}
        angles = np.arange(RAYS) * (2 * math.pi / RAYS)
        self.directions = np.c_[np.cos(angles), np.sin(angles)]
        self.static = edges(scene.planning_geometry(moving=False).polygons())
        self.sigma = float(noise_sigma)
        self.tolerance = max(0.05, 3 * self.sigma)
        self.latency_s = float(latency_s)
        self.rng = np.random.default_rng([seed, 0x11DA])
        self._scans: collections.deque = collections.deque()

    def observe(self, q, t: float) -> list[Observation]:
        t0 = time.perf_counter()
        try:
            return self._observe(q, t)
        finally:
            self.spent_s += time.perf_counter() - t0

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
        walls = cast(q, self.directions, self.static, self.max_range)
        ranges = cast(q, self.directions, np.vstack([self.static, edges(near)]),
                      self.max_range)
        hit = ranges < self.max_range
        if self.sigma > 0:
            ranges = np.where(hit, np.maximum(0.0, ranges + self.rng.normal(
                0.0, self.sigma, len(ranges))), ranges)
        unexplained = hit & (ranges < walls - self.tolerance)
        return [Observation(None, band) for band in self._bands(q, ranges, unexplained)]

    def _bands(self, q, ranges, unexplained) -> list[np.ndarray]:
        idx = np.flatnonzero(unexplained)
        if not len(idx):
            return []
        points = np.asarray(q, float)[None, :2] + self.directions * ranges[:, None]
        # runs of neighbouring rays (around the circle) whose hits are close together
        groups, current = [], [idx[0]]
        for k in idx[1:]:
            prev = current[-1]
            if k == prev + 1 and np.linalg.norm(points[k] - points[prev]) <= CLUSTER_GAP_M:
                current.append(k)
            else:
                groups.append(current)
                current = [k]
        groups.append(current)
        if len(groups) > 1 and groups[0][0] == 0 and groups[-1][-1] == RAYS - 1 and \
                np.linalg.norm(points[0] - points[RAYS - 1]) <= CLUSTER_GAP_M:
            groups[0] = groups.pop() + groups[0]
        half = math.pi / RAYS
        out = []
        for g in groups:
            if len(g) == 1:  # one ray: the width of its step at that range
                k = g[0]
                a = math.atan2(self.directions[k, 1], self.directions[k, 0])
                ks = [a - half, a + half]
                dirs = np.c_[np.cos(ks), np.sin(ks)]
                near = np.asarray(q, float)[None, :2] + dirs * ranges[k]
            else:
                dirs, near = self.directions[g], points[g]
            far = near + dirs * DEPTH_M
            out.append(np.vstack([near, far[::-1]]))
        return out
