"""Does a dynamic scene need avoidance?  The blind robot's drive (the control).

A blind robot drives the static map's exact shortest path (the visibility-graph
reference of :mod:`benchmarks.world.reference`) at full speed from t = 0 and ignores
every moving obstacle.  If no moving obstacle hits it before it reaches the goal, the
scene tests nothing about avoidance: it is a *control*.  :func:`blind_drive` certifies
that drive in steps of ``step_s`` with the exact swept test against the moving obstacles'
own motion (:meth:`CollisionWorld.moving_segment_valid`; the static map is not asked:
the reference path touches the C-space obstacles by construction).

A scene whose agents react (``agents:``, :mod:`benchmarks.world.agents`) is simulated
along the way: every control period of ``step_s`` the agents take their Social Force step
reacting to the blind robot's position and velocity, as they do to a planner's robot in
the execution loop, and the robot's drive over that period is certified against the
motion just simulated.  Agents that step aside for a blind robot make the scene a
control too: it then tests nothing a blind robot could not do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .collision import CollisionWorld
from .reference import reference
from .scene import Scene


@dataclass(frozen=True)
class BlindDrive:
    """hit_s : the start of the first step in which a moving obstacle hits the blind
    robot (None: it arrives unhit at ``arrival_s``, the scene is a control).
    arrival_s : when the blind robot reaches the goal (inf: no static path)."""

    hit_s: float | None
    arrival_s: float

    @property
    def control(self) -> bool:
        return self.hit_s is None and math.isfinite(self.arrival_s)

    def describe(self) -> str:
        if not math.isfinite(self.arrival_s):
            return "no static path for a blind robot"
        if self.hit_s is None:
            return (f"a blind robot on the static shortest path arrives unhit at "
                    f"{self.arrival_s:.1f} s (a control: no avoidance needed)")
        return f"a blind robot on the static shortest path is hit at {self.hit_s:.1f} s"


def blind_drive(scene: Scene, speed: float = 1.0, step_s: float = 0.1) -> BlindDrive:
    """The blind robot's drive (2D scenes with moving obstacles or agents)."""
    path = [np.asarray(p, dtype=float) for p in reference(scene).path]
    if len(path) < 2:
        return BlindDrive(None, math.inf)
    if scene.agents:
        return _blind_among_agents(scene, path, speed, step_s)
    world = CollisionWorld(scene)
    t = 0.0
    for a, b in zip(path, path[1:]):
        length = float(np.linalg.norm(b - a))
        steps = max(1, math.ceil(length / (speed * step_s) - 1e-9))
        for k in range(steps):
            q0, q1 = a + (b - a) * (k / steps), a + (b - a) * ((k + 1) / steps)
            dt = length / steps / speed
            if not world.moving_segment_valid(q0, q1, t, t + dt):
                return BlindDrive(t, t + (length * (steps - k) / steps) / speed)
            t += dt
    return BlindDrive(None, t)


def _blind_among_agents(scene: Scene, path, speed: float, dt: float) -> BlindDrive:
    """The blind drive with the agents simulated every period (module docstring)."""
    from .agents import live_crowd

    live, crowd = live_crowd(scene)
    world = CollisionWorld(live)
    knots = np.cumsum([0.0] + [float(np.linalg.norm(b - a)) for a, b in zip(path, path[1:])])
    arrival = float(knots[-1]) / speed
    q, v, t = path[0], np.zeros(2), 0.0
    while t < arrival - 1e-12:
        t1 = min(t + dt, arrival)
        crowd.advance(t1 - t, q, v)
        pts = _along(path, knots, speed * t, speed * t1)
        tau = t
        for a, b in zip(pts, pts[1:]):
            d = float(np.linalg.norm(b - a)) / speed
            if d > 0 and not world.moving_segment_valid(a, b, tau, tau + d):
                return BlindDrive(t, arrival)
            tau += d
        v = (pts[-1] - q) / (t1 - t)
        q, t = pts[-1], t1
    return BlindDrive(None, arrival)


def _along(path, knots: np.ndarray, s0: float, s1: float) -> list[np.ndarray]:
    """The polyline ``path`` from arc length ``s0`` to ``s1`` (its vertices between)."""
    def at(s):
        k = min(int(np.searchsorted(knots, s, side="right")) - 1, len(path) - 2)
        f = (s - knots[k]) / max(knots[k + 1] - knots[k], 1e-18)
        return path[k] + (path[k + 1] - path[k]) * min(1.0, max(0.0, f))
    inner = [path[k] for k in range(len(path)) if s0 < knots[k] < s1]
    return [at(s0), *inner, at(s1)]
