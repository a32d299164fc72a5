"""The shortest path read off exact potentials (ours: potplan.globalmap.ours.readoff).

Written from its definition: from a settled start, every step is an allowed move (no
corner cutting) whose integer cost is exactly the drop in potential, the walk ends at
the goal, and so its length is A*'s on the same potentials; ties go to the cell nearest
the straight start-goal line; a forbidden move that leaves no such step hands the query
to A*; the planner reads off only exact potentials and not when it smooths.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from potplan import PotentialField
from potplan.globalmap.potentials import OBSTACLE, OUTSIDE, Potentials, WaveOrder


def _length(field, path) -> float:
    return float(sum(field.lengths[d] for _, d in path[1:]))


def _query(occ, directions, order, start, goal, read_off=True, potentials=Potentials.EXACT):
    field = PotentialField.from_occupancy(occ, directions, order=order, read_off=read_off,
                                          potentials=potentials)
    s, g = field.spec.flat(start), field.spec.flat(goal)
    field.potentials(g, until=[s])
    return field, s, g


def _assert_tight_and_allowed(field, path, start, goal):
    pot, costs = field.pot, field._wave.costs
    assert path[0] == (start, -1) and path[-1][0] == goal
    for (a, _), (b, d) in zip(path, path[1:]):
        assert b == a + field.offsets[d]
        assert int(pot[a]) - int(pot[b]) == int(costs[d])  # tight: the potential's drop
        for t in range(field.tstart[d], field.tstart[d + 1]):  # no corner cutting
            assert pot[a + field.tcells[t]] not in (OBSTACLE, OUTSIDE)


CASES = [(2, 8, WaveOrder.AUTO), (2, 8, WaveOrder.DISTANCE), (2, 16, WaveOrder.AUTO),
         (2, 4, WaveOrder.AUTO), (3, 26, WaveOrder.AUTO), (3, 6, WaveOrder.DISTANCE)]


@pytest.mark.parametrize("dim,directions,order", CASES)
def test_the_read_off_path_is_tight_allowed_and_as_short_as_astars(dim, directions, order):
    rng = np.random.default_rng(dim * 100 + directions)
    n = 48 if dim == 2 else 14
    compared = 0
    for _ in range(12):
        occ = rng.random((n,) * dim) < 0.3
        free = np.argwhere(~occ)
        start, goal = (tuple(int(x) for x in free[i])
                       for i in rng.choice(len(free), 2, replace=False))
        field, s, g = _query(occ, directions, order, start, goal)
        astar, s2, g2 = _query(occ, directions, order, start, goal, read_off=False)
        if not field.settled(s):  # no path: the start is never settled
            assert not astar.settled(s2)
            continue
        path, reference = field.shortest_cells(s, g), astar.shortest_cells(s2, g2)
        _assert_tight_and_allowed(field, path, s, g)
        assert field.search.expanded == len(path)  # only the path's cells were looked at
        assert _length(field, path) == pytest.approx(_length(astar, reference), abs=1e-9)
        compared += 1
    assert compared >= 6


def test_ties_among_settled_cells_go_to_the_one_nearest_the_straight_line():
    occ = np.zeros((30, 30), dtype=bool)
    start, goal = (0, 0), (24, 8)
    # the distance order settles every cell nearer the goal than the start: all the
    # shortest paths are there to choose from
    field, s, g = _query(occ, 8, WaveOrder.DISTANCE, start, goal)
    path = field.shortest_cells(s, g)
    xy = np.array([field.spec.unflat(c) for c, _ in path], dtype=float)
    u = np.subtract(goal, start) / math.dist(goal, start)
    off_line = np.abs(xy[:, 0] * u[1] - xy[:, 1] * u[0])  # distance from the line
    assert off_line.max() < 1.0  # 8 diagonal moves spread along the 16 straight ones
    assert _length(field, path) == pytest.approx(16 + 8 * math.sqrt(2))


def test_a_forbidden_move_that_leaves_no_tight_step_hands_the_query_to_astar():
    occ = np.zeros((12, 12), dtype=bool)
    field, s, g = _query(occ, 8, WaveOrder.AUTO, (2, 5), (8, 5))
    east = field.nb.offsets.index((1, 0))
    field.search.block_edge(s, east)  # the only tight move from the start
    path = field.shortest_cells(s, g)
    assert path[1][1] != east
    assert field.search.expanded > len(path)  # A* answered: it expanded off the path
    assert _length(field, path) == pytest.approx(4 + 2 * math.sqrt(2))  # round the move


def test_the_papers_move_count_wavefront_is_always_searched_with_astar():
    rng = np.random.default_rng(7)
    occ = rng.random((40, 40)) < 0.2
    occ[0, 0] = occ[39, 39] = False
    counts = []
    for read_off in (True, False):
        field, s, g = _query(occ, 8, WaveOrder.AUTO, (0, 0), (39, 39), read_off,
                             Potentials.WAVEFRONT)
        path = field.shortest_cells(s, g)
        counts.append((field.search.expanded, path))
    assert counts[0] == counts[1] and counts[0][0] > len(counts[0][1])


def test_the_planner_reads_off_exact_potentials_only_when_it_does_not_smooth():
    from potplan import PotentialAStarConfig

    assert PotentialAStarConfig().reads_off
    assert not PotentialAStarConfig(smooth=True).reads_off  # A*'s path shortcuts better
    assert not PotentialAStarConfig(potentials="wavefront").reads_off
    assert not PotentialAStarConfig(read_off=False).reads_off
