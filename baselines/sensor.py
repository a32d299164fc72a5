"""A simulated ultrasonic-like range sensor for the reactive baselines.

``beams`` beams evenly spaced around the robot (the first along its heading), each a
cone ``beam_width_deg`` wide, modelled by ``rays_per_beam`` rays across the cone; a
beam reports the nearest echo of its rays within ``max_range`` (or ``max_range`` when
nothing echoes), plus Gaussian noise of ``noise_sigma`` from the planner's own seeded
generator, clipped to ``[0, max_range]``.  Then each beam may misread, as sonars do
(:class:`~potplan.problem.SensorConfig`), each with its rate and from the same
generator: a *dropout* reads ``max_range`` (no echo); a *specular* reflection of a beam
that echoed reads uniformly between twice its range and ``max_range``; a *crosstalk*
ghost reads uniformly between 0 and the beam's range.  Every read draws the same
numbers whatever happens, so a run's readings depend on its seed and path only.  The
sensor sits at the robot's reference point and measures distance to the obstacles
themselves (not to the grown C-space).

Two ways to cast:

- :class:`PolygonCaster`: exact ray/edge intersection against the obstacles' polygons,
  static ones and moving ones at time ``t`` (the world the harness simulates);
- :class:`ValidityCaster`: with only an OMPL ``SpaceInformation``, step the robot along
  each ray with the validity checker; the reading is then the free travel of the
  robot's reference point along the ray plus the robot's radius, an estimate of the
  obstacle distance within one step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from potplan.problem import SensorConfig

__all__ = ["PolygonCaster", "RangeSensor", "Reading", "SensorConfig", "ValidityCaster"]


@dataclass
class Reading:
    """One scan: beam axis angles (world frame, radians), ranges, and which echoed."""

    angles: np.ndarray
    ranges: np.ndarray
    max_range: float

    @property
    def hits(self) -> np.ndarray:
        return self.ranges < self.max_range

    def points(self, q) -> np.ndarray:
        """World points of the echoes (rows only for beams that echoed)."""
        h = self.hits
        return np.asarray(q)[None, :2] + self.ranges[h, None] * np.c_[
            np.cos(self.angles[h]), np.sin(self.angles[h])]

    def nearest(self) -> tuple[float, float]:
        """(angle, range) of the closest echo (range = max_range if none)."""
        k = int(np.argmin(self.ranges))
        return float(self.angles[k]), float(self.ranges[k])

    def range_towards(self, angle: float, half_width: float) -> float:
        """Smallest range among beams whose axis is within ``half_width`` of ``angle``."""
        d = np.abs((self.angles - angle + math.pi) % (2 * math.pi) - math.pi)
        sel = d <= half_width
        return float(self.ranges[sel].min()) if sel.any() else self.max_range


class PolygonCaster:
    """Exact ray casting against polygons: static ones, plus moving ones at time t.

    Parameters
    ----------
    static : sequence of (n, 2) arrays
    moving_at : callable t -> sequence of (n, 2) arrays, optional
    """

    def __init__(self, static: Sequence = (), moving_at: Callable[[float], Sequence] | None = None):
        self._static = self._edges(static)
        self._moving_at = moving_at

    @staticmethod
    def _edges(polys) -> tuple[np.ndarray, np.ndarray]:
        a, b = [], []
        for p in polys:
            p = np.asarray(p, dtype=float)[:, :2]
            a.append(p)
            b.append(np.roll(p, -1, axis=0))
        if not a:
            return np.zeros((0, 2)), np.zeros((0, 2))
        return np.vstack(a), np.vstack(b)

    def edges_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        if self._moving_at is None:
            return self._static
        m0, m1 = self._edges(self._moving_at(t))
        return np.vstack([self._static[0], m0]), np.vstack([self._static[1], m1])

    def cast(self, origin, angles: np.ndarray, max_range: float, t: float = 0.0) -> np.ndarray:
        p0, p1 = self.edges_at(t)
        o = np.asarray(origin, dtype=float)[:2]
        out = np.full(len(angles), max_range)
        if len(p0) == 0:
            return out
        near = (np.minimum(p0, p1) <= o + max_range).all(axis=1) & \
               (np.maximum(p0, p1) >= o - max_range).all(axis=1)
        if not near.any():
            return out
        p0, p1 = p0[near], p1[near]
        u = np.c_[np.cos(angles), np.sin(angles)]  # (R, 2)
        e = p1 - p0  # (E, 2)
        w = p0 - o  # (E, 2)
        den = u[:, None, 0] * e[None, :, 1] - u[:, None, 1] * e[None, :, 0]  # (R, E)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (w[None, :, 0] * e[None, :, 1] - w[None, :, 1] * e[None, :, 0]) / den
            tt = (w[None, :, 0] * u[:, None, 1] - w[None, :, 1] * u[:, None, 0]) / den
        ok = (np.abs(den) > 1e-15) & (s >= 0) & (tt >= 0) & (tt <= 1)
        s = np.where(ok, s, np.inf)
        return np.minimum(out, s.min(axis=1))


class ValidityCaster:
    """Ray casting by stepping the robot along each ray with OMPL's validity checker."""

    def __init__(self, si, step: float, robot_radius: float = 0.0):
        self.si = si
        self.step = step
        self.robot_radius = robot_radius
        self._s = si.allocState()
        self.dim = si.getStateDimension()

    def cast(self, origin, angles, max_range: float, t: float = 0.0) -> np.ndarray:
        del t  # the validity checker knows one world only
        out = np.full(len(angles), max_range)
        n = int(math.ceil(max_range / self.step))
        for i, a in enumerate(angles):
            u = (math.cos(a), math.sin(a))
            for k in range(1, n + 1):
                d = k * self.step
                self._s[0] = origin[0] + d * u[0]
                self._s[1] = origin[1] + d * u[1]
                for j in range(2, self.dim):
                    self._s[j] = origin[j]
                if not (self.si.satisfiesBounds(self._s) and self.si.isValid(self._s)):
                    out[i] = min(max_range, d - self.step + self.robot_radius)
                    break
        return out


