"""One robot model for every planner of the execution loop (ours: the loop's rule, so
that no planner is bound by limits the others are spared).

Each control cycle a planner answers with the polyline it wants driven during the cycle
(:mod:`benchmarks.harness.dynamic`).  The loop executes it under one model, the same for
every planner, whatever its kind:

- **speed**: the driven polyline is at most ``max_speed_mps * dt`` long; a longer
  command is cut there;
- **acceleration**: the cycle's velocity -- its net displacement over the period,
  ``v_k = (q_{k+1} - q_k) / dt`` -- differs from the previous cycle's by at most
  ``max_accel_mps2 * dt`` (the average acceleration over a control period, the way the
  dynamic window of Fox, Burgard & Thrun 1997, Sec. 2.3, discretises the limit, here as a
  disc of velocity changes for a holonomic robot).  A command beyond it is *clamped*,
  the same way for all: the robot drives ``v_{k-1} + a dt (v_cmd - v_{k-1}) /
  |v_cmd - v_{k-1}|`` (then cut to the speed limit) in a straight line for the period,
  not the planner's polyline.  A clamped drive that passes through the goal ends there
  (the robot reaches the goal; the run is over);
- **within a cycle** the robot moves along the driven polyline at constant speed, its
  length over the period (a slow command is a slow drive, not a fast one and a stop);
  a drive of length zero is standing still.

The robot starts at rest.  Default acceleration limit 2.5 m/s^2: the default
``acc_lim_x`` of ROS's DWB local planner (Nav2).  Every planner is told the limits: the
speed through its own configuration, the acceleration as the loop's model (DWA, the only
planner here whose method models acceleration, plans with it; potplan's local maps, the
RRTs and the reactive controllers plan kinematically and are clamped when they ask for
more).  Weaker than a dynamic model: bends *within* one cycle are not charged (only the
net displacement is), so a polyline may turn a corner within one period without slowing;
the space-time oracle the arrival ratio is measured against has no acceleration limit
(its arrival time is a lower bound).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: m/s^2: ROS DWB's default acc_lim_x
DEFAULT_ACCEL = 2.5


@dataclass(frozen=True)
class RobotModel:
    """max_speed_mps : speed limit.  max_accel_mps2 : limit of the change of the cycle
    velocity per second (see the module docstring)."""

    max_speed_mps: float = 1.0
    max_accel_mps2: float = DEFAULT_ACCEL

    def __post_init__(self):
        if not (self.max_speed_mps > 0 and self.max_accel_mps2 > 0):
            raise ValueError("max_speed_mps and max_accel_mps2 must be > 0")


class RobotMotion:
    """The robot's velocity across cycles and the execution of each command."""

    def __init__(self, model: RobotModel, period_s: float, dim: int):
        self.model = model
        self.dt = float(period_s)
        self.velocity = np.zeros(dim)
        self.clamped = 0  # cycles whose command was beyond the model

    def execute(self, pts, goal) -> list[tuple]:
        """The polyline the robot drives for the command ``pts`` (from the current
        position ``pts[0]``); updates the velocity."""
        pts = cut_to_length(pts, self.model.max_speed_mps * self.dt)
        q = np.asarray(pts[0], dtype=float)
        v_cmd = (np.asarray(pts[-1], dtype=float) - q) / self.dt
        change = v_cmd - self.velocity
        reach = self.model.max_accel_mps2 * self.dt
        norm = float(np.linalg.norm(change))
        if norm <= reach * (1 + 1e-9) + 1e-12:
            self.velocity = v_cmd
            return pts
        self.clamped += 1
        v = self.velocity + change * (reach / norm)
        speed = float(np.linalg.norm(v))
        if speed > self.model.max_speed_mps:
            v *= self.model.max_speed_mps / speed
        self.velocity = v
        return _through_goal(q, q + v * self.dt, np.asarray(goal, dtype=float))

    def cycle_speed(self, pts) -> float:
        """The constant speed the driven polyline ``pts`` is driven at over the period."""
        return polyline_length(pts) / self.dt


def polyline_length(pts) -> float:
    return float(sum(math.dist(a, b) for a, b in zip(pts, pts[1:])))


def cut_to_length(pts, length: float) -> list[tuple]:
    """``pts`` up to ``length`` along it (not :class:`~benchmarks.harness.follow.Follower`:
    its arithmetic rounds differently, and a noisy reactive drive, e.g. bug2 in
    noisy/dynamic-one-crosser-misreads0.3, amplifies 1e-15 m into another result)."""
    out, left = [tuple(map(float, pts[0]))], length
    for a, b in zip(pts, pts[1:]):
        d = math.dist(a, b)
        if d <= 1e-12:
            continue
        if d >= left - 1e-12:
            f = min(1.0, left / d)
            out.append(tuple(float(x + (y - x) * f) for x, y in zip(a, b)))
            return out
        out.append(tuple(map(float, b)))
        left -= d
    return out


def _through_goal(a: np.ndarray, b: np.ndarray, goal: np.ndarray, tol: float = 1e-6):
    """``[a, b]``, or ``[a, goal]`` when the segment passes within ``tol`` of the goal."""
    d = b - a
    n2 = float(d @ d)
    f = 0.0 if n2 <= 0 else min(1.0, max(0.0, float((goal - a) @ d) / n2))
    if float(np.linalg.norm(a + f * d - goal)) <= tol and f > 0:
        return [tuple(map(float, a)), tuple(map(float, goal))]
    return [tuple(map(float, a)), tuple(map(float, b))]
