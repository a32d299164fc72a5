"""Warm children (``--isolation run``, the default): a fresh child solves a canned problem
with the run's planner before its run, and its run is recorded exactly as a cold child's
(:mod:`benchmarks.harness.warm_child`)."""

from __future__ import annotations

import os

import pytest
from ompl import base as ob

from baselines import registry
from benchmarks.harness import warm_child
from benchmarks.harness.isolation import Isolation, run_many
from benchmarks.harness.records import RunSpec, run_seed
from benchmarks.world.scenesets import SceneSource

from support import SCENES

BASIC_WALL = str(SCENES / "basic" / "wall.yaml")
BOXES_3D = str(SCENES / "3d" / "boxes150.yaml")

#: where the test's planner writes the name of each problem it is made for (children
#: inherit the path at their fork)
LOG: list = []


class Naming(ob.Planner):
    """Writes the name of the problem it plans for, then gives up."""

    def __init__(self, si, name: str):
        super().__init__(si, "Naming")
        with open(LOG[0], "a") as f:
            f.write(name + "\n")

    def solve(self, ptc):
        return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)


@pytest.fixture
def naming(tmp_path):
    LOG[:] = [str(tmp_path / "made.txt")]
    registry.register("t-naming", lambda si, problem, config: Naming(si, problem.name), None,
                      "t-naming")
    yield tmp_path / "made.txt"
    registry.unregister("t-naming")


def spec(planner, index=0, scene=BASIC_WALL, time_limit=2.0):
    return RunSpec(scene, planner, index, run_seed(1, scene, planner, index), time_limit,
                   2048, "basic")


@pytest.mark.parametrize("isolation, made", [
    (Isolation.RUN, ["warm-up-2d", "basic-wall", "warm-up-3d", "3d-boxes150"]),
    (Isolation.COLD, ["basic-wall", "3d-boxes150"]),
    (Isolation.WORKER, ["basic-wall", "3d-boxes150"])])
def test_a_warm_child_plans_the_canned_problem_of_its_dimension_first(naming, isolation, made):
    specs = [spec("t-naming"), spec("t-naming", scene=BOXES_3D)]
    records = run_many(specs, jobs=1, isolation=isolation)
    assert [r.run_id for r in records] == [s.run_id for s in specs]  # the warm-up is not one
    assert naming.read_text().split() == made


#: planners whose runs depend on their seed alone
DETERMINISTIC = ["rrtconnect", "rrt", "potplan", "potplan-paper", "bug2", "dwa"]


def test_a_warm_childs_run_is_recorded_as_a_cold_childs():
    specs = [spec(n, i) for i in range(2) for n in DETERMINISTIC]
    warm = {r.run_id: r for r in run_many(specs, jobs=2, isolation=Isolation.RUN)}
    cold = {r.run_id: r for r in run_many(specs, jobs=2, isolation=Isolation.COLD)}
    assert warm.keys() == cold.keys() == {s.run_id for s in specs}
    for run_id, w in warm.items():
        c = cold[run_id]
        assert (w.status, w.path, w.length_m, w.seed, w.motion_checks) == \
            (c.status, c.path, c.length_m, c.seed, c.motion_checks), w.planner
        assert w.status == "solved", w.planner


def test_the_warm_up_is_bounded_and_only_for_planners_it_applies_to():
    slow = RunSpec(BASIC_WALL, "rrtstar", 0, 7, time_limit_s=30.0, sim_limit_s=60.0)
    canned = warm_child.warm_up_spec(slow)
    assert canned.scene == "<warm-up 2d>" and canned.planner == "rrtstar"
    assert (canned.time_limit_s, canned.sim_limit_s) == (warm_child.WARM_UP_S,) * 2
    assert canned.seed == slow.seed and canned.memory_limit_mb == slow.memory_limit_mb
    quick = warm_child.warm_up_spec(RunSpec(BOXES_3D, "rrtconnect", 0, 7, time_limit_s=0.01))
    assert (quick.scene, quick.time_limit_s, quick.sim_limit_s) == ("<warm-up 3d>", 0.01, 0.0)
    # the human replay plans nothing, and a name no planner has is the run's to record
    assert warm_child.warm_up_spec(RunSpec(BASIC_WALL, "human", 0, 7)) is None
    assert warm_child.warm_up_spec(RunSpec(BASIC_WALL, "no-such-planner", 0, 7)) is None


def test_the_canned_problems_are_solvable_and_in_no_scene_set():
    scenes = warm_child.canned_scenes()
    assert {d: s.dim for d, s in scenes.items()} == {2: 2, 3: 3}
    names = {SceneSource(p).load().name for p in SCENES.glob("*/*.yaml")}
    assert not names & {s.name for s in scenes.values()}
    assert all(s.is_dynamic is False and not s.rotates for s in scenes.values())


def test_a_planner_that_kills_its_warm_up_is_recorded_as_its_runs_crash():
    # the deviation the module states: the canned problem's crash ends the run's child
    registry.register("t-abort-warm", lambda si, problem, config: _abort_if_canned(si, problem),
                      None, "t-abort-warm")
    try:
        (rec,) = run_many([spec("t-abort-warm")], jobs=1, isolation=Isolation.RUN)
        (cold,) = run_many([spec("t-abort-warm")], jobs=1, isolation=Isolation.COLD)
    finally:
        registry.unregister("t-abort-warm")
    assert rec.status == "crash" and "SIGABRT" in rec.message
    assert cold.status == "solved"


def _abort_if_canned(si, problem):
    if problem.name.startswith("warm-up"):
        os.abort()
    return registry.get("rrtconnect").make(si, problem, None)


@pytest.mark.parametrize("isolation, says", [
    ("run", "first solved a canned problem"), ("cold", "first-touch costs")])
def test_a_sweep_records_whether_its_children_were_warm_and_its_report_says_so(
        tmp_path, isolation, says):
    import json

    from support import bench

    out = tmp_path / isolation
    res = bench("run", BASIC_WALL, "--planners", "rrtconnect", "--out", str(out),
                "--isolation", isolation, "-q")
    assert res.returncode == 0, res.stderr
    meta = json.loads((out / "meta.json").read_text())
    assert meta["isolation"] == isolation
    assert (meta["warm_up"] is not None) == (isolation == "run")
    assert says in (out / "report.html").read_text()


class Exiting(ob.Planner):
    def __init__(self, si):
        super().__init__(si, "Exiting")

    def solve(self, ptc):
        raise SystemExit(4)  # a planner that leaves the process its own way


def test_a_planner_that_exits_in_its_warm_up_is_recorded_as_in_a_cold_child():
    registry.register("t-exit", lambda si, problem, config: Exiting(si), None, "t-exit")
    try:
        (warm,) = run_many([spec("t-exit")], jobs=1, isolation=Isolation.RUN)
        (cold,) = run_many([spec("t-exit")], jobs=1, isolation=Isolation.COLD)
    finally:
        registry.unregister("t-exit")
    assert (warm.status, warm.message) == (cold.status, cold.message)
    assert warm.status == "error"
