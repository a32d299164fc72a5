"""The planner contract on rotating robots (the shipped se2 set): whatever a planner that
plans for a rotating robot reports solved is certified by the judge; potplan-se2 (ours)
solves the slots with room to turn and says why it fails the tightest; the translating
planners are refused in one line."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import pytest
from ompl import base as ob
from ompl import util as ou

from baselines import registry
from benchmarks.world.ompl_setup import make_setup, path_states, status_name
from benchmarks.world.problem import scene_problem
from benchmarks.world.rigid import RigidWorld
from benchmarks.world.scenesets import resolve

from support import iterations

REPO = Path(__file__).resolve().parent.parent
SCENES = REPO / "scenes"
SE2 = {src.path.name: src.load() for src in resolve("se2", SCENES)}
ROTATING = [s for s in registry.specs() if 2 in s.rotating]


def _solve(spec, scene, config=None, budget=None):
    ou.RNG.setSeed(3)
    ss = make_setup(scene)
    planner = spec.make(ss.getSpaceInformation(), scene_problem(scene), config)
    ss.setPlanner(planner)
    ss.setup()
    if budget is None:
        ptc = ob.plannerNonTerminatingCondition()
    elif spec.name.split("+")[0] == "prm":  # PRM checks its condition in its own thread
        ptc = ob.plannerOrTerminationCondition(  # (tests/test_registry.py: THREADED)
            ob.timedPlannerTerminationCondition(300.0),
            ob.exactSolnPlannerTerminationCondition(ss.getProblemDefinition()))
    else:  # an iteration budget, never a time
        ptc = ob.plannerOrTerminationCondition(
            iterations(budget), ob.exactSolnPlannerTerminationCondition(ss.getProblemDefinition()))
    status = status_name(ss.solve(ptc))
    states = path_states(ss.getSolutionPath(), scene.space) if ss.haveExactSolutionPath() \
        else []
    return status, states, planner


def test_the_se2_set_is_rotating_robots_with_a_certified_reference():
    assert len(SE2) == 24
    for scene in SE2.values():
        assert scene.rotates and scene.reference_length > 0
    assert {s.name for s in registry.specs() if 2 in s.rotating} >= {
        "rrtconnect", "rrt", "prm", "potplan-se2"}


@pytest.mark.parametrize("spec", ROTATING, ids=lambda s: s.name)
def test_what_a_rotating_planner_calls_solved_is_certified(spec):
    scene = SE2["slot-robotell-slack0.25-s0.yaml"]
    budget = None if spec.deterministic and spec.name.startswith("potplan") else 3000
    status, states, planner = _solve(spec, scene, budget=budget)
    if status == "exact_solution":
        assert states[0] == scene.start and states[-1] == pytest.approx(scene.goal)
        assert RigidWorld(scene).path_valid(states), spec.name
    else:
        assert status in ("timeout", "approximate_solution", "infeasible"), status


@pytest.mark.parametrize("name", ["slot-robotbar-slack0.25-s0.yaml",
                                  "slot-robotell-slack0.15-s0.yaml"])
def test_potplan_se2_solves_a_slot_with_room_to_turn(name):
    scene = SE2[name]
    status, states, planner = _solve(registry.get("potplan-se2"), scene)
    assert status == "exact_solution", planner.last_reason
    assert RigidWorld(scene).path_valid(states)
    # not longer than the generator's witness by more than the grid's detours
    from benchmarks.world.poses import travelled

    assert travelled(scene.space, states) <= 1.3 * scene.reference_length


def test_potplan_se2_says_why_the_tightest_slot_defeats_its_slices():
    spec = registry.get("potplan-se2")
    scene = SE2["slot-robotbar-slack0.05-s0.yaml"]
    config = dataclasses.replace(spec.config, refine=False)
    status, _, planner = _solve(spec, scene, config)
    assert status == "infeasible"
    assert "infinite" in planner.last_reason and planner.last_reason_code.value


def test_benchmark_plan_refuses_a_translating_planner_on_a_rotating_robot():
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    scene = "scenes/se2/slot-robotbar-slack0.25-s0.yaml"
    out = subprocess.run([sys.executable, "-m", "benchmarks", "plan", scene, "--planner",
                          "bug2"], cwd=REPO, env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "plans for a translating robot only (no SE(2))" in out.stderr
    # 1 s (plan's default) was once too short under CI's coverage; the limit is not the test
    ok = subprocess.run([sys.executable, "-m", "benchmarks", "plan", scene, "--planner",
                         "potplan-se2", "--time-limit", "60"], cwd=REPO, env=env,
                        capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0 and "certified  yes" in ok.stdout, ok.stdout + ok.stderr


def test_a_rotating_sweep_reports_not_applicable_planners_and_ompl_lengths(tmp_path):
    import json

    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    out = tmp_path / "res"
    res = subprocess.run([sys.executable, "-m", "benchmarks", "run",
                          "scenes/se2/slot-robotbar-slack0.25-s0.yaml", "--planners",
                          "potplan-se2,bug2", "--out", str(out), "-q"], cwd=REPO, env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    (record,) = [json.loads(x) for x in (out / "runs.jsonl").read_text().splitlines()]
    assert record["planner"] == "potplan-se2" and record["certified"]
    assert record["state_length"] > record["length_m"] > 0  # the turns count in OMPL's
    html = (out / "report.html").read_text()
    assert "Not applicable here (never run, not counted as failures): bug2 (plans for a " \
           "translating robot only (no SE(2)))" in html
    (log,) = (out / "ompl").glob("*.log")
    text = log.read_text()
    assert "distance travelled REAL" in text and "solution length REAL" in text
    from benchmarks.harness.ompl_logs import RUN_PROPERTIES

    names = [n for n, _, _ in RUN_PROPERTIES]
    row = [line for line in text.splitlines() if line.count(";") >= len(names) - 1][-1]
    values = dict(zip(names, row.split("; ")))
    assert float(values["solution length"]) == pytest.approx(record["state_length"])
    assert float(values["distance travelled"]) == pytest.approx(record["length_m"])
