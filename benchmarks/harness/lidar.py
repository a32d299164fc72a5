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

This module is the scan's geometry (:func:`cast`, :func:`bands`); the observer that runs
it each cycle is :class:`benchmarks.harness.perception.LidarObserver`.
"""

from __future__ import annotations

import math

import numpy as np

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


def bands(q, directions: np.ndarray, ranges: np.ndarray, unexplained) -> list[np.ndarray]:
    """The observations of a scan: runs of neighbouring ``unexplained`` rays whose hits
    lie within :data:`CLUSTER_GAP_M` of each other (around the circle), each the band from
    its hit points to :data:`DEPTH_M` behind them; a run of one ray is its step's width."""
    idx = np.flatnonzero(unexplained)
    if not len(idx):
        return []
    points = np.asarray(q, float)[None, :2] + directions * ranges[:, None]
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
            a = math.atan2(directions[k, 1], directions[k, 0])
            ks = [a - half, a + half]
            dirs = np.c_[np.cos(ks), np.sin(ks)]
            near = np.asarray(q, float)[None, :2] + dirs * ranges[k]
        else:
            dirs, near = directions[g], points[g]
        far = near + dirs * DEPTH_M
        out.append(np.vstack([near, far[::-1]]))
    return out
