"""What an exact wave (our extension, :mod:`potplan.globalmap.ours.exact_distance` and
:mod:`potplan.globalmap.ours.toward`) works out from its neighbourhood and grid alone, not
from the map: which moves need which neighbours free, which kernel runs, the potential
scale.  Kept once per neighbourhood and grid (a solve builds a wave per query, on the same
few), as :func:`wave_geometry`."""

from __future__ import annotations

import enum
import math

import numpy as np

from .bucket_ring import DISTANCE_LIMIT
from .unroll import MOVES, touched

_MASKS: dict[bytes, np.ndarray] = {}  # neighbour_masks by neighbourhood (a handful)


def memo(table: dict, key, compute):
    """``table[key]``, computed by ``compute()`` when missing (the table is emptied past
    64 entries: a process meets a handful of neighbourhoods and grids)."""
    value = table.get(key)
    if value is None:
        if len(table) > 64:
            table.clear()
        value = table[key] = compute()
    return value


def _memo(table: dict, compute, *arrays):
    """``compute(*arrays)``, kept in ``table`` by the arrays' bytes."""
    key = b"|".join(np.asarray(a, dtype=np.int64).tobytes() for a in arrays)
    return memo(table, key, lambda: compute(*arrays))


def neighbour_masks(offsets, tstart, tcells) -> np.ndarray:
    """Per move, the bitmask of the neighbours it needs free (its own end cell and each
    touched cell, by their index among ``offsets``); ``[-1]`` when some touched cell is
    no neighbour (16 directions and more) or there are more than 63 neighbours."""
    return _memo(_MASKS, _masks, offsets, tstart, tcells)


def _masks(offsets, tstart, tcells) -> np.ndarray:
    index = {int(o): k for k, o in enumerate(np.asarray(offsets).tolist())}
    if len(index) > 63:
        return np.array([-1], dtype=np.int64)
    need = np.zeros(len(index), dtype=np.int64)
    for d in range(len(index)):
        bits = 1 << d
        for t in tcells[tstart[d]:tstart[d + 1]]:
            if int(t) not in index:
                return np.array([-1], dtype=np.int64)
            bits |= 1 << index[int(t)]
        need[d] = bits
    return need


class Kernel(str, enum.Enum):
    """Which kernel a :class:`~potplan.globalmap.ours.exact_distance.DistanceWave` runs."""

    OCTILE = "octile"  #: the 2D 8-neighbourhood, written out (``exact_distance.octile_kernel``)
    MOVES26 = "26"  #: the 3D 26-neighbourhood, written out (``wave26.kernel26``)
    GENERAL = "general"  #: any neighbourhood (``exact_distance.bucket_kernel``)


_KINDS: dict[bytes, Kernel] = {}  # unrolled_kind by neighbourhood and grid (a handful)


def unrolled_kind(offsets, need, shape) -> Kernel:
    """OCTILE or MOVES26 when the neighbourhood is the full 2D or 3D one with its usual
    rule (a diagonal needs the orthogonal cells it passes: the faces, and in 3D the
    edges, of its segment), compared by the neighbour masks; else GENERAL."""
    return _memo(_KINDS, _unrolled_kind, offsets, need, shape)


def _unrolled_kind(offsets, need, shape) -> Kernel:
    offs = [int(o) for o in np.asarray(offsets).tolist()]
    if len(shape) == 2:
        row = int(shape[-1])
        moves = [(a, b, 0) for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)]
        flat = {m: m[0] * row + m[1] for m in moves}
        kind = Kernel.OCTILE
    elif len(shape) == 3:
        sx, sy = int(shape[1] * shape[2]), int(shape[2])
        moves = MOVES
        flat = {m: m[0] * sx + m[1] * sy + m[2] for m in moves}
        kind = Kernel.MOVES26
    else:
        return Kernel.GENERAL
    if sorted(offs) != sorted(flat.values()) or need[0] < 0:
        return Kernel.GENERAL
    index = {o: k for k, o in enumerate(offs)}
    for m in moves:
        want = sum(1 << index[flat[t]] for t in [m] + touched(m))
        if int(need[index[flat[m]]]) != want:
            return Kernel.GENERAL
    return kind


def distance_scale(lengths, shape) -> int:
    """Potential units per cell of a distance wave: the largest power of two
    (at most 2**20) for which a path four times the grid's perimeter in its longest
    moves still fits below DISTANCE_LIMIT (a longer one makes the wave start again at a
    sixteenth of the scale)."""
    longest = float(np.max(lengths)) * 4 * float(sum(shape))
    return int(2 ** max(0, min(20, math.floor(math.log2(DISTANCE_LIMIT / longest)))))


_GEOMETRY: dict[tuple, tuple] = {}  # wave_geometry by neighbourhood and grid (a handful)


def wave_geometry(offsets, tstart, tcells, lengths, shape) -> tuple:
    """What a wave works out from its neighbourhood and grid alone, once per pair (a
    solve builds a wave per query, on the same few): ``(need, lengths, scale, kernel,
    row, strides)``, with :func:`neighbour_masks`, the lengths as float64,
    :func:`distance_scale`, :func:`unrolled_kind`, the row length and the 3D plane and row
    strides.  The arrays are shared by every wave of the pair: never written."""
    return memo(_GEOMETRY, geometry_key(offsets, tstart, tcells, lengths, shape),
                lambda: _wave_geometry(offsets, tstart, tcells, lengths, shape))


def geometry_key(offsets, tstart, tcells, lengths, shape) -> tuple:
    """The key of a neighbourhood and grid in the tables kept per pair."""
    return (np.asarray(offsets, dtype=np.int64).tobytes(),
            np.asarray(tstart, dtype=np.int64).tobytes(),
            np.asarray(tcells, dtype=np.int64).tobytes(),
            np.asarray(lengths, dtype=np.float64).tobytes(), tuple(int(v) for v in shape))


def _wave_geometry(offsets, tstart, tcells, lengths, shape) -> tuple:
    shape = tuple(int(v) for v in shape)
    lengths = np.asarray(lengths, dtype=np.float64)
    need = neighbour_masks(offsets, tstart, tcells)
    strides = (shape[1] * shape[2], shape[2]) if len(shape) == 3 else ()
    return (need, lengths, distance_scale(lengths, shape), unrolled_kind(offsets, need, shape),
            shape[-1], strides)
