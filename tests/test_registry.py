"""The planner contract, checked for every registered planner (like gymnasium's env checks).

Every planner: solves the basic set (or, where its registry entry documents a known
limitation of the algorithm, fails there honestly with a reason); every EXACT_SOLUTION
path is certified by the collision world; the same seed gives the same path; an
already-terminated condition returns at once; an invalid start gives INVALID_START;
``benchmark plan SCENE --planner NAME`` works.
"""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys

import pytest
from ompl import base as ob

from baselines import registry
from benchmarks.world.loader import parse_scene
from benchmarks.world.ompl_setup import make_setup, path_states, status_name
from benchmarks.world.problem import scene_problem
from benchmarks.world.scenesets import resolve
from potplan.problem import FailureCode, ReportingPlanner

from support import BASE_2D, REPO, SCENES, iterations

#: the planners: every entry but the human row (kind REPLAY, a recorded walk that plans
#: nothing; test_the_human_row_refuses_to_plan holds what it does instead)
ALL_SPECS = [s for s in registry.specs() if s.kind is not registry.PlannerKind.REPLAY]
#: the contract on the basic set: planners of a translating robot (the rotating-only ones
#: meet it on the se2 set, tests/test_rigid_contract.py)
SPECS = [s for s in ALL_SPECS if s.translating]
BASIC_BY_KEY = {s.key: s.load() for s in resolve("basic", SCENES)}
BASIC = list(BASIC_BY_KEY.values())
OWN_SEEDED = [s for s in SPECS if s.config is not None and hasattr(s.config, "seed")]


#: planner iterations (evaluations of the termination condition) a contract run gets: an
#: anytime planner (RRT*, BIT*) refines until its budget is spent and reports its path
#: only then, so it gets what finds a first path on every basic scene (RRT* ~0.2 s); every
#: other planner stops at its first exact path or its own verdict long before its budget
ANYTIME_ITERATIONS = 500
ITERATIONS = 200_000
#: planners that evaluate their termination condition in a thread of their own (PRM grows
#: its roadmap in one): a condition written in Python would wait there for the GIL that
#: the solving thread holds.  PRM is not anytime (it returns its first path), so it ends
#: at its first exact path; a C++ time condition is its safety cap only (never reached
#: here: PRM solves each basic scene in milliseconds).
THREADED = {"prm"}
SAFETY_CAP_S = 300.0


def run(spec, scene, iterations_budget=None, config=None):
    """One solve of ``scene`` by ``spec``'s planner under an iteration budget (never the
    clock: the same result on a loaded machine; pytest-timeout is the safety net)."""
    ss = make_setup(scene)
    planner = spec.make(ss.getSpaceInformation(), scene_problem(scene), config)
    ss.setPlanner(planner)
    if iterations_budget is None:
        iterations_budget = ITERATIONS if spec.deterministic else ANYTIME_ITERATIONS
    budget = (ob.timedPlannerTerminationCondition(SAFETY_CAP_S)
              if spec.name.split("+")[0] in THREADED
              else iterations(iterations_budget))
    ptc = ob.plannerOrTerminationCondition(
        budget, ob.exactSolnPlannerTerminationCondition(ss.getProblemDefinition()))
    status = status_name(ss.solve(ptc))
    states = path_states(ss.getSolutionPath(), scene.dim) if ss.haveExactSolutionPath() else []
    if status == "exact_solution" and spec.simplify:
        ss.simplifySolution()
        states = path_states(ss.getSolutionPath(), scene.dim)
    return status, states, ss, planner


def reason_of(planner) -> str:
    assert isinstance(planner, ReportingPlanner), "every registered planner meets the protocol"
    return planner.last_reason


def test_registry_names_every_planner_the_issue_lists():
    names = set(registry.names())
    for n in ("potplan", "rrt", "rrtconnect", "rrtstar", "prm", "bitstar", "rrtconnect+simplify",
              "bug1", "bug2", "bug-sensor", "himm", "himm-vff", "apf"):
        assert n in names


def test_unknown_name_suggests_the_closest():
    with pytest.raises(registry.UnknownPlannerError, match="did you mean 'rrtconnect'"):
        registry.get("rrtconect")


def test_adding_a_planner_is_one_call():
    from ompl import geometric as og

    spec = registry.register("test-rrt", lambda si, scene, config: og.RRT(si), None, "a test")
    try:
        assert "test-rrt" in registry.names()
        status, states, ss, _ = run(spec, BASIC[0])
        assert status == "exact_solution"
    finally:
        registry.unregister("test-rrt")


