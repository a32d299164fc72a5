"""Motion prediction for the sub-goal local map: our extension, not in the paper.

The paper's local map (6.2.3) recomputes the local potentials "with the current
obstacles": it plans on a snapshot and so drives into the place a moving obstacle is
about to take.  :class:`MotionPredictor` estimates each observed obstacle's velocity from
its successive observations (or takes the velocity the perception model gives) and
replaces the obstacle by the region it sweeps over the prediction horizon: the convex
hull of its outline now and shifted by ``velocity * horizon`` (a superset of the swept
region for a translating obstacle; for a non-convex outline a further superset).  The
local map treats that region as occupied, so it replans when the region blocks the local
path, and steps out of it when the robot stands inside it.  An obstacle seen for the first
time has no velocity estimate yet and is taken as it is (one cycle of the paper's
snapshot behaviour).

Observations without identities (``ident`` None: a perception that, like a real scanner,
does not tell which obstacle it saw) are first associated with the obstacles seen before
(:meth:`MotionPredictor.associate`): greedy nearest-neighbour matching of centroids to
where each earlier obstacle is predicted now, within a gate of :data:`GATE_M` plus
:data:`GATE_SPEED_MPS` times the time since it was seen; an unmatched observation starts
a new track.  A track unseen for :data:`TRACK_MEMORY_S` is forgotten.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from ...globalmap.geometry import convex_hull_2d

#: association gate: a fixed part (the outline's centroid moves as its visible part does)
GATE_M = 0.5
#: and the fastest a tracked obstacle is taken to move (m/s)
GATE_SPEED_MPS = 2.5
#: how long an unseen track is remembered (s)
TRACK_MEMORY_S = 1.0
#: identities given to tracks of anonymous observations start here
FIRST_TRACK = 1 << 30


class MotionPredictor:
    """Swept regions of observed obstacles over ``horizon_s`` (see the module docstring).

    Examples
    --------
    >>> from potplan.problem import Observation
    >>> sq = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> p = MotionPredictor(2.0)
    >>> _ = p.regions([Observation(7, sq)], 0.0)             # first sight: as it is
    >>> (region,) = p.regions([Observation(7, sq + [0.5, 0])], 1.0)  # 0.5 m/s along x
    >>> float(region[:, 0].max())                            # 1.5 now, +1 m over 2 s
    2.5
    """

    def __init__(self, horizon_s: float):
        if horizon_s < 0:
            raise ValueError("horizon_s must be >= 0")
        self.horizon_s = float(horizon_s)
        self._last: dict[int, tuple[float, np.ndarray, np.ndarray | None]] = {}
        self._accel: dict[int, float] = {}
        self._tracks = itertools.count(FIRST_TRACK)

    def associate(self, observations, t: float) -> list:
        """The observations with an identity each: the given ones kept, anonymous ones
        matched to earlier tracks (see the module docstring) or given new ones."""
        anonymous = [k for k, o in enumerate(observations) if o.ident is None]
        if not anonymous:
            return list(observations)
        for ident in [i for i, last in self._last.items()
                      if i >= FIRST_TRACK and t - last[0] > TRACK_MEMORY_S]:
            self._last.pop(ident)
            self._accel.pop(ident, None)
        tracks = [(i, last) for i, last in self._last.items() if i >= FIRST_TRACK]
        centroids = [np.asarray(observations[k].polygon, float)[:, :2].mean(axis=0)
                     for k in anonymous]
        pairs = []
        for a, c in enumerate(centroids):
            for i, (t0, c0, v0) in tracks:
                ahead = c0[:2] + (v0[:2] if v0 is not None else 0.0) * (t - t0)
                d = float(np.linalg.norm(c - ahead))
                if d <= GATE_M + GATE_SPEED_MPS * max(t - t0, 0.0):
                    pairs.append((d, a, i))
        given: dict[int, int] = {}
        used = set()
        for _, a, i in sorted(pairs):
            if a not in given and i not in used:
                given[a] = i
                used.add(i)
        out = list(observations)
        for a, k in enumerate(anonymous):
            ident = given.get(a)
            if ident is None:  # a new track, known from now on (its velocity at next sight)
                ident = next(self._tracks)
                self._last[ident] = (t, centroids[a], None)
            out[k] = dataclasses.replace(observations[k], ident=ident)
        return out

    def velocity(self, ident: int, centroid: np.ndarray, t: float, given=None) -> np.ndarray:
        """The obstacle's velocity: the perception's, else the change of its centroid
        since its last observation, else zero (first sight)."""
        v, _ = self.estimate(ident, centroid, t, given)
        return v if v is not None else np.zeros_like(centroid)

    def estimate(self, ident: int, centroid: np.ndarray, t: float, given=None):
        """(velocity or None at first sight, acceleration bound): the velocity as in
        :meth:`velocity`; the acceleration is the largest change of velocity per second
        seen between successive observations, decaying by half a second later (an
        obstacle that turned once is not predicted badly for ever)."""
        last = self._last.get(ident)
        if given is not None:
            v = np.asarray(given, dtype=float)
        elif last is None or t <= last[0]:
            v = None if last is None else last[2]
        else:
            v = (centroid - last[1]) / (t - last[0])
        accel = self._accel.get(ident, 0.0)
        if last is not None and v is not None and last[2] is not None and t > last[0]:
            change = float(np.linalg.norm(v - last[2])) / (t - last[0])
            accel = max(change, accel * 0.5 ** ((t - last[0]) / 0.5))
        self._accel[ident] = accel
        self._last[ident] = (t, centroid, v)
        return v, accel

    def regions(self, observations, t: float) -> list[np.ndarray]:
        """The region each observed obstacle may take within the horizon."""
        out = []
        for o in self.associate(observations, t):
            poly = np.asarray(o.polygon, dtype=float)
            v = self.velocity(o.ident, poly.mean(axis=0), t, o.velocity)
            shift = v * self.horizon_s
            if float(np.linalg.norm(shift)) < 1e-9:
                out.append(poly)
            elif poly.shape[1] == 2:
                out.append(convex_hull_2d(np.vstack([poly, poly + shift])))
            else:
                out.append(np.vstack([poly, poly + shift]))  # 3D: a point set, hulled later
        return out