class RangeSensor:
    """The sensor: beam geometry, cone sampling, seeded noise.

    Examples
    --------
    >>> import numpy as np
    >>> wall = [np.array([[2.0, -5], [3, -5], [3, 5], [2, 5]])]
    >>> s = RangeSensor(SensorConfig(beams=4, beam_width_deg=1.0), PolygonCaster(wall),
    ...                 np.random.default_rng(0))
    >>> r = s.read((0.0, 0.0), heading=0.0)
    >>> r.ranges.round(3).tolist()
    [2.0, 2.0, 2.0, 2.0]
    >>> float(s.read((0.5, 0.0), 0.0).ranges[0].round(3))
    1.5
    """

    def __init__(self, config: SensorConfig, caster, rng: np.random.Generator):
        self.config = config
        self.caster = caster
        self.rng = rng
        self.reads = 0
        self.misreads = {"dropouts": 0, "speculars": 0, "ghosts": 0}
        c = config
        self._beam_offsets = 2 * math.pi * np.arange(c.beams) / c.beams
        w = math.radians(c.beam_width_deg)
        self._ray_offsets = np.linspace(-w / 2, w / 2, c.rays_per_beam) \
            if c.rays_per_beam > 1 else np.zeros(1)

    def read(self, q, heading: float = 0.0, t: float = 0.0) -> Reading:
        self.reads += 1
        c = self.config
        axes = heading + self._beam_offsets
        rays = (axes[:, None] + self._ray_offsets[None, :]).reshape(-1)
        d = self.caster.cast(q, rays, c.max_range, t).reshape(c.beams, -1).min(axis=1)
        if c.noise_sigma > 0:
            d = d + self.rng.normal(0.0, c.noise_sigma, d.shape)
        d = np.clip(d, 0.0, c.max_range)
        if c.misreads:
            d = self._misread(d)
        return Reading(axes % (2 * math.pi), d, c.max_range)

    def _misread(self, d: np.ndarray) -> np.ndarray:
        """The sonar's misreadings (module docstring), in a fixed order: dropout,
        specular reflection, crosstalk ghost."""
        c = self.config
        m = c.max_range
        u = self.rng.random((5, len(d)))  # d is np.clip's fresh array: changed in place
        drop = u[0] < c.dropout_rate
        d[drop] = m
        spec = (u[1] < c.specular_rate) & (d < m)
        lo = np.minimum(2 * d, m)
        d[spec] = (lo + u[2] * (m - lo))[spec]
        ghost = u[3] < c.crosstalk_rate
        d[ghost] = (u[4] * d)[ghost]
        self.misreads["dropouts"] += int(drop.sum())
        self.misreads["speculars"] += int(spec.sum())
        self.misreads["ghosts"] += int(ghost.sum())
        return d
