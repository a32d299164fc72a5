"""Poses of a rigid body and OMPL's interpolation between them (the judge's own, numpy).

A state of a rotating robot is ``(x, y, theta)`` in SE(2) and
``(x, y, z, qx, qy, qz, qw)`` in SE(3) (OMPL's quaternion order).  The certifier must
check the motion OMPL's planners mean by an edge, so :func:`interpolate` follows OMPL's
state spaces exactly: ``SE2StateSpace`` moves x and y linearly and theta along the
shorter arc at a constant rate (``SO2StateSpace::interpolate``); ``SE3StateSpace`` moves
the position linearly and the rotation by spherical linear interpolation along the
shorter great arc (``SO3StateSpace::interpolate``): a rotation about one fixed axis at a
constant rate.  Either way a point ``p`` of the body moves as ``c(t) + R(t) p`` with
``c`` linear in ``t`` and ``R`` turning at the constant rate ``|Δ|`` (the total turn), so
its acceleration is at most ``|p| Δ²`` (:func:`turn_angle`): the bound the certifier's
enclosure rests on (:mod:`benchmarks.world.rigid`).

``distance`` is OMPL's metric of the space: SE(2) ``|Δxy| + 0.5 |Δθ|`` (the SO(2)
subspace's weight in ``SE2StateSpace``), SE(3) ``|Δxyz| + |Δrotation|`` with the
rotation's distance ``acos(|<q1, q2>|)`` (``SO3StateSpace::distance``).
"""

from __future__ import annotations

import enum
import math

import numpy as np

#: SO(2)'s weight in OMPL's SE2StateSpace (its R^2 part weighs 1)
SE2_ANGLE_WEIGHT = 0.5


class Space(str, enum.Enum):
    """The state space of a scene's robot."""

    R2 = "R2"
    R3 = "R3"
    SE2 = "SE2"
    SE3 = "SE3"

    @property
    def position_dim(self) -> int:
        return 2 if self in (Space.R2, Space.SE2) else 3

    @property
    def state_len(self) -> int:
        return {"R2": 2, "R3": 3, "SE2": 3, "SE3": 7}[self.value]

    @property
    def rotates(self) -> bool:
        return self in (Space.SE2, Space.SE3)

    @classmethod
    def of(cls, dim: int, rotates: bool) -> Space:
        return {(2, False): cls.R2, (3, False): cls.R3, (2, True): cls.SE2,
                (3, True): cls.SE3}[(int(dim), bool(rotates))]


def wrap_angle(a: float) -> float:
    """``a`` in ``[-pi, pi)``, as OMPL's ``SO2StateSpace::enforceBounds`` keeps it."""
    return (float(a) + math.pi) % (2 * math.pi) - math.pi


def angle_diff(a: float, b: float) -> float:
    """The shorter signed turn from ``a`` to ``b`` (OMPL's SO(2) interpolation)."""
    d = float(b) - float(a)
    if abs(d) > math.pi:
        d -= math.copysign(2 * math.pi, d)
    return d


def quat_normalised(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q)


def rotation_2d(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def rotation_3d(q) -> np.ndarray:
    """The rotation matrix of the unit quaternion ``(qx, qy, qz, qw)``."""
    x, y, z, w = quat_normalised(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quat_from_axis_angle(axis, angle: float) -> tuple[float, float, float, float]:
    """``(qx, qy, qz, qw)`` of a turn by ``angle`` about ``axis`` (OMPL.app's
    ``start.axis.*`` and ``start.theta``)."""
    a = np.asarray(axis, dtype=float)
    n = np.linalg.norm(a)
    if n == 0 or angle == 0:
        return 0.0, 0.0, 0.0, 1.0
    a = a / n * math.sin(angle / 2)
    return float(a[0]), float(a[1]), float(a[2]), math.cos(angle / 2)


def _slerp(q0: np.ndarray, q1: np.ndarray, t: float) -> np.ndarray:
    dot = float(q0 @ q1)
    if dot < 0:  # the shorter arc: q and -q are one rotation
        q1, dot = -q1, -dot
    theta = math.acos(min(1.0, dot))
    if theta < 1e-12:
        return q0.copy()
    s = math.sin(theta)
    return (math.sin((1 - t) * theta) * q0 + math.sin(t * theta) * q1) / s


def interpolate(space: Space, a, b, t: float) -> tuple[float, ...]:
    """The state a fraction ``t`` along OMPL's motion from ``a`` to ``b``."""
    a, b = tuple(map(float, a)), tuple(map(float, b))
    if space is Space.SE2:
        return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]),
                wrap_angle(a[2] + t * angle_diff(a[2], b[2])))
    if space is Space.SE3:
        pa, pb = np.asarray(a[:3]), np.asarray(b[:3])
        q = _slerp(quat_normalised(a[3:]), quat_normalised(b[3:]), t)
        return (*map(float, pa + t * (pb - pa)), *map(float, q))
    pa, pb = np.asarray(a), np.asarray(b)
    return tuple(map(float, pa + t * (pb - pa)))


def turn_angle(space: Space, a, b) -> float:
    """The total rotation of OMPL's motion from ``a`` to ``b`` (radians; 0 for R^n)."""
    if space is Space.SE2:
        return abs(angle_diff(a[2], b[2]))
    if space is Space.SE3:
        dot = abs(float(quat_normalised(a[3:]) @ quat_normalised(b[3:])))
        return 2 * math.acos(min(1.0, dot))
    return 0.0


def distance(space: Space, a, b) -> float:
    """OMPL's distance between two states of ``space`` (see the module docstring)."""
    a, b = tuple(map(float, a)), tuple(map(float, b))
    if space is Space.SE2:
        return math.dist(a[:2], b[:2]) + SE2_ANGLE_WEIGHT * abs(angle_diff(a[2], b[2]))
    if space is Space.SE3:
        dot = abs(float(quat_normalised(a[3:]) @ quat_normalised(b[3:])))
        return math.dist(a[:3], b[:3]) + math.acos(min(1.0, dot))
    return math.dist(a, b)


def state_path_length(space: Space, states) -> float:
    """The path's length in its state space's metric (:func:`distance`)."""
    return float(sum(distance(space, a, b) for a, b in zip(states, states[1:])))


def travelled(space: Space, states) -> float:
    """The distance the robot's reference point travels along the path (metres)."""
    k = space.position_dim
    return float(sum(math.dist(a[:k], b[:k]) for a, b in zip(states, states[1:])))


def place(space: Space, points, state) -> np.ndarray:
    """The body's points (around its reference point) posed at ``state``."""
    p = np.asarray(points, dtype=float)
    if space is Space.SE2:
        return p @ rotation_2d(state[2]).T + np.asarray(state[:2], dtype=float)
    if space is Space.SE3:
        return p @ rotation_3d(state[3:]).T + np.asarray(state[:3], dtype=float)
    return p + np.asarray(state, dtype=float)
