"""The planning grid and the neighbour sets given by the angle resolution (paper 6.2.1.1).

Cells are axis-aligned squares (cubes in 3D) of side ``resolution``; cell ``i`` along an
axis covers ``[lo + i*h, lo + (i+1)*h]`` and the robot's reference point stands at its
centre.  Arrays are stored with a border of ``pad`` cells on every side that hold the
"outside the workspace" potential (paper 6.2.2.1 (ii)), so the hot loops never test
bounds: a neighbour offset from any inside cell lands in the array.

The neighbour set follows the paper's angle resolution input: 90 degrees gives the four
axis directions, 45 degrees the eight of the Moore neighbourhood, 22.5 degrees sixteen,
and in general the primitive integer vectors of Chebyshev length at most ``r`` for the
smallest ``r`` with at least ``360 / angle`` of them.  In 3D the paper's six-direction
matrix (6.2.2.4), and 18 or 26.  A move is allowed only when every cell its segment
touches is free, so a diagonal needs both orthogonal cells free (no corner cutting).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache, cached_property, lru_cache

import numba
import numpy as np

__all__ = ["GridSpec", "Neighbourhood", "directions_for_angle", "neighbourhood"]


def _primitive_vectors_2d(r: int) -> list[tuple[int, int]]:
    out = []
    for dx in range(-r, r + 1):
        for dy in range(-r, r + 1):
            if (dx, dy) != (0, 0) and math.gcd(abs(dx), abs(dy)) == 1:
                out.append((dx, dy))
    return sorted(out, key=lambda v: math.atan2(v[1], v[0]))


def directions_for_angle(angle_deg: float, dim: int = 2) -> int:
    """Number of directions for an angle resolution (the paper's input (iv)).

    Examples
    --------
    >>> [directions_for_angle(a) for a in (90, 45, 22.5, 11.25)]
    [4, 8, 16, 32]
    """
    if not 0 < angle_deg <= 90:
        raise ValueError(f"angle resolution must be in (0, 90] degrees, got {angle_deg}")
    if dim == 3:
        return 6 if angle_deg >= 90 else 18 if angle_deg >= 60 else 26
    wanted = 360.0 / angle_deg
    if wanted <= 4 + 1e-9:
        return 4
    r = 1
    while len(_primitive_vectors_2d(r)) < wanted - 1e-9:
        r += 1
    return len(_primitive_vectors_2d(r))


def _touched_cells(v: tuple[int, ...]) -> list[tuple[int, ...]]:
    """Cells other than the two ends whose closed box the centre-to-centre segment meets.

    The segment from the origin to ``v`` meets the closed box of cell ``c`` when, for
    some ``t`` in [0, 1], ``|t*v_k - c_k| <= 1/2`` on every axis; the feasible ``t`` on
    each axis is an interval, and the box is touched when the intervals overlap.
    """
    dim = len(v)
    ranges = [range(min(0, x) - 1, max(0, x) + 2) for x in v]
    out = []
    for c in np.array(np.meshgrid(*ranges, indexing="ij")).reshape(dim, -1).T:
        c = tuple(int(x) for x in c)
        if c == (0,) * dim or c == tuple(v):
            continue
        lo, hi = 0.0, 1.0
        for k in range(dim):
            if v[k] == 0:
                if abs(c[k]) > 0.5:
                    lo, hi = 1.0, 0.0
                continue
            a, b = (c[k] - 0.5) / v[k], (c[k] + 0.5) / v[k]
            lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
        if lo <= hi + 1e-12:
            out.append(c)
    return out


@dataclass(frozen=True)
class Neighbourhood:
    """Moves of one neighbour set: integer offsets, step lengths, cells each must keep free."""

    offsets: tuple[tuple[int, ...], ...]
    lengths: tuple[float, ...]
    touched: tuple[tuple[tuple[int, ...], ...], ...]

    @cached_property
    def radius(self) -> int:
        return max(max(abs(x) for x in v) for v in self.offsets)

    @cached_property
    def reverse(self) -> tuple[int, ...]:
        """The index of each move's opposite."""
        return tuple(self.offsets.index(tuple(-x for x in v)) for v in self.offsets)

    @property
    def size(self) -> int:
        return len(self.offsets)


@cache
def neighbourhood(directions: int, dim: int = 2) -> Neighbourhood:
    """The neighbour set with ``directions`` moves in ``dim`` dimensions.

    Examples
    --------
    >>> n = neighbourhood(8)
    >>> n.size, round(max(n.lengths), 6), n.touched[n.offsets.index((1, 1))]
    (8, 1.414214, ((0, 1), (1, 0)))
    >>> neighbourhood(6, 3).offsets[:3]
    ((0, 0, 1), (0, 1, 0), (1, 0, 0))
    """
    if dim == 2:
        if directions == 4:
            vecs = [(1, 0), (0, 1), (-1, 0), (0, -1)]
        else:
            r = 1
            while len(_primitive_vectors_2d(r)) < directions:
                r += 1
            vecs = _primitive_vectors_2d(r)
            if len(vecs) != directions:
                raise ValueError(f"no 2D neighbour set with {directions} directions; use 4, "
                                 "8, 16, 32, 48, ... (see directions_for_angle)")
    elif dim == 3:
        # the paper's matrix (6.2.2.4): +z, +y, +x, -z, -y, -x
        six = [(0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 0, -1), (0, -1, 0), (-1, 0, 0)]
        if directions == 6:
            vecs = six
        elif directions in (18, 26):
            rest = [(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1)
                    if (x, y, z) != (0, 0, 0) and (x, y, z) not in six]
            k = 2 if directions == 18 else 3
            vecs = six + [v for v in rest if sum(map(abs, v)) <= k]
        else:
            raise ValueError(f"3D neighbour sets have 6, 18 or 26 directions, not {directions}")
    else:
        raise ValueError(f"dim must be 2 or 3, got {dim}")
    return Neighbourhood(
        offsets=tuple(vecs),
        lengths=tuple(math.sqrt(sum(x * x for x in v)) for v in vecs),
        touched=tuple(tuple(_touched_cells(v)) for v in vecs),
    )


class CellPath(Sequence):
    """A path over a grid: its flat cells and the move (direction index) entering each,
    -1 at the start, as two int64 arrays (``cells``, ``moves``); as a sequence, the
    ``(cell, move)`` pairs.  What the searches return (A*, the read-off, the descent),
    so that a caller can take the arrays without a pair per cell.

    >>> p = CellPath(np.array([5, 6, 16]), np.array([-1, 0, 2]))
    >>> len(p), p[1], list(p) == [(5, -1), (6, 0), (16, 2)]
    (3, (6, 0), True)
    """

    __slots__ = ("cells", "moves")

    def __init__(self, cells: np.ndarray, moves: np.ndarray):
        self.cells = np.asarray(cells, dtype=np.int64)
        self.moves = np.asarray(moves, dtype=np.int64)

    @classmethod
    def of(cls, pairs) -> CellPath:
        """The path of a list of ``(cell, move)`` pairs."""
        arr = np.asarray(list(pairs), dtype=np.int64).reshape(-1, 2)
        return cls(arr[:, 0].copy(), arr[:, 1].copy())

    def __len__(self) -> int:
        return self.cells.shape[0]

    def __getitem__(self, i):
        if isinstance(i, slice):
            return CellPath(self.cells[i], self.moves[i])
        return int(self.cells[i]), int(self.moves[i])

    def __iter__(self):
        return zip(self.cells.tolist(), self.moves.tolist())

    def __eq__(self, other) -> bool:
        if isinstance(other, CellPath):
            return np.array_equal(self.cells, other.cells) and \
                np.array_equal(self.moves, other.moves)
        return isinstance(other, Sequence) and list(self) == list(other)

    __hash__ = None

    def __repr__(self) -> str:
        return f"CellPath({list(self)!r})"


def move_steps(offsets, strides, shape) -> np.ndarray:
    """The flat ``offsets`` as coordinate steps (moves, 3), read off around the grid's
    centre cell (the padding is at least a move wide, so no step wraps); a read-only
    array, kept per neighbourhood and grid (a solve asks twice: the wave and A*)."""
    return _move_steps(tuple(np.asarray(offsets).tolist()),
                       tuple(int(s) for s in np.asarray(strides).tolist()),
                       tuple(int(p) for p in np.asarray(shape).tolist()))


@lru_cache(maxsize=64)
def _move_steps(offsets: tuple, strides: tuple, shape: tuple) -> np.ndarray:
    centre = [p // 2 for p in shape]
    flat = sum(x * s for x, s in zip(centre, strides))
    out = np.zeros((len(offsets), 3), dtype=np.int64)
    for d, off in enumerate(offsets):
        n = flat + off
        out[d, :len(shape)] = [(n // s) % p - x for s, p, x in zip(strides, shape, centre)]
    out.setflags(write=False)
    return out


@lru_cache(maxsize=64)
def _offsets_flat(strides: tuple, offsets: tuple) -> np.ndarray:
    return np.array([sum(o * s for o, s in zip(v, strides)) for v in offsets], dtype=np.int64)


@lru_cache(maxsize=64)
def _touched_flat(strides: tuple, touched: tuple) -> tuple[np.ndarray, np.ndarray]:
    starts = [0]
    flat = []
    for cells in touched:
        flat.extend(sum(o * s for o, s in zip(c, strides)) for c in cells)
        starts.append(len(flat))
    return np.array(starts, dtype=np.int64), np.array(flat, dtype=np.int64)


@dataclass(frozen=True)
class GridSpec:
    """Geometry of a padded planning grid.

    lo : lower corner of the workspace (world units).
    resolution : cell side.
    shape : number of cells inside the workspace along each axis.
    pad : border cells on every side (at least the neighbourhood radius).
    """

    lo: tuple[float, ...]
    resolution: float
    shape: tuple[int, ...]
    pad: int

    @classmethod
    def covering(cls, lo, hi, resolution: float, pad: int) -> GridSpec:
        """The grid of cells of side ``resolution`` covering the box ``[lo, hi]``.

        The last cell may extend past ``hi``; its centre is kept only if inside.
        """
        lo = tuple(float(x) for x in lo)
        ext = np.asarray(hi, dtype=float) - np.asarray(lo)
        shape = tuple(max(1, int(math.floor(e / resolution + 1e-9))) for e in ext)
        return cls(lo, float(resolution), shape, pad)

    @property
    def dim(self) -> int:
        return len(self.shape)

    @cached_property
    def padded_shape(self) -> tuple[int, ...]:
        return tuple(s + 2 * self.pad for s in self.shape)

    @cached_property
    def cells(self) -> int:
        return math.prod(int(s) for s in self.shape)

    @cached_property
    def strides(self) -> tuple[int, ...]:
        """Flat-index step per axis in the padded array (C order)."""
        ps = self.padded_shape
        out = []
        for k in range(self.dim):
            out.append(math.prod(ps[k + 1:]))
        return tuple(out)

    def centers(self, axis: int) -> np.ndarray:
        """World coordinates of the cell centres along one axis (inside cells only)."""
        return self.lo[axis] + (np.arange(self.shape[axis]) + 0.5) * self.resolution

    def cell_of(self, q) -> tuple[int, ...]:
        """Index (unpadded) of the cell containing world point ``q`` (clamped inside)."""
        return tuple(min(self.shape[k] - 1, max(0, int(math.floor(
            (q[k] - self.lo[k]) / self.resolution)))) for k in range(self.dim))

    def center_of(self, cell) -> tuple[float, ...]:
        return tuple(self.lo[k] + (cell[k] + 0.5) * self.resolution for k in range(self.dim))

    def flat(self, cell) -> int:
        """Flat index in the padded array of an unpadded cell index."""
        return int(sum((c + self.pad) * s for c, s in zip(cell, self.strides)))

    def centers_of_flat(self, indices) -> np.ndarray:
        """World centres (n, dim) of padded flat indices (vectorised ``center_of(unflat)``,
        one compiled call: a path's cells are read per query)."""
        return _centres_of(np.asarray(indices, dtype=np.int64).reshape(-1),
                           np.asarray(self.padded_shape, dtype=np.int64),
                           np.asarray(self.lo, dtype=float), self.pad, float(self.resolution))

    def unflat(self, index: int) -> tuple[int, ...]:
        out = []
        for s in self.strides:
            out.append(index // s - self.pad)
            index %= s
        return tuple(out)

    def offsets_flat(self, nb: Neighbourhood) -> np.ndarray:
        """The moves as flat offsets (a copy of what is worked out once per grid and set)."""
        return _offsets_flat(self.strides, nb.offsets).copy()

    def touched_flat(self, nb: Neighbourhood) -> tuple[np.ndarray, np.ndarray]:
        """CSR arrays (start, flat offsets) of the cells each move must keep free (copies
        of what is worked out once per grid and neighbour set)."""
        starts, flat = _touched_flat(self.strides, nb.touched)
        return starts.copy(), flat.copy()


@numba.njit(cache=True)
def _centres_of(cells, shape, lo, pad, res):
    """:meth:`GridSpec.centers_of_flat`: per cell, per axis ``lo + (index - pad + 0.5) *
    res`` (the index read off the flat one from the last axis)."""
    dim = shape.shape[0]
    out = np.empty((cells.shape[0], dim))
    for i in range(cells.shape[0]):
        c = cells[i]
        for k in range(dim - 1, -1, -1):
            out[i, k] = lo[k] + ((c % shape[k] - pad) + 0.5) * res
            c //= shape[k]
    return out
