"""Khatib's artificial potential field on sensed obstacles (paper reference [1]).

O. Khatib, "Real-time obstacle avoidance for manipulators and mobile robots", The
International Journal of Robotics Research 5(1), 1986.

The robot descends the sum of an attractive potential toward the goal and a repulsive
potential of every sensed obstacle point (the echoes of the range sensor):

- attractive: ``U_att = 1/2 k_att |q - g|^2`` within ``d_star`` of the goal, conic
  beyond it (the usual bound on the far-field force), so ``F_att = -k_att (q - g)`` or
  ``-k_att d_star (q - g) / |q - g|``;
- repulsive (Khatib's FIRAS function): ``U_rep = 1/2 eta (1/rho - 1/rho0)^2`` for an
  obstacle point at clearance ``rho <= rho0`` (distance minus the robot's radius), so
  ``F_rep = eta (1/rho - 1/rho0) / rho^2`` away from the point.

The robot steps along ``F = F_att + F_rep``.  Potential fields have local minima where
the forces cancel away from the goal; this implementation detects them and reports a
failure: a resultant force below ``min_force`` (a minimum), or no progress toward the
goal for ``stall_window`` steps (an oscillation or slow circling around a minimum).  It
never reports reaching a local minimum as success.  Gains are not fixed by Khatib's
paper; the defaults here suit a 10 m workspace with a 2 m sensor (an influence distance
``rho0`` of 0.5 m keeps goals 0.8 m from a wall reachable).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from potplan.problem import FailureCode

from .reactive import (
    Act,
    Controller,
    ControllerFailure,
    DriveConfig,
    ProgressMonitor,
    ReactivePlanner,
)


@dataclass(frozen=True)
class ApfConfig(DriveConfig):
    """APF parameters (plus :class:`~baselines.reactive.DriveConfig`).

    k_att : attractive gain.  d_star : radius of the quadratic well (m).
    eta : repulsive gain.  rho0 : influence distance of an obstacle (m).
    min_force : a resultant below this (away from the goal) is a local minimum.
    stall_window : steps without progress toward the goal before failing.
    """

    k_att: float = 1.0
    d_star: float = 2.0
    eta: float = 0.1
    rho0: float = 0.5
    min_force: float = 1e-3
    stall_window: int = 300

    def __post_init__(self):
        super().__post_init__()
        if min(self.k_att, self.d_star, self.eta, self.rho0) <= 0:
            raise ValueError("k_att, d_star, eta and rho0 must be > 0")


class ApfController(Controller):
    def __init__(self, start, goal, config: ApfConfig, rng, robot_radius, sensor):
        super().__init__(start, goal, config, rng, robot_radius, sensor)
        self.monitor = ProgressMonitor(goal, config.stall_window, config.step / 2)
        self.counters = {"min_force_seen": 0}

    def force(self, q, reading) -> np.ndarray:
        cfg = self.config
        q = np.asarray(q, dtype=float)
        g = np.asarray(self.goal, dtype=float)
        d = q - g
        dist = float(np.linalg.norm(d))
        f = -cfg.k_att * d if dist <= cfg.d_star else -cfg.k_att * cfg.d_star * d / dist
        pts = reading.points(q)
        if len(pts):
            v = q - pts
            r = np.linalg.norm(v, axis=1)
            rho = np.maximum(r - self.robot_radius, 1e-3)
            near = rho <= cfg.rho0
            mag = cfg.eta * (1 / rho[near] - 1 / cfg.rho0) / rho[near] ** 2
            f = f + (mag[:, None] * v[near] / r[near, None]).sum(axis=0)
        return f

    def act(self, q, heading, reading) -> Act:
        cfg = self.config
        f = self.force(q, reading)
        norm = float(np.linalg.norm(f))
        if norm < cfg.min_force:
            raise ControllerFailure(f"local minimum: the resultant force vanished "
                                    f"({norm:.2e}) {math.dist(q, self.goal):.2f} m from the goal",
                                    FailureCode.LOCAL_MINIMUM)
        if not self.monitor.update(q):
            raise ControllerFailure(f"local minimum: no progress toward the goal in "
                                    f"{cfg.stall_window} steps (oscillating)",
                                    FailureCode.LOCAL_MINIMUM)
        theta = math.atan2(f[1], f[0])
        return Act([theta], min(cfg.step, math.dist(q, self.goal)))


class ApfPlanner(ReactivePlanner):
    """Khatib (1986) artificial potential field on range-sensor echoes, as an OMPL planner.
    See the module docstring."""

    controller_class = ApfController
