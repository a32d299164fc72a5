"""What the bucket kernels of the exact wave (our extension of the paper's wavefront,
6.2.2.1: :mod:`potplan.globalmap.ours.exact_distance`, :mod:`potplan.globalmap.ours.wave26`)
share: the entries' layout, the statuses, the checks made when a bucket becomes the
lowest, and the integer step costs of a neighbour set at a scale."""

from __future__ import annotations

import functools
import math

import numba
import numpy as np

from ..potentials import OBSTACLE, OUTSIDE

#: the largest distance a :class:`DistanceWave` stores (below the sentinels)
DISTANCE_LIMIT = 2**31 - 64

SETTLED, RUNNING, EXHAUSTED, GROW, OVERFLOW = 0, 1, 2, 3, 4
#: an entry of a bucket is ``distance << CELL_BITS | cell``: one int64
CELL_BITS = 32
CELL_MASK = (1 << CELL_BITS) - 1


@numba.njit(cache=True, _nrt=False)
def targets_settled(pot, targets, radius):
    """Every target is an obstacle, outside, or has a final potential below ``radius``."""
    if targets.shape[0] == 0:
        return False  # no targets: run the wave to completion
    for t in targets:
        v = pot[t]
        if v == OBSTACLE or v == OUTSIDE:
            continue
        if v >= radius:
            return False
    return True


@numba.njit(cache=True, inline="always")
def free_value(v):
    """Neither OBSTACLE (-1) nor OUTSIDE: one unsigned comparison."""
    return np.uint32(v) < np.uint32(OUTSIDE)


@numba.njit(cache=True, _nrt=False)
def bucket_start(pot, tails, b, sh, top, targets, done, last):
    """The checks made when bucket ``b`` becomes the lowest; returns (status, ``last``).

    EXHAUSTED (every bucket empty), OVERFLOW (a distance could pass DISTANCE_LIMIT),
    SETTLED (every target below the radius ``(b + 1) << sh``), else RUNNING.  A few
    targets (at most 8) are tested at every bucket, more only once ``done - last`` (the
    cells settled since the last test, returned updated) reaches their number, so the
    tests cost O(1) per settled cell."""
    if tails.max() == 0:
        return EXHAUSTED, last
    if ((b + 1) << sh) + top > DISTANCE_LIMIT:
        return OVERFLOW, last
    if targets.shape[0] > 8 and done - last < targets.shape[0]:
        return RUNNING, last
    if targets_settled(pot, targets, (b + 1) << sh):
        return SETTLED, done
    return RUNNING, done


@functools.lru_cache(maxsize=64)
def move_costs(lengths: tuple, scale: int) -> tuple[np.ndarray, int, tuple]:
    """(integer step costs, log2 of the unit move's cost, the unit, face-diagonal and
    body-diagonal costs) of moves of ``lengths`` at ``scale``; the same for every wave of
    a neighbourhood at a scale, so worked out once (a wave keeps a copy of the costs:
    a read-only array would be another type to the compiled kernels)."""
    lengths_ = np.asarray(lengths, dtype=np.float64)
    costs = np.floor(lengths_ * scale).astype(np.int64)
    width = int(costs.min())
    if width < 1:
        raise ValueError("every move needs a positive cost")
    # buckets one unit move wide, the width a power of two (it is: the scale is a power
    # of two and every unit move has length 1)
    shift = width.bit_length() - 1
    if 1 << shift != width:
        raise ValueError(f"the unit move's cost {width} is no power of two")
    # by move length (the written-out kernels' arguments; equal at scale 1)
    classes = tuple(int(costs[np.argmin(np.abs(lengths_ - math.sqrt(k)))]) for k in (1, 2, 3))
    return costs, shift, classes
