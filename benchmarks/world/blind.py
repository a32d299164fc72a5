"""Does a dynamic scene need avoidance?  The blind robot's drive (the control).

A blind robot drives the static map's exact shortest path (the visibility-graph
reference of :mod:`benchmarks.world.reference`) at full speed from t = 0 and ignores
every moving obstacle.  If no moving obstacle hits it before it reaches the goal, the
scene tests nothing about avoidance: it is a *control*.  :func:`blind_drive` certifies
that drive in steps of ``step_s`` with the exact swept test against the moving obstacles'
own motion (:meth:`CollisionWorld.moving_segment_valid`; the static map is not asked:
the reference path touches the C-space obstacles by construction).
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
    """The blind robot's drive (2D scenes with moving obstacles)."""
    path = [np.asarray(p, dtype=float) for p in reference(scene).path]
    if len(path) < 2:
        return BlindDrive(None, math.inf)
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
