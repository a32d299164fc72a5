"""Reference lengths: exact visibility-graph shortest paths among C-space obstacles."""

from __future__ import annotations

import math

import pytest
import shapely
from ompl import base as ob

from baselines import registry
from benchmarks.world.loader import parse_scene
from benchmarks.world.ompl_setup import make_setup, path_states
from benchmarks.world.problem import scene_problem
from benchmarks.world.reference import reference, visibility_shortest_path
from benchmarks.world.scenesets import resolve
from tests.conftest import BASE_2D, SCENES


def test_open_field_is_the_straight_line():
    r = reference(resolve(str(SCENES / "basic" / "open.yaml"))[0].load())
    assert r.kind == "exact" and r.length == pytest.approx(8.4)


def test_wall_detour_is_analytic():
    # reference point around the grown wall [3.8, 6.2] x [0, 8.2] of a 0.2 m square robot
    d = {**BASE_2D, "start": [1, 1], "goal": [9, 1],
         "obstacles": [{"rectangle": {"min": [4, 0], "max": [6, 8]}}]}
    r = reference(parse_scene(d, "wall"))
    want = math.hypot(2.8, 7.2) + 2.4 + math.hypot(2.8, 7.2)
    assert r.length == pytest.approx(want, rel=1e-12)
    assert r.path[1] == pytest.approx((3.8, 8.2)) and r.path[2] == pytest.approx((6.2, 8.2))


def test_no_squeezing_between_an_obstacle_and_the_workspace_boundary():
    length, pts = visibility_shortest_path(shapely.box(4, 0, 6, 8), shapely.box(0, 0, 10, 10),
                                           (1, 1), (9, 1))
    assert all(p[1] > 0 or p in ((1, 1), (9, 1)) for p in pts)


def test_unreachable_goal_is_infinite():
    d = {**BASE_2D, "goal": [8.5, 8.5],
         "obstacles": [{"rectangle": {"min": [6, 6], "max": [10, 6.5]}},
                       {"rectangle": {"min": [6, 6], "max": [6.5, 10]}}]}
    assert reference(parse_scene(d, "boxed")).length == math.inf


@pytest.mark.parametrize("source", resolve("basic", SCENES) + resolve("maze", SCENES)[:2] +
                         resolve("narrow", SCENES)[:2], ids=lambda s: s.path.stem)
def test_no_certified_path_is_shorter_than_the_reference(source):
    scene = source.load()
    ref = reference(scene).length
    for name in ("rrtconnect+simplify", "potplan+smooth"):
        spec = registry.get(name)
        ss = make_setup(scene)
        ss.setPlanner(spec.make(ss.getSpaceInformation(), scene_problem(scene)))
        ptc = ob.plannerOrTerminationCondition(
            ob.timedPlannerTerminationCondition(3.0),
            ob.exactSolnPlannerTerminationCondition(ss.getProblemDefinition()))
        if not ss.solve(ptc) or not ss.haveExactSolutionPath():
            continue
        if spec.simplify:
            ss.simplifySolution()
        states = path_states(ss.getSolutionPath(), 2)
        assert ss.world.path_valid(states)
        assert ss.getSolutionPath().length() >= ref - 1e-6, name


def test_3d_reference_is_approximate_and_at_least_the_straight_line():
    scene = resolve(str(SCENES / "3d" / "pillars.yaml"))[0].load()
    r = reference(scene)
    assert r.kind == "approximate"
    assert r.length >= math.dist(scene.start, scene.goal) - 1e-9 and math.isfinite(r.length)


def test_movingai_reference_is_the_scenario_optimum():
    src = resolve(f"{SCENES / 'movingai' / 'arena.map.scen'}#30")[0]
    scene = src.load()
    r = reference(scene)
    assert r.kind == "scenario" and r.length == scene.reference_length
