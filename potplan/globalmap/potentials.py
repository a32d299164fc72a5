"""Wavefront potentials from the goal (paper 6.2.2.1 and 6.2.2.4).

Two kinds (:class:`Potentials`): the paper's integer wavefront (:class:`Wavefront`, the
number of moves from the goal) and, our extension and the default of the planner, the
exact length of the shortest allowed path to the goal
(:class:`potplan.globalmap.ours.exact_distance.DistanceWave`).  Both are
a wave from the goal that assigns every reached cell its potential in increasing order
"from the goal to the start", as the paper describes.

The paper's assumptions, in order: every point inside the area starts at "infinity"
(a finite but very large value); points outside the area are infinity; points inside an
obstacle are -1; the goal is 0; every other point gets a potential "in increasing order
from the goal to the start".  The potential of a cell here is the number of moves of
the chosen neighbour set from the goal (a breadth-first wavefront), so the robot always
finds a neighbour of lower potential on its way to the goal.

Two sentinels keep the two kinds of infinity apart, because only in-bounds cells may be
reached: :data:`OUTSIDE` (the padding around the workspace) and :data:`UNREACHED` (an
in-bounds cell no wave has reached).  Both count as infinite potential (at least
:data:`INFINITE`).

The wave is computed by a compiled kernel that can stop after a budget of cells and
resume, so the OMPL planner can poll its termination condition between slices.
"""

from __future__ import annotations

import enum
import math

import numba
import numpy as np

OBSTACLE = np.int32(-1)
OUTSIDE = np.int32(2**31 - 1)
UNREACHED = np.int32(2**31 - 2)
#: smallest value that means "infinite potential"
INFINITE = UNREACHED
#: the radius of a complete wave: no cap on the potentials A* reads
#: (potplan.globalmap.ours.exact_distance)
NO_RADIUS = 2**62


class Potentials(enum.Enum):
    """What a cell's potential counts (``PotentialAStarConfig.potentials``)."""

    #: our extension (default): the length of the shortest allowed path to the goal, in
    #: units of 1/scale cell (:class:`potplan.globalmap.ours.exact_distance.DistanceWave`); A* on
    #: it expands
    #: essentially only the path's cells, and the wave may stop once the start is settled
    EXACT = "exact"
    #: the paper's wavefront (6.2.2.1): the number of moves to the goal (:class:`Wavefront`)
    WAVEFRONT = "wavefront"


class WaveOrder(enum.Enum):
    """The order in which the exact wave settles cells (``PotentialAStarConfig.wave_order``;
    the paper's wavefront is always breadth-first)."""

    #: by distance to the goal (:class:`potplan.globalmap.ours.exact_distance.DistanceWave`):
    #: every cell nearer than the query's start
    DISTANCE = "distance"
    #: by distance plus a bound of the distance to the query's start (our extension,
    #: :class:`potplan.globalmap.ours.toward.TowardWave`): A* from the goal
    TOWARD = "toward"
    #: TOWARD in 3D and with the 2D 8 moves (its ring kernel), else DISTANCE (measured:
    #: ``benchmarks/perf/potplan_grid.py``, ``potplan_scenes.py``)
    AUTO = "auto"

    def resolve(self, dim: int, directions: int = 8) -> WaveOrder:
        """DISTANCE or TOWARD for a grid of ``dim`` dimensions and that many moves."""
        if self is WaveOrder.AUTO:
            toward = dim == 3 or directions == 8
            return WaveOrder.TOWARD if toward else WaveOrder.DISTANCE
        return self


def new_potential_array(padded_shape, pad: int) -> np.ndarray:
    """All cells inside the workspace at UNREACHED, the padding at OUTSIDE (6.2.2.1)."""
    pot = np.full(padded_shape, OUTSIDE, dtype=np.int32)
    inner = tuple(slice(pad, s - pad) for s in padded_shape)
    pot[inner] = UNREACHED
    return pot


@numba.njit(cache=True, _nrt=False)
def move_allowed(pot, c, d, tstart, tcells):
    """No corner cutting: every cell the move's segment touches must be in free space."""
    for t in range(tstart[d], tstart[d + 1]):
        v = pot[c + tcells[t]]
        if v == OBSTACLE or v == OUTSIDE:
            return False
    return True


#: kinds of :func:`toward_bound` (the first entry of its ``toward`` array)
NO_BOUND, OCTILE_BOUND, MOVES26_BOUND, EUCLID_BOUND = 0, 1, 2, 3
#: ``toward`` of no target: :func:`toward_bound` is 0 everywhere
NO_TOWARD = np.zeros(8, dtype=np.int64)


@numba.njit(cache=True, _nrt=False)
def toward_bound(c, toward, strides, pshape):
    """A consistent lower bound, in integer potential units, of the length of an allowed
    path from flat cell ``c`` to the target cell of ``toward``, less a slack: ``toward``
    is ``[kind, slack, c1, c2, c3, x0, x1, x2]`` (the costs of the unit, face-diagonal
    and body-diagonal moves, the target's padded coordinates).

    OCTILE_BOUND (2D 8 moves) and MOVES26_BOUND (3D 26 moves) are the free-space path
    lengths with those integer costs (``lo c2 + (hi - lo) c1``;
    ``lo c3 + (mid - lo) c2 + (hi - mid) c1`` over the sorted coordinate differences):
    obstacles only lengthen a path, and one move changes a free-space distance by at
    most its cost, so the bound is consistent.  EUCLID_BOUND (any neighbour set) is
    ``floor(euclidean * (c1 - 1))`` with ``c1`` the unit move's cost: every move of
    length ``L >= 1`` costs ``floor(L c1) >= L (c1 - 1)``.  The bound less ``slack``
    (at least 0) is consistent too.  NO_BOUND: 0."""
    if toward[0] == NO_BOUND:
        return np.int64(0)
    a, b, e = target_offset(c, toward, strides, pshape)
    return bound_of_offset(a, b, e, toward)


