"""The A* over exact distances leaves out neighbours whose ``f`` cannot be a shortest
path's (potplan.globalmap.astar, ``_prune_at``, ours): the paths and the expansions are
those of the unpruned search, and forbidden moves (the planner's path repair), which make
the path longer than the start's potential, switch the pruning off."""

from __future__ import annotations

import math

import numpy as np
import pytest

from potplan import PotentialField
from potplan.globalmap.astar import AStarSearch
from potplan.globalmap.potentials import UNREACHED, WaveOrder


def _cost(field, cells):
    return sum(int(field._wave.costs[d]) for _, d in cells[1:])


def _searches(monkeypatch, field, start, goal):
    pruned = field.shortest_cells(start, goal)
    expanded = field.search.expanded
    with monkeypatch.context() as m:
        m.setattr(AStarSearch, "_prune_at", lambda self, pot, s, costs: math.inf)
        full = field.shortest_cells(start, goal)
    return pruned, expanded, full, field.search.expanded


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("shape, directions, order", [
    ((48, 40), 8, WaveOrder.TOWARD), ((48, 40), 8, WaveOrder.DISTANCE),
    ((40, 40), 16, WaveOrder.TOWARD), ((14, 12, 10), 26, WaveOrder.TOWARD),
    ((14, 12, 10), 26, WaveOrder.DISTANCE)])
def test_pruned_search_returns_the_unpruned_path_with_the_same_expansions(
        monkeypatch, seed, shape, directions, order):
    rng = np.random.default_rng(seed)
    occupied = rng.random(shape) < 0.2
    occupied[tuple(slice(0, 2) for _ in shape)] = False
    occupied[tuple(slice(-2, None) for _ in shape)] = False
    field = PotentialField.from_occupancy(occupied, directions, order=order)
    start = field.spec.flat(tuple(s - 1 for s in shape))
    goal = field.spec.flat((0,) * len(shape))
    pot = field.potentials(goal, until=[start])
    assert int(pot[start]) < UNREACHED  # the seeds leave the corners connected
    pruned, n_pruned, full, n_full = _searches(monkeypatch, field, start, goal)
    assert pruned == full
    assert n_pruned == n_full
    assert _cost(field, pruned) == int(pot[start])


def test_a_forbidden_move_on_the_only_shortest_path_still_gets_the_longer_detour():
    occupied = np.zeros((12, 3), dtype=bool)
    occupied[:, 2] = True  # rows: the path along y = 1, a detour through y = 0
    field = PotentialField.from_occupancy(occupied, 8, order=WaveOrder.TOWARD)
    start, goal = field.spec.flat((0, 1)), field.spec.flat((11, 1))
    pot = field.potentials(goal, until=[start])
    straight = field.shortest_cells(start, goal)
    assert _cost(field, straight) == int(pot[start])
    cell, direction = straight[6]
    previous = straight[5][0]
    field.search.block_edge(previous, direction)
    try:
        detour = field.shortest_cells(start, goal)
    finally:
        field.search.clear_blocks()
    assert detour is not None
    assert (previous, cell) not in list(zip([c for c, _ in detour], [c for c, _ in detour[1:]]))
    assert _cost(field, detour) > int(pot[start])
