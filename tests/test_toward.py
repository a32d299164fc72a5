"""The exact wave ordered toward the query's start (potplan.globalmap.ours.toward, our
extension): its bound is consistent, every cell it calls final has the distance-ordered
wave's potential, unsettled cells respect the lower bound the search caps with, and the
planner finds paths of the same length while settling far fewer cells."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ompl import base as ob

from baselines import registry
from benchmarks.world.loader import load_scene
from benchmarks.world.ompl_setup import make_setup, path_states
from benchmarks.world.problem import scene_problem
from benchmarks.world.rigid import world_for
from potplan import PotentialAStarConfig, PotentialField
from potplan.globalmap.grid import GridSpec, neighbourhood
from potplan.globalmap.ours import radix_heap, toward_ring
from potplan.globalmap.ours import toward as toward_module
from potplan.globalmap.ours.exact_distance import DistanceWave
from potplan.globalmap.ours.toward import TowardWave
from potplan.globalmap.potentials import (
    OBSTACLE,
    UNREACHED,
    WaveOrder,
    new_potential_array,
    toward_bound,
)
from potplan.problem import report_of

from support import SCENES


def _grid(shape, directions, occupied=None):
    nb = neighbourhood(directions, len(shape))
    g = GridSpec((0.0,) * len(shape), 1.0, shape, pad=nb.radius)
    pot = new_potential_array(g.padded_shape, g.pad)
    if occupied is not None:
        pot[tuple(slice(g.pad, s - g.pad) for s in g.padded_shape)][occupied] = OBSTACLE
    return g, nb, pot.reshape(-1), (g.offsets_flat(nb), *g.touched_flat(nb), nb.lengths,
                                    g.padded_shape)


@pytest.mark.parametrize("shape, directions", [((9, 9), 8), ((7, 7, 7), 26), ((9, 9), 16),
                                               ((9, 9), 4), ((7, 7, 7), 6)])
def test_the_bound_is_consistent_and_below_the_free_space_distance(shape, directions):
    """For every cell and move: bound(c) <= cost(move) + bound(c + move) (consistency),
    and bound(c) <= the exact distance to the target (checked against a complete wave
    from it), at the scale the wave picks and at scale 1."""
    g, nb, pot, args = _grid(shape, directions)
    target = g.flat(tuple(s // 2 for s in shape))
    ref = pot.copy()
    wave = TowardWave(ref, target, *args)
    wave.run()
    strides, pshape = wave.grid_strides, wave.grid_shape
    for scale_costs in (wave.class_costs, (1, 1, 1)):
        toward = wave.bound_for([target])
        toward[2:5] = scale_costs
        costs = wave.costs if scale_costs == wave.class_costs else np.ones_like(wave.costs)
        for cell in itertools.product(*(range(s) for s in shape)):
            c = g.flat(cell)
            h = toward_bound(c, toward, strides, pshape)
            if scale_costs == wave.class_costs:
                assert 0 <= h <= ref[c]
            for d, off in enumerate(g.offsets_flat(nb)):
                n = c + int(off)
                if ref[n] < UNREACHED:
                    assert h <= costs[d] + toward_bound(n, toward, strides, pshape)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([(2, 8), (2, 16), (2, 4), (3, 26), (3, 6)]))
def test_final_cells_have_the_distance_waves_potentials_for_any_sequence_of_starts(seed, kind):
    """A wave asked for several starts in turn (re-keyed each time), then completed: every
    cell it calls final holds the distance-ordered wave's potential, every reachable
    start is final when ``run`` returns, and a cell not final is no nearer than
    ``radius - bound`` (what the search's heuristic is capped with)."""
    rng = np.random.default_rng(seed)
    dim, directions = kind
    shape = tuple(int(rng.integers(4, 16 if dim == 2 else 8)) for _ in range(dim))
    occupied = rng.random(shape) < rng.uniform(0.0, 0.4)
    g, nb, base, args = _grid(shape, directions, occupied)
    free = np.flatnonzero(base == UNREACHED)
    if len(free) < 2:
        return
    goal = int(rng.choice(free))
    ref = base.copy()
    DistanceWave(ref, goal, *args).run()
    pot = base.copy()
    wave = TowardWave(pot, goal, *args)
    for _ in range(3):
        starts = [int(c) for c in rng.choice(free, size=int(rng.integers(1, 4)))]
        assert wave.run(starts)
        final = wave.final_cells()
        assert np.array_equal(pot[final], ref[final])
        assert all(final[s] for s in starts if ref[s] < UNREACHED)
        assert all(wave.final(int(c)) == final[c] for c in range(0, pot.size, 7))
        if not wave.done:
            loose = np.flatnonzero(~final & (ref >= 0) & (ref < UNREACHED))
            for c in loose:
                bound = toward_bound(int(c), wave.toward, wave.grid_strides, wave.grid_shape)
                assert ref[c] >= wave.radius - bound
    assert wave.run([]) and wave.done
    reached = (ref >= 0) & (ref < UNREACHED)
    assert np.array_equal(pot[reached], ref[reached])


def _path_cost(field, cells):
    return sum(int(field._wave.costs[d]) for _, d in cells[1:])


@pytest.mark.parametrize("dim", [2, 3])
def test_the_search_on_the_ordered_wave_finds_a_shortest_path_settling_fewer_cells(dim):
    rng = np.random.default_rng(3)
    shape = (60, 60) if dim == 2 else (24, 24, 12)
    occupied = rng.random(shape) < 0.1
    corner = tuple(slice(0, 2) for _ in shape)
    occupied[corner] = False
    occupied[tuple(slice(-2, None) for _ in shape)] = False
    fields = {order: PotentialField.from_occupancy(occupied, 8 if dim == 2 else 26,
                                                   order=order)
              for order in (WaveOrder.DISTANCE, WaveOrder.TOWARD)}
    start = fields[WaveOrder.DISTANCE].spec.flat(tuple(s - 1 for s in shape))
    goal = fields[WaveOrder.DISTANCE].spec.flat((0,) * dim)
    costs, settled = {}, {}
    for order, f in fields.items():
        f.potentials(goal, until=[start])
        settled[order] = f.wave_expanded
        cells = f.shortest_cells(start, goal)
        assert cells[0][0] == start and cells[-1][0] == goal
        costs[order] = _path_cost(f, cells)
    assert costs[WaveOrder.TOWARD] == costs[WaveOrder.DISTANCE]
    assert settled[WaveOrder.TOWARD] < settled[WaveOrder.DISTANCE] / 2  # 800 of 3,184 in 2D


def _solve(scene, config):
    ss = make_setup(scene)
    planner = registry.get("potplan").make(ss.getSpaceInformation(), scene_problem(scene),
                                           config)
    ss.setPlanner(planner)
    ss.setup()
    assert ss.solve(ob.timedPlannerTerminationCondition(30.0))
    return path_states(ss.getSolutionPath(), scene.space), planner


def test_the_planner_in_3d_settles_a_lens_not_the_ball_and_keeps_the_grid_paths_length():
    """``wave_order`` auto is toward in 3D: on the 150-box volume the planner settles a
    few hundred cells where the distance order settles ~430,000, and the grid path's
    length (the start's potential) is the same; the path is certified by the judge."""
    scene = load_scene(Path(SCENES) / "3d" / "boxes150.yaml")
    base = dataclasses.replace(registry.get("potplan").config, direct=False)
    assert base.wave_order is WaveOrder.AUTO
    runs = {order: _solve(scene, dataclasses.replace(base, wave_order=order))
            for order in (WaveOrder.AUTO, WaveOrder.DISTANCE)}
    (path, ours), (_, ref) = runs[WaveOrder.AUTO], runs[WaveOrder.DISTANCE]
    assert world_for(scene).path_valid(path)
    assert report_of(ours).counters["wave_expanded"] * 100 < \
        report_of(ref).counters["wave_expanded"]
    assert ours.last_result.start_potential == ref.last_result.start_potential


def test_wave_order_is_an_enum_of_the_config_and_is_in_its_dict():
    config = PotentialAStarConfig(wave_order="toward")
    assert config.wave_order is WaveOrder.TOWARD
    assert config.to_dict()["wave_order"] == "toward"
    assert WaveOrder.AUTO.resolve(3) is WaveOrder.TOWARD
    assert WaveOrder.AUTO.resolve(3, 6) is WaveOrder.TOWARD
    assert WaveOrder.AUTO.resolve(2, 8) is WaveOrder.TOWARD  # the ring kernel
    assert WaveOrder.AUTO.resolve(2, 16) is WaveOrder.DISTANCE
    assert WaveOrder.AUTO.resolve(2, 4) is WaveOrder.DISTANCE
    assert WaveOrder.DISTANCE.resolve(3) is WaveOrder.DISTANCE
    with pytest.raises(ValueError):
        PotentialAStarConfig(wave_order="sideways")


def test_a_path_longer_than_the_scale_allows_restarts_the_wave_with_the_same_potentials():
    """A serpentine corridor makes distances pass the limit the scale was chosen for
    (four times the perimeter): the ordered wave starts again at a smaller scale, as the
    distance-ordered one does, and both end with the same potentials."""
    n = 201  # scale 2**19: distances up to 4,096 cells; the corridor is ~20,000 long
    occupied = np.zeros((n, n), dtype=bool)
    for row in range(1, n - 1, 2):  # walls across, a gap at alternate ends
        occupied[row, :] = True
        occupied[row, 0 if (row // 2) % 2 else n - 1] = False
    g, nb, base, args = _grid((n, n), 8, occupied)
    goal, start = g.flat((0, 0)), g.flat((n - 1, n - 1))
    ref, pot = base.copy(), base.copy()
    dist = DistanceWave(ref, goal, *args)
    dist.run([start])
    wave = TowardWave(pot, goal, *args)
    assert wave.run([start])
    assert wave.restarts >= 1 and dist.restarts == wave.restarts
    assert wave.scale == dist.scale and pot[start] == ref[start]
    assert wave.final(start)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 3), st.integers(0, 2**33)), min_size=1, max_size=300))