#: the failures a documented limitation causes: local minima and traps, by typed code
LIMITATION_CODES = {FailureCode.LOCAL_MINIMUM, FailureCode.TRAPPED,
                    FailureCode.THICKER_THAN_SENSOR_RANGE, FailureCode.GOAL_UNREACHABLE}


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_solves_the_basic_set_with_certified_paths(spec):
    failures = []
    for key, scene in BASIC_BY_KEY.items():
        # an iteration budget, not a time (see ITERATIONS): the status is what is asserted
        status, states, ss, planner = run(spec, scene)
        if status == "exact_solution":
            assert states[0] == scene.start and states[-1] == scene.goal, scene.name
            assert ss.world.path_valid(states), f"{spec.name} on {scene.name}: collides"
        else:
            assert status == "approximate_solution" and reason_of(planner), (spec.name, key)
            assert planner.last_reason_code in LIMITATION_CODES, (spec.name, key)
            failures.append(key)
    # a planner fails exactly where its documented limitation says it does, nowhere else
    assert sorted(failures) == sorted(spec.expected_failures), spec.name
    assert bool(spec.expected_failures) <= bool(spec.limitation)


@pytest.mark.parametrize("spec", OWN_SEEDED + [s for s in SPECS if s.name.startswith("potplan")],
                         ids=lambda s: s.name)
def test_same_seed_same_path(spec):
    scene = BASIC[2]  # boxes
    cfg = dataclasses.replace(spec.config, seed=5) if hasattr(spec.config, "seed") else None
    a = run(spec, scene, config=cfg)[1]
    b = run(spec, scene, config=cfg)[1]
    assert a == b


@pytest.mark.parametrize("name", [s.name for s in SPECS if s.deterministic and
                                  s.config is not None and not hasattr(s.config, "seed")
                                  and not s.name.startswith("potplan")])
def test_ompl_planners_repeat_under_the_same_seed(name):
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    cmd = [sys.executable, "-m", "benchmarks", "plan", "scenes/basic/boxes.yaml", "--planner",
           name, "--seed", "11", "--time-limit", "5"]  # they stop at their first path
    outs = [subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
            for _ in range(2)]
    lengths = [re.search(r"length\s+([\d.]+)", o.stdout).group(1) for o in outs]
    assert lengths[0] == lengths[1], outs[0].stdout


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_terminated_condition_returns_at_once(spec):
    scene = BASIC[1]
    ss = make_setup(scene)
    planner = spec.make(ss.getSpaceInformation(), scene_problem(scene))
    ss.setPlanner(planner)
    ss.setup()
    status = status_name(planner.solve(ob.plannerAlwaysTerminatingCondition()))
    # a condition that has already fired: the planner stops at its first check and says so
    assert status == "timeout" and not ss.haveExactSolutionPath()
    assert planner.last_reason


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_invalid_start(spec):
    scene = parse_scene({**BASE_2D, "obstacles": [{"rectangle": {"min": [4, 4], "max": [6, 6]}}]},
                        "t")
    ss = make_setup(scene)
    si = ss.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    a[0], a[1], b[0], b[1] = 5.0, 5.0, 9.0, 9.0
    ss.setStartAndGoalStates(a, b)
    ss.setPlanner(spec.make(si, scene_problem(scene)))
    status = status_name(ss.solve(1.0))
    # OMPL's BIT*, used unchanged, skips the invalid start and runs out of time instead
    expected = "timeout" if spec.name.startswith("bitstar") else "invalid_start"
    assert status == expected
    assert not ss.haveExactSolutionPath()


def test_the_human_row_refuses_to_plan(tmp_path):
    spec = registry.get("human")
    scene = BASIC[0]
    ss = make_setup(scene)
    planner = spec.make(ss.getSpaceInformation(), scene_problem(scene))
    ss.setPlanner(planner)
    assert status_name(ss.solve(1.0)) == "abort" and not ss.haveExactSolutionPath()
    assert "plans nothing" in reason_of(planner)
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    out = subprocess.run([sys.executable, "-m", "benchmarks", "plan", "scenes/basic/open.yaml",
                          "--planner", "human"], cwd=REPO, env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "human is no planner" in out.stderr


@pytest.mark.parametrize("name", [s.name for s in SPECS])
def test_benchmark_plan_works_for_each(name, tmp_path):
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    out = subprocess.run([sys.executable, "-m", "benchmarks", "plan", "scenes/basic/open.yaml",
                          "--planner", name, "--time-limit", "2", "-o", str(tmp_path / "p.png")],
                         cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "certified  yes" in out.stdout and (tmp_path / "p.png").exists()
