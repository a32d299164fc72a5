"""The direct connection (potplan.globalmap.ours.direct, our extension): the neighbour
set's shortest moves from the start to the goal, certified, before any grid is built."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ompl import base as ob
from scipy.optimize import linprog

from baselines import registry
from benchmarks.world.loader import load_scene
from benchmarks.world.ompl_setup import make_setup, path_states
from benchmarks.world.problem import scene_problem
from benchmarks.world.rigid import world_for
from potplan.globalmap.grid import neighbourhood
from potplan.globalmap.grown import GeometryChecker
from potplan.globalmap.ours.direct import (
    BoxChecker,
    direct_path,
    near_obstacles,
    shortest_moves,
)
from potplan.problem import report_of

from support import SCENES


def _length(moves) -> float:
    return sum(float(np.linalg.norm(m)) for m in moves)


def test_shortest_moves_are_the_octile_and_manhattan_paths():
    eight = neighbourhood(8).offsets
    moves = shortest_moves((5.0, -2.0), eight)
    assert len(moves) == 2 and _length(moves) == pytest.approx(3 + 2 * math.sqrt(2))
    assert np.allclose(sum(moves), (5.0, -2.0))
    assert _length(shortest_moves((3.0, 4.0), neighbourhood(4).offsets)) == pytest.approx(7)
    assert len(shortest_moves((4.0, 2.0), neighbourhood(16).offsets)) == 1  # along (2, 1)
    three = shortest_moves((5.0, 3.0, 1.0), neighbourhood(26, 3).offsets)
    assert _length(three) == pytest.approx(math.sqrt(3) + 2 * math.sqrt(2) + 2)
    assert _length(shortest_moves((1.0, -2.0, 3.0), neighbourhood(6, 3).offsets)) == \
        pytest.approx(6)
    assert shortest_moves((0.0, 0.0), eight) == []


@settings(max_examples=60, deadline=None)
@given(st.sampled_from([(8, 2), (16, 2), (32, 2), (18, 3), (26, 3)]),
       st.lists(st.floats(-20, 20, allow_nan=False), min_size=3, max_size=3))
def test_shortest_moves_solve_the_linear_programme(nb, xyz):
    # the oracle: scipy's LP over every move, min sum c_i |v_i| with sum c_i v_i = delta
    directions, dim = nb
    vectors = np.array(neighbourhood(directions, dim).offsets, dtype=float)
    delta = np.array(xyz[:dim])
    lp = linprog(np.linalg.norm(vectors, axis=1), A_eq=vectors.T, b_eq=delta,
                 bounds=(0, None), method="highs")
    moves = shortest_moves(delta, vectors.astype(int))
    assert len(moves) <= dim
    assert np.allclose(sum(moves, np.zeros(dim)), delta, atol=1e-9)
    assert _length(moves) == pytest.approx(lp.fun, rel=1e-7, abs=1e-6)  # HiGHS: 1e-7


class _Wall:
    """Free space but the segments crossing x = 1 below y = 1 (a wall from y = -inf)."""

    segment_checks = 0

    def state_free(self, q) -> bool:
        return True

    def segment_free(self, a, b) -> bool:
        self.segment_checks += 1
        (x0, y0), (x1, y1) = a, b
        if (x0 - 1) * (x1 - 1) > 0 or x0 == x1:
            return True
        y = y0 + (y1 - y0) * (1 - x0) / (x1 - x0)
        return y > 1


def test_the_first_ordering_that_passes_is_taken_and_none_passing_is_none():
    eight = neighbourhood(8).offsets
    # (0, 0) -> (3, 2): straight then diagonal crosses the wall at y = 0; diagonal first
    # crosses it at y = 1 (touching: refused); neither passes
    assert direct_path(_Wall(), (0.0, 0.0), (3.0, 2.0), eight) is None
    # (0, 0) -> (2, 3): diagonal first crosses at y = 1 (refused), straight up first
    # crosses at y = 2 (passes)
    path = direct_path(_Wall(), (0.0, 0.0), (2.0, 3.0), eight)
    assert path == [(0.0, 0.0), (0.0, 1.0), (2.0, 3.0)]
    assert direct_path(_Wall(), (0.0, 3.0), (2.0, 3.0), None) == [(0.0, 3.0), (2.0, 3.0)]


def _solve(scene, name):
    spec = registry.get(name)
    ss = make_setup(scene)
    planner = spec.make(ss.getSpaceInformation(), scene_problem(scene), spec.config)
    ss.setPlanner(planner)
    ss.setup()
    assert ss.solve(ob.timedPlannerTerminationCondition(10.0))
    path = path_states(ss.getSolutionPath(), scene.space)
    return path, report_of(planner).counters


def _path_length(path) -> float:
    return sum(math.dist(a, b) for a, b in zip(path, path[1:]))


def test_an_empty_room_is_solved_without_a_grid_and_the_paper_still_builds_one():
    scene = load_scene(Path(SCENES) / "basic" / "open.yaml")
    path, counters = _solve(scene, "potplan")
    assert counters["direct"] == 1 and counters["cells"] == 0 and len(path) <= 3
    assert world_for(scene).path_valid(path)  # the judge's own check
    dx, dy = (abs(g - s) for g, s in zip(scene.goal, scene.start))
    octile = max(dx, dy) + (math.sqrt(2) - 1) * min(dx, dy)
    assert _path_length(path) == pytest.approx(octile)
    paper_path, paper_counters = _solve(scene, "potplan-paper")
    assert paper_counters["direct"] == 0 and paper_counters["cells"] > 0
    # the grid's path joins cell centres: the same length within the grid's rounding
    cell = max(h - lo for lo, h in zip(scene.workspace.min, scene.workspace.max)) / 200
    assert abs(_path_length(paper_path) - octile) <= 2 * math.sqrt(2) * cell


def test_a_blocked_direct_connection_leaves_the_papers_pipeline_unchanged():
    scene = load_scene(Path(SCENES) / "basic" / "wall.yaml")
    path, counters = _solve(scene, "potplan")
    assert counters["direct"] == 0 and counters["cells"] > 0
    assert counters["own_segment_checks"] > 0
    spec = registry.get("potplan")
    ss = make_setup(scene)
    planner = spec.make(ss.getSpaceInformation(), scene_problem(scene),
                        dataclasses.replace(spec.config, direct=False))
    ss.setPlanner(planner)
    ss.setup()
    assert ss.solve(ob.timedPlannerTerminationCondition(10.0))
    assert path_states(ss.getSolutionPath(), scene.space) == path


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1.0, 11.0, allow_nan=False), min_size=6, max_size=6))
def test_the_box_checker_agrees_with_the_exact_checker_of_no_pieces(xs):
    """With no obstacle near the paths the direct connection certifies them against the
    workspace box alone (BoxChecker, pure Python): the same answers as the compiled
    exact checker given no pieces, for 2D and 3D segments in, out of and on the box."""
    lo, hi = (0.0, 0.0, 0.0), (10.0, 10.0, 5.0)
    grid = [round(x) if abs(x - round(x)) < 0.05 else x for x in xs]  # often on the faces
    for dim in (2, 3):
        a, b = grid[:dim], grid[3:3 + dim]
        box, exact = BoxChecker(lo[:dim], hi[:dim]), GeometryChecker([], lo[:dim], hi[:dim])
        assert box.segment_free(a, b) == exact.segment_free(a, b)
        assert box.state_free(a) == exact.state_free(a)
        assert box.segment_checks == exact.segment_checks == 2  # a state counts as one


@settings(max_examples=150, deadline=None)
@given(st.lists(st.floats(0.0, 10.0, allow_nan=False), min_size=4, max_size=4),
       st.lists(st.tuples(st.floats(0.0, 9.0), st.floats(0.0, 9.0), st.floats(0.05, 1.0)),
                min_size=1, max_size=8),
       st.floats(0.0, 1.0))
def test_the_obstacles_left_out_of_a_direct_check_are_beyond_the_robots_reach(xs, boxes,
                                                                              reach):
    """An obstacle the direct connection does not grow is farther than the robot's reach
    from every point of the segments (shapely's distance), and exactly the obstacles whose
    bounding box widened by the reach the segment crosses are kept."""
    from shapely.geometry import LineString, Point, Polygon, box

    a, b = (xs[0], xs[1]), (xs[2], xs[3])
    obstacles = [np.array([[x, y], [x + w, y], [x + w / 2, y + w]]) for x, y, w in boxes]
    near = set(near_obstacles(obstacles, [[np.array(a), np.array(b)]], reach).tolist())
    seg = LineString([a, b]) if a != b else Point(a)
    for i, o in enumerate(obstacles):
        lo, hi = o.min(axis=0) - reach, o.max(axis=0) + reach
        if i not in near:
            assert Polygon(o).distance(seg) > reach
            assert not box(*lo, *hi).buffer(-1e-7).intersects(seg)
        else:
            assert box(*lo, *hi).buffer(1e-7).intersects(seg)


def test_a_direct_path_past_obstacles_out_of_reach_grows_none():
    scene = load_scene(Path(SCENES) / "cluttered" / "sparse-1.yaml")
    path, counters = _solve(scene, "potplan")
    assert counters["direct"] == 1 and counters["cells"] == 0
    assert world_for(scene).path_valid(path)  # the judge's own check
    problem = scene_problem(scene)  # its 10 obstacles lie beyond reach of the diagonal
    reach = max(math.hypot(*p) for p in problem.robot)
    assert len(near_obstacles(problem.obstacles, [[np.array(problem.start),
                                                   np.array(problem.goal)]], reach)) == 0