def test_the_radix_heap_pops_in_key_order_and_the_last_pushed_of_equal_keys_first(ops):
    """Interleaved pushes (keys at least the last popped, as A*'s are) and pops, through
    pool growth: every pop is the least key held, among equal keys the last pushed; the
    payload comes back with its cell; ``entries`` returns what is left."""
    heap = radix_heap.new_heap(4)
    held, last, serial = [], 0, 0
    for pops, step in ops:
        for _ in range(3):  # three pushes, then up to ``pops`` pops
            if not radix_heap.room(heap[0], heap[-1], 1):
                heap = radix_heap.grown(heap)
            key = last + step % 1000 if step % 3 else last  # often equal to the last
            radix_heap.push(*heap, key, serial, -serial)
            held.append((key, serial))
            serial += 1
        for _ in range(min(pops, len(held))):
            want = min(held, key=lambda e: (e[0], -e[1]))
            key, cell, payload = radix_heap.pop(*heap)
            assert (key, cell, payload) == (want[0], want[1], -want[1])
            held.remove(want)
            last = key
    keys, cells, payloads = radix_heap.entries(*heap)
    assert sorted(zip(keys.tolist(), cells.tolist())) == sorted(held)
    assert payloads.tolist() == [-c for c in cells.tolist()]  # each entry's own payload