@numba.njit(cache=True, inline="always")
def target_offset(c, toward, strides, pshape):
    """Flat cell ``c``'s coordinates less those of the target of ``toward`` (``e`` 0 in
    2D)."""
    a = b = e = np.int64(0)
    for k in range(strides.shape[0]):
        d = (c // strides[k]) % pshape[k] - toward[5 + k]
        if k == 0:
            a = d
        elif k == 1:
            b = d
        else:
            e = d
    return a, b, e


@numba.njit(cache=True, inline="always")
def bound_of_offset(a, b, e, toward):
    """:func:`toward_bound` of a cell ``(a, b, e)`` away from the target (``e`` 0 in 2D)."""
    kind = toward[0]
    a, b, e = abs(a), abs(b), abs(e)
    if kind == NO_BOUND:
        return np.int64(0)
    if kind == OCTILE_BOUND:
        lo, hi = min(a, b), max(a, b)
        h = lo * toward[3] + (hi - lo) * toward[2]
    elif kind == MOVES26_BOUND:
        lo, hi = min(a, b, e), max(a, b, e)
        mid = a + b + e - lo - hi
        h = lo * toward[4] + (mid - lo) * toward[3] + (hi - mid) * toward[2]
    else:
        h = np.int64(math.floor(math.sqrt(float(a * a + b * b + e * e)) * float(toward[2] - 1)))
    return max(h - toward[1], np.int64(0))


@numba.njit(cache=True, _nrt=False)
def wavefront_kernel(pot, queue, head, tail, offsets, tstart, tcells, budget):
    """Breadth-first wave over the flat potential array; returns (head, tail).

    ``queue[head:tail]`` holds cells whose neighbours are still to be assigned.  Stops
    after ``budget`` cells were expanded (resume with the returned head and tail).
    """
    ndirs = offsets.shape[0]
    done = 0
    while head < tail and done < budget:
        c = queue[head]
        head += 1
        done += 1
        p = pot[c] + 1
        for d in range(ndirs):
            n = c + offsets[d]
            if pot[n] != UNREACHED:  # obstacle, outside, or already assigned
                continue
            if not move_allowed(pot, c, d, tstart, tcells):
                continue
            pot[n] = p
            queue[tail] = n
            tail += 1
    return head, tail


class Wavefront:
    """A resumable wavefront from one goal cell over a flat potential array.

    Parameters
    ----------
    pot : ndarray of int32, flat
        Obstacles at -1, padding at OUTSIDE, every other cell at UNREACHED.  Written in
        place.
    goal : int or sequence of int
        Flat index of the goal cell, or of several goal cells (each must be UNREACHED,
        i.e. free and in bounds); every goal cell starts at potential 0.
    offsets, tstart, tcells : ndarray of int64
        Flat neighbour offsets and the CSR list of cells each move must keep free.

    Examples
    --------
    >>> from potplan.globalmap.grid import GridSpec, neighbourhood
    >>> g = GridSpec((0.0, 0.0), 1.0, (5, 1), pad=1)
    >>> nb = neighbourhood(4)
    >>> pot = new_potential_array(g.padded_shape, 1).reshape(-1)
    >>> w = Wavefront(pot, g.flat((0, 0)), g.offsets_flat(nb), *g.touched_flat(nb))
    >>> w.run()
    True
    >>> pot.reshape(g.padded_shape)[1:-1, 1].tolist()
    [0, 1, 2, 3, 4]
    """

    def __init__(self, pot: np.ndarray, goal: int, offsets, tstart, tcells):
        self.pot = pot
        self.offsets, self.tstart, self.tcells = offsets, tstart, tcells
        goals = np.unique(np.atleast_1d(np.asarray(goal, dtype=np.int64)))
        self.queue = np.empty(pot.size, dtype=np.int32)
        self.queue[:len(goals)] = goals
        pot[goals] = 0
        self.head, self.tail = 0, len(goals)

    @property
    def done(self) -> bool:
        return self.head >= self.tail

    def step(self, budget: int = 1 << 18) -> bool:
        """Expand up to ``budget`` cells; True when the wave is complete."""
        self.head, self.tail = wavefront_kernel(self.pot, self.queue, self.head, self.tail,
                                                self.offsets, self.tstart, self.tcells, budget)
        if self.done:
            self.queue = None  # release the queue's memory as soon as the wave is done
        return self.done

    def run(self, should_stop=None, budget: int = 1 << 18) -> bool:
        """Run to completion, calling ``should_stop()`` between slices; False if stopped."""
        while not self.step(budget):
            if should_stop is not None and should_stop():
                return False
        return True

    @property
    def expanded(self) -> int:
        return self.head
