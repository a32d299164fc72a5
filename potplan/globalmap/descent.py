"""The paper's motion rule over the potentials (6.2.2.5), a planner mode beside A*.

The paper states it as forces: the robot moves to a neighbour of lower potential, pulled
by the goal (F_G), pushed by obstacles (F_O, never entered), by cells it already visited
(F_P) and by worse surroundings (F_S, neighbours of infinite or higher potential).
"""

from __future__ import annotations

import math

import numpy as np

from .grid import CellPath
from .potentials import UNREACHED, move_allowed


def descent(pot: np.ndarray, start: int, goal: int, offsets, lengths, tstart, tcells,
            w_visited: float = 0.5, w_surround: float = 0.25, max_steps: int | None = None,
            blocked=None, scale: int = 1):
    """The paper's motion rule: step to the best neighbour of lower potential.

    Each candidate neighbour ``n`` is scored ``potential(n) + w_visited * visits(n) +
    w_surround * worse(n)``, where ``visits`` counts earlier visits (F_P) and ``worse``
    is the fraction of ``n``'s neighbours with infinite potential or a potential above
    the current cell's (F_S); obstacles (F_O) are never entered and the goal's pull
    (F_G) is the potential itself, in cells (``potential / scale``: moves for the
    paper's wavefront).  Returns the path (a :class:`~potplan.globalmap.grid.CellPath`
    of (cell, direction) pairs), or None when the robot is stuck (no admissible
    neighbour) or exceeds ``max_steps`` (a loop).
    """
    if max_steps is None:
        max_steps = 4 * int(pot[start]) // scale + 16
    visits: dict[int, int] = {start: 1}
    path = [(start, -1)]
    c = start
    ndirs = len(offsets)
    for _ in range(max_steps):
        if c == goal or (goal < 0 and pot[c] == 0):
            return CellPath.of(path)
        best, best_d = math.inf, -1
        pc = int(pot[c])
        for d in range(ndirs):
            n = c + int(offsets[d])
            pn = int(pot[n])
            if pn < 0 or pn >= UNREACHED:
                continue
            if blocked is not None and (int(blocked[c]) >> d) & 1:
                continue
            if not move_allowed(pot, c, d, tstart, tcells):
                continue
            worse = 0
            for e in range(ndirs):
                pe = int(pot[n + int(offsets[e])])
                if pe < 0 or pe >= UNREACHED or pe > pc:
                    worse += 1
            score = pn / scale + w_visited * visits.get(n, 0) + w_surround * worse / ndirs
            if score < best or (score == best and lengths[d] < lengths[best_d]):
                best, best_d = score, d
        if best_d < 0:
            return None
        c += int(offsets[best_d])
        visits[c] = visits.get(c, 0) + 1
        path.append((c, best_d))
    return CellPath.of(path) if c == goal or (goal < 0 and pot[c] == 0) else None