def test_a_wave_from_several_goals_toward_the_start_ends_at_the_nearest_goal():
    """Several goal cells (OMPL's GoalStates): the ordered wave is seeded from all of
    them, and the search ends at whichever it reaches first, at the same cost as over
    the distance-ordered wave's potentials."""
    rng = np.random.default_rng(5)
    occupied = rng.random((16, 16, 8)) < 0.1
    goals_xyz = [(0, 0, 0), (15, 0, 7)]
    start_xyz = (10, 15, 4)
    for c in goals_xyz + [start_xyz]:
        occupied[c] = False
    out = {}
    for order in (WaveOrder.DISTANCE, WaveOrder.TOWARD):
        f = PotentialField.from_occupancy(occupied, 26, order=order)
        goals = tuple(f.spec.flat(c) for c in goals_xyz)
        start = f.spec.flat(start_xyz)
        f.potentials(goals, until=[start])
        cells = f.shortest_cells(start, -1)
        assert cells[-1][0] in goals
        out[order] = (_path_cost(f, cells), cells[-1][0])
    assert out[WaveOrder.TOWARD] == out[WaveOrder.DISTANCE]


def _ring_entries(wave, toward):
    """(cell, distance) of every entry of the wave's ring, bucket by bucket (a ring entry
    holds the cell's offset from the target of ``toward``)."""
    bk, tails = wave.ring
    base = toward_ring.target_base(toward, wave.grid_strides[0])
    out = []
    for q in range(bk.shape[0]):
        for e in bk[q, :tails[q]].tolist():
            dist, a, b = toward_ring.entry_fields(e)
            assert toward_ring.entry(dist, a, b) == e
            out.append((base + a * int(wave.grid_strides[0]) + b, dist))
    return out


