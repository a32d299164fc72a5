"""What the local map tells the robot each control cycle (:class:`Motion`)."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Motion"]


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
