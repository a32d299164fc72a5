"""The local-planner protocol: what an execution loop calls each control cycle and reads.

A local planner (the paper's sub-goal map of 6.2.3, :mod:`potplan.localmap.snapshot`, or
one of our extensions in :mod:`potplan.localmap.ours`) is planned once over the static
map (:meth:`LocalPlanner.plan_global`), then asked every control cycle for the next
:class:`Motion` given the position, the moving obstacles observed now and the time
(:meth:`LocalPlanner.step`).  The loop (``benchmarks.harness.dynamic``) reads the few
attributes listed on :class:`LocalPlanner` and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from ..problem import Observation

__all__ = ["LocalPlanner", "Motion", "cycle_statistics", "observations"]


@dataclass
class Motion:
    """What the robot should do this control cycle.

    waypoint : the point to head for now (the next vertex of the local path); equal to
        the position when the robot must wait.
    status : "move", "wait" (no free path or sub-goal right now), "arrived", or
        "failed" (no global path at all).
    replanned : the local path was recomputed this cycle.
    compute_s : wall time spent in this call.
    """

    waypoint: tuple
    status: str
    subgoal: tuple | None = None
    subgoal_index: int = 0
    replanned: bool = False
    compute_s: float = 0.0
    local_path: list = field(default_factory=list)
    reason: str = ""


@runtime_checkable
class LocalPlanner(Protocol):
    """One local-planning method, as the execution loop uses it.

    Attributes the loop reads
    -------------------------
    subgoals : the sub-goals of the global path (after :meth:`plan_global`).
    local_path : the waypoints ahead of the robot after the last :meth:`step`.
    replans : local replans so far.
    global_reason : why :meth:`plan_global` found no path ('' when it did).
    follows_local_path : True when the loop may drive along ``local_path`` past the
        waypoint within one cycle; False when only the waypoint is a commitment (a plan
        over (cell, time step) is valid only at its own times).
    compute_s : the compute time of every :meth:`step` so far, in seconds.
    """

    subgoals: list
    local_path: list
    replans: int
    global_reason: str
    follows_local_path: bool
    compute_s: list

    def plan_global(self, start, goal) -> bool:
        """Plan over the static map and split the path into sub-goals; False: no path."""
        ...

    def step(self, position, observations, t: float = 0.0) -> Motion:
        """The motion for this cycle from ``position``, given the moving obstacles
        observed at time ``t`` (point sets or :class:`potplan.problem.Observation`)."""
        ...


def observations(sensed) -> list[Observation]:
    """Observations as given, point sets wrapped as anonymous ones (identity = index)."""
    return [o if isinstance(o, Observation) else Observation(k, np.asarray(o, float))
            for k, o in enumerate(sensed)]


def cycle_statistics(cycles, period: float | None = None) -> dict:
    """Compute time per control cycle: mean, p95 and max (s), and with ``period`` the
    fraction of cycles over it.  An empty list counts as one cycle of 0 s."""
    c = np.asarray(cycles, dtype=float) if len(cycles) else np.zeros(1)
    out = {"cycle_mean_s": float(c.mean()), "cycle_p95_s": float(np.percentile(c, 95)),
           "cycle_max_s": float(c.max())}
    if period is not None:
        out["over_period_fraction"] = float((c > period).mean())
    return out
