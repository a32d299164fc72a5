"""Following a polyline for one control cycle (the execution loop's drivers of the
planners that answer with a path: potplan's local maps, the OMPL replanners)."""

from __future__ import annotations

import math

import numpy as np


def advance(q, target, dist):
    q, target = np.asarray(q, float), np.asarray(target, float)
    d = float(np.linalg.norm(target - q))
    if d <= dist:
        return tuple(target), dist - d
    return tuple(q + (target - q) * (dist / d)), 0.0


class Follower:
    """Moves along a polyline at a speed; returns the polyline driven."""

    def __init__(self, path):
        self.path = [tuple(p) for p in path]

    def move(self, q, dist) -> list[tuple]:
        pts = [tuple(q)]
        while self.path and dist > 0:
            if math.dist(pts[-1], self.path[0]) <= 1e-12:
                self.path.pop(0)
                continue
            nxt, dist = advance(pts[-1], self.path[0], dist)
            pts.append(nxt)
        return pts

    def ahead(self, q, length):
        pts, acc = [tuple(q)], 0.0
        for p in self.path:
            acc += math.dist(pts[-1], p)
            pts.append(p)
            if acc >= length:
                break
        return pts


def from_here(q, pts) -> list:
    """``pts`` without the leading points behind ``q`` (a path that starts at the centre
    of the robot's cell would have it turn back to it: under the robot model a needless
    stop)."""
    pts = [tuple(p) for p in pts]
    here = np.asarray(q, dtype=float)
    while len(pts) > 1 and float(np.dot(np.asarray(pts[0]) - here,
                                        np.asarray(pts[1]) - np.asarray(pts[0]))) < 0:
        pts.pop(0)
    return pts


def beyond(route, end) -> list:
    """The global path after ``end`` when ``end`` is the sub-goal being driven to and not
    the goal: a cycle that reaches a sub-goal drives on along the route (the next cycle's
    local map starts there) instead of stopping at it."""
    if not route.subgoals or route.index >= len(route.subgoals) - 1 or \
            math.dist(end, route.target) > 1e-9 or not route.global_path:
        return []
    path = [tuple(p) for p in route.global_path]
    k = min(range(len(path)), key=lambda i: math.dist(path[i], end))
    return path[k + 1:]