def _ring_to_heap(wave):
    """Every live entry of the wave's ring moved into its heap (keyed as the ring keys
    them), the ring replaced by one of a single slot per bucket."""
    size = wave.ring[0].shape[0]
    for c, dist in _ring_entries(wave, wave.toward):
        if wave.pot[c] == dist:
            key = dist + toward_bound(c, wave.toward, wave.grid_strides, wave.grid_shape)
            if not radix_heap.room(wave.heap[0], wave.heap[-1], 1):
                wave.heap = radix_heap.grown(wave.heap)
            radix_heap.push(*wave.heap, key, c, toward_ring.offset_of(
                c, wave.toward, wave.grid_strides, wave.grid_shape))
    wave.ring = toward_ring.new_ring(size, 1)


def test_the_2d_ordered_wave_keeps_exact_potentials_through_its_rings_overflow_and_growth():
    """2D with 8 moves the ordered wave runs the ring of narrow buckets: a re-key sends
    keys past the ring's window, and past a full bucket, to the heap; the kernel moves
    them back into the ring when their bucket is the lowest, and enlarges a full ring.
    Forced here (every open entry in the heap, a ring of one slot a bucket), then three
    starts in turn and completion: every final cell has the distance wave's potential."""
    rng = np.random.default_rng(11)
    occupied = rng.random((40, 40)) < 0.2
    g, nb, base, args = _grid((40, 40), 8, occupied)
    free = np.flatnonzero(base == UNREACHED)
    goal = int(free[0])
    ref = base.copy()
    DistanceWave(ref, goal, *args).run()
    complete = base.copy()  # no target at all: Dijkstra to completion over the ring
    assert TowardWave(complete, goal, *args).run([])
    assert np.array_equal(complete, ref)
    pot = base.copy()
    wave = TowardWave(pot, goal, *args)
    assert wave.ring is not None  # 2D, 8 moves: the ring kernel
    assert wave.run([int(free[len(free) // 3])])
    width = toward_ring.ring_size(wave.class_costs[1], wave.ring_shift)
    assert wave.ring[0].shape[0] == width
    grown = wave.grown
    for start in (int(free[-1]), int(free[len(free) // 2]), int(free[10])):
        _ring_to_heap(wave)
        assert int(wave.heap[-1][radix_heap.COUNT]) > 0
        assert wave.run([start])
        final = wave.final_cells()
        assert final[start] and np.array_equal(pot[final], ref[final])
    assert wave.grown > grown  # the one-slot rings were enlarged
    assert wave.run([]) and wave.done
    reached = (ref >= 0) & (ref < UNREACHED)
    assert np.array_equal(pot[reached], ref[reached])


def test_the_ring_rekey_keeps_each_live_entry_once_with_its_new_key():
    """``ring_rekey``: stale entries dropped, every live one in the ring or the heap with
    distance + the new bound; F is the least new key."""
    rng = np.random.default_rng(2)
    occupied = rng.random((30, 30)) < 0.15
    g, nb, base, args = _grid((30, 30), 8, occupied)
    free = np.flatnonzero(base == UNREACHED)
    pot = base.copy()
    wave = TowardWave(pot, int(free[0]), *args)
    wave.run([int(free[200])])
    live = {c: d for c, d in _ring_entries(wave, wave.toward) if pot[c] == d}
    assert live
    target = int(free[-1])
    wave.run([target])  # re-keys, then waves on
    new = wave.bound_for([target])
    fresh = TowardWave(base.copy(), int(free[0]), *args)
    fresh.run([int(free[200])])
    least = toward_ring.ring_rekey(fresh.pot, *fresh.ring, *fresh.heap, fresh.state,
                                   fresh.ring_shift, fresh.toward, new, fresh.grid_strides,
                                   fresh.grid_shape)
    got = {}
    for c, d in _ring_entries(fresh, new):  # the offsets now from the new target
        assert c not in got
        got[c] = d
    keys, cells, offsets = radix_heap.entries(*fresh.heap)
    for k, c, p in zip(keys.tolist(), cells.tolist(), offsets.tolist()):
        assert c not in got
        got[c] = k - toward_bound(c, new, fresh.grid_strides, fresh.grid_shape)
        assert p == toward_ring.offset_of(c, new, fresh.grid_strides, fresh.grid_shape)
    assert got == live
    assert least == min(d + toward_bound(c, new, fresh.grid_strides, fresh.grid_shape)
                        for c, d in live.items())
    assert fresh.state[toward_ring.F] == least


def test_a_grid_too_long_for_the_rings_offsets_keeps_the_heap_and_the_same_potentials():
    """A ring entry holds its cell's offset from the target in 16 bits: a grid with a
    side of 2**15 cells or more is waved with the radix heap instead, exactly."""
    shape = (3, toward_ring.SIDE_LIMIT + 10)
    g, nb, base, args = _grid(shape, 8)
    goal, start = g.flat((1, 0)), g.flat((1, shape[1] - 1))
    ref, pot = base.copy(), base.copy()
    DistanceWave(ref, goal, *args).run([start])
    wave = TowardWave(pot, goal, *args)
    assert wave.ring is None
    assert wave.run([start]) and pot[start] == ref[start]
    g, nb, base, args = _grid((3, 500), 8)
    assert TowardWave(base, g.flat((1, 0)), *args).ring is not None


#: the compiled functions run as Python: (module that calls it, name, module defining it)
_KERNELS = [(toward_module, name, toward_ring) for name in ("ring_kernel", "ring_rekey")] + \
    [(toward_module, name, toward_module) for name in ("toward_kernel", "rekey", "final_mask")] + \
    [(toward_ring, name, toward_ring) for name in ("_spill", "_target_closed", "_next_bucket",
                                                    "_peek", "targets_final")]


@pytest.mark.parametrize("shape, directions", [((14, 14), 8), ((6, 6, 5), 26), ((12, 12), 16)])
def test_the_kernels_source_run_as_python_does_what_the_compiled_kernels_do(
        monkeypatch, shape, directions):
    """The ordered wave's kernels (the ring's in 2D with 8 moves, the heap's otherwise),
    their re-keys and final mask, run as plain Python (numba's ``py_func``: the source as
    written, uncompiled), give the compiled kernels' potentials, expansions, F and final
    cells through three starts (with 8 moves the ring's overflow and growth forced as
    above) and completion: the compiled code does what its source says (and coverage
    can see the source)."""
    rng = np.random.default_rng(11)
    occupied = rng.random(shape) < 0.2
    g, nb, base, args = _grid(shape, directions, occupied)
    free = np.flatnonzero(base == UNREACHED)
    goal = int(free[0])
    starts = [int(free[len(free) // 3]), int(free[-1]), int(free[len(free) // 2])]

    def run(python: bool):
        if python:
            for caller, name, module in _KERNELS:
                monkeypatch.setattr(caller, name, getattr(module, name).py_func)
        pot = base.copy()
        wave = TowardWave(pot, goal, *args)
        assert (wave.ring is not None) == (directions == 8)
        trace = []
        for k, start in enumerate(starts):
            if k and wave.ring is not None:
                _ring_to_heap(wave)
            assert wave.run([start])
            trace.append((wave.expanded, int(wave.state[0]), wave.grown,
                          wave.final_cells().tolist()))
        assert wave.run([]) and wave.done
        monkeypatch.undo()
        return pot, trace

    compiled, python = run(False), run(True)
    assert np.array_equal(compiled[0], python[0])
    assert compiled[1] == python[1]


def test_a_fresh_process_runs_the_heap_kernels_first(tmp_path):
    """A 3D and a 2D 16-move ordered wave, with a second start (a re-key), in a process
    with an empty numba cache that has run nothing else: the order kernels are first
    compiled in must not matter (plain OMPL code calls no warm-up)."""
    import os
    import subprocess
    import sys

    code = (
        "import numpy as np\n"
        "from potplan import PotentialField\n"
        "from potplan.globalmap.potentials import WaveOrder\n"
        "for shape, k in (((6, 6, 6), 26), ((9, 9), 16)):\n"
        "    f = PotentialField.from_occupancy(np.zeros(shape, bool), k,\n"
        "                                      order=WaveOrder.TOWARD)\n"
        "    goal = f.spec.flat(tuple(s - 1 for s in shape))\n"
        "    for start in ((0,) * len(shape), (1,) * len(shape)):\n"
        "        f.potentials(goal, until=[f.spec.flat(start)])\n"
        "        assert f.shortest_cells(f.spec.flat(start), goal)\n"
        "print('ok')\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, cwd=str(Path(__file__).resolve().parents[1]), timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "ok"
