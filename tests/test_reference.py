"""Reference lengths: exact visibility-graph shortest paths among C-space obstacles."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from ompl import base as ob

from baselines import registry
from benchmarks.world.collision import CollisionWorld
from benchmarks.world.loader import parse_scene
from benchmarks.world.ompl_setup import make_setup, path_states
from benchmarks.world.problem import scene_problem
from benchmarks.world.reference import reference, visibility_shortest_path
from benchmarks.world.reference3d import visibility_upper_bound
from benchmarks.world.scenesets import resolve

from support import BASE_2D, SCENES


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


# narrow: gap-1.20 and gap-1.50 (in gap-1.05 neither planner finds the 5 cm of play in 3 s,
# so that scene could only ever check nothing here)
@pytest.mark.parametrize("source", resolve("basic", SCENES) + resolve("maze", SCENES)[:2] +
                         resolve("narrow", SCENES)[1:3], ids=lambda s: s.path.stem)
def test_no_certified_path_is_shorter_than_the_reference(source):
    scene = source.load()
    ref = reference(scene).length
    checked = []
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
        checked.append(name)
    # on a solvable scene at least one of them gives a certified path to check
    assert checked or not math.isfinite(ref), source.key


def test_3d_reference_is_a_certified_upper_bound_above_the_straight_line():
    scene = resolve(str(SCENES / "3d" / "pillars.yaml"))[0].load()
    r = reference(scene)
    assert r.kind == "visibility-3d" and math.isfinite(r.length)
    assert r.lower == pytest.approx(math.dist(scene.start, scene.goal))
    assert r.length >= r.lower and CollisionWorld(scene).path_valid(list(r.path))


def test_3d_reference_finds_the_optimum_over_a_wall():
    from benchmarks.world.scene import BoxShape

    base = resolve(str(SCENES / "3d" / "open.yaml"))[0].load()
    wall = BoxShape((4.8, 0.0, 0.0), (5.2, 10.0, 3.5))  # the robot (0.4 m cube) must go over
    scene = dataclasses.replace(base, obstacles=(wall,))
    # over the C-space wall's top edges (x 4.6 and 5.4, z 3.7): a known optimum
    want = 2 * math.hypot(4.6 - 0.8, 3.7 - 2.5) + 0.8
    length, path = visibility_upper_bound(scene)
    assert length == pytest.approx(want, rel=1e-4) and length >= want - 1e-9
    assert CollisionWorld(scene).path_valid([np.asarray(p) for p in path])


def test_3d_reference_shares_no_code_with_potplan():
    import ast

    import benchmarks.world.reference3d as mod

    tree = ast.parse(Path(mod.__file__).read_text())
    imported = {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)} | {
        a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert not any(m.split(".")[0] == "potplan" for m in imported)


@pytest.mark.parametrize("planner", ["potplan+smooth", "rrtconnect+simplify"])
def test_no_certified_3d_path_is_shorter_than_the_reference(planner):
    spec = registry.get(planner)
    checked, tried = 0, 0
    for src in resolve("3d", SCENES):
        scene = src.load()
        if any(str(t).startswith("family:") for t in scene.tags) and "quick" not in scene.tags:
            continue
        ref = reference(scene)
        tried += 1
        ss = make_setup(scene)
        ss.setPlanner(spec.make(ss.getSpaceInformation(), scene_problem(scene)))
        if not ss.solve(2.0) or not ss.haveExactSolutionPath():
            continue
        if spec.simplify:
            ss.simplifySolution()
        states = path_states(ss.getSolutionPath(), 3)
        if not ss.world.path_valid(states):
            continue  # not certified: not a path
        length = float(np.linalg.norm(np.diff(np.asarray(states), axis=0), axis=1).sum())
        assert length >= ref.length * (1 - 1e-6), (src.key, length, ref.length)
        assert length >= ref.lower - 1e-9
        checked += 1
    # it checked something: most quick 3D scenes give a certified path to compare
    assert tried and checked >= tried // 2, (checked, tried)


def test_movingai_reference_is_the_scenario_optimum():
    src = resolve(f"{SCENES / 'movingai' / 'arena.map.scen'}#30")[0]
    scene = src.load()
    r = reference(scene)
    # the continuous optimum, with the grid graph's (octile) optimum beside it
    assert r.kind == "exact" and r.grid_optimum == scene.reference_length
    assert r.length <= r.grid_optimum + 1e-9


def test_no_certified_path_of_the_example_sweep_beats_its_reference():
    # every planner of the shipped example (reports/example, the quick preset): a
    # certified path shorter than an exact optimum would mean a wrong reference or a
    # wrong certificate
    from benchmarks.harness.store import ResultStore

    from support import REPO

    records = ResultStore(REPO / "reports" / "example" / "runs.jsonl.gz").records()
    checked = 0
    for r in records:
        if r.certified and math.isfinite(r.reference_length_m) and not r.dynamic:
            assert r.length_m >= r.reference_length_m * (1 - 1e-6), (r.run_id, r.reference_kind)
            if math.isfinite(r.reference_lower_m):
                assert r.length_m >= r.reference_lower_m - 1e-9
            checked += 1
    assert checked > 400
