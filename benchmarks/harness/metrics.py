"""Path metrics for scoring runs (units in the names).

Length, number of segments, certification (every segment passes the collision world's
exact swept check), clearance (fcl distance, sampled along the path), OMPL's smoothness
(``PathGeometric::smoothness``: the sum over interior vertices of the squared turning
angle divided by the mean adjacent segment length) and the total turning angle.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from potplan.globalmap.geometry import path_length

from ..world.collision import CollisionWorld
from ..world.poses import interpolate, state_path_length, travelled, turn_angle

__all__ = ["PathMetrics", "clearance_along", "path_length", "path_metrics", "smoothness",
           "turning_angle"]


@dataclass(frozen=True)
class PathMetrics:
    length_m: float  # the reference point's travel
    segments: int
    certified: bool
    clearance_min_m: float
    clearance_mean_m: float
    smoothness: float  # of the reference point's polyline
    turning_rad: float
    state_length: float = math.nan  # rotating robots: OMPL's length in the state space

    def to_dict(self) -> dict:
        return asdict(self)


def smoothness(states) -> float:
    """OMPL's smoothness of a polyline (0 for a straight path; larger is jerkier): for
    each vertex, the turn ``pi - acos`` of the triangle with its neighbours (law of
    cosines), as curvature ``2 angle / (a + b)`` squared, summed (one array pass)."""
    p = np.asarray(states, dtype=float)
    if len(p) < 3:
        return 0.0
    a = np.linalg.norm(p[1:-1] - p[:-2], axis=1)
    b = np.linalg.norm(p[2:] - p[1:-1], axis=1)
    c = np.linalg.norm(p[2:] - p[:-2], axis=1)
    ok = (a > 1e-12) & (b > 1e-12)
    a, b, c = a[ok], b[ok], c[ok]
    cos_v = (a * a + b * b - c * c) / (2.0 * a * b)
    inside = (cos_v >= -1.0) & (cos_v <= 1.0)
    angle = math.pi - np.arccos(cos_v[inside])
    k = 2.0 * angle / (a[inside] + b[inside])
    return float(np.sum(k * k))


def turning_angle(states) -> float:
    """Sum of the absolute heading changes between consecutive segments (radians)."""
    p = np.asarray(states, dtype=float)
    d = np.diff(p, axis=0)
    d = d[np.linalg.norm(d, axis=1) > 1e-12]
    if len(d) < 2:
        return 0.0
    u, v = d[:-1], d[1:]
    cos_v = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) *
                                           np.linalg.norm(v, axis=1))
    return float(np.sum(np.arccos(np.clip(cos_v, -1.0, 1.0))))


def clearance_along(world: CollisionWorld, states, step: float) -> tuple[float, float]:
    """(min, mean) clearance at points every ``step`` along the path (vertices included)."""
    p = np.asarray(states, dtype=float)
    seg = np.diff(p, axis=0)
    n = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / step)).astype(np.int64)
    which = np.repeat(np.arange(len(seg)), n)  # each sample's segment, k/n along it
    frac = (np.arange(len(which)) - np.repeat(np.cumsum(n) - n, n) + 1) / n[which]
    samples = np.vstack([p[:1], p[which] + seg[which] * frac[:, None]])
    many = getattr(world, "clearance_many", None)
    values = many(samples) if many is not None else np.array([world.clearance(q)
                                                               for q in samples])
    finite = values[np.isfinite(values)]
    if len(finite) == 0:
        return math.inf, math.inf
    return float(finite.min()), float(finite.mean())


def rigid_clearance_along(world, states, step: float) -> tuple[float, float]:
    """:func:`clearance_along` for a rotating robot: poses along OMPL's interpolation,
    spaced so that no body point moves more than ``step`` between two of them."""
    space, k = world.space, world.space.position_dim
    samples = [states[0]]
    for a, b in zip(states, states[1:]):
        sweep = math.dist(a[:k], b[:k]) + world.radius * turn_angle(space, a, b)
        n = max(1, int(math.ceil(sweep / step)))
        samples.extend(interpolate(space, a, b, j / n) for j in range(1, n + 1))
    values = np.array([world.clearance(q) for q in samples])
    finite = values[np.isfinite(values)]
    if len(finite) == 0:
        return math.inf, math.inf
    return float(finite.min()), float(finite.mean())


def path_metrics(world: CollisionWorld, states, clearance_step: float | None = None) -> PathMetrics:
    """All path metrics of one path in its scene's collision world (a rotating robot's
    length, smoothness and turning are its reference point's; ``state_length`` is the
    length in the state space's own metric, as OMPL measures it)."""
    states = [tuple(map(float, s)) for s in states]
    if clearance_step is None:
        clearance_step = max(float(np.max(world.hi - world.lo)) / 200, 1e-3)
    space = getattr(world, "space", None)
    if space is not None and space.rotates:
        k = space.position_dim
        points = [s[:k] for s in states]
        cmin, cmean = rigid_clearance_along(world, states, clearance_step)
        return PathMetrics(
            length_m=travelled(space, states), segments=max(0, len(states) - 1),
            certified=len(states) >= 2 and world.path_valid(states),
            clearance_min_m=cmin, clearance_mean_m=cmean, smoothness=smoothness(points),
            turning_rad=turning_angle(points), state_length=state_path_length(space, states))
    cmin, cmean = clearance_along(world, states, clearance_step)
    return PathMetrics(
        length_m=path_length(states),
        segments=max(0, len(states) - 1),
        certified=len(states) >= 2 and world.path_valid(states),
        clearance_min_m=cmin,
        clearance_mean_m=cmean,
        smoothness=smoothness(states),
        turning_rad=turning_angle(states),
    )
