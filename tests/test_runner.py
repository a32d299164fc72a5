"""The isolated runner: every fault is recorded with its status and the sweep goes on."""

from __future__ import annotations

import dataclasses
import os
import time

import pytest
from ompl import base as ob

from baselines import registry
from benchmarks.harness.isolation import Isolation, run_many
from benchmarks.harness.records import RunRecord, RunSpec, run_seed
from benchmarks.harness.store import ResultStore

from support import SCENES

BASIC_WALL = str(SCENES / "basic" / "wall.yaml")


class Raising(ob.Planner):
    def __init__(self, si):
        super().__init__(si, "Raising")

    def solve(self, ptc):
        raise RuntimeError("planner bug")


class Sleeping(ob.Planner):
    def __init__(self, si):
        super().__init__(si, "Sleeping")

    def solve(self, ptc):
        time.sleep(60)  # ignores ptc


class Hungry(ob.Planner):
    def __init__(self, si):
        super().__init__(si, "Hungry")

    def solve(self, ptc):
        blocks = []
        while True:
            blocks.append(bytearray(64 * 1024 * 1024))


class Aborting(ob.Planner):
    def __init__(self, si):
        super().__init__(si, "Aborting")

    def solve(self, ptc):
        os.abort()


FAULTY = {"t-raise": Raising, "t-sleep": Sleeping, "t-hungry": Hungry, "t-abort": Aborting}


@pytest.fixture(scope="module", autouse=True)
def faulty_planners():
    for name, cls in FAULTY.items():
        registry.register(name, lambda si, scene, config, cls=cls: cls(si), None, name)
    yield
    for name in FAULTY:
        registry.unregister(name)


def spec(planner, index=0, time_limit=1.0, memory=2048, scene=BASIC_WALL):
    return RunSpec(scene, planner, index, run_seed(1, scene, planner, index), time_limit,
                   memory, "basic")


def address_space_mb() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE") // (1024 * 1024)


@pytest.mark.parametrize("isolation", list(Isolation))
def test_faults_are_recorded_and_the_sweep_goes_on(tmp_path, isolation):
    room = address_space_mb() + 600  # the child starts with the parent's mappings
    # the raising and aborting planners fail at once: a generous limit, so that a child
    # slow to start on a loaded machine (coverage, two workers) is not killed first
    specs = [spec("t-raise", time_limit=30.0), spec("t-sleep", time_limit=0.5),
             spec("t-hungry", time_limit=20.0, memory=room), spec("t-abort", time_limit=30.0),
             spec("rrtconnect")]
    store = ResultStore(tmp_path / "results.jsonl")
    assert run_many(specs, jobs=2, grace_s=1.0, on_record=store.append,
                    isolation=isolation) == []  # streamed
    records = store.records()
    by = {r.planner: r for r in records}
    assert by["t-raise"].status == "error" and "planner bug" in by["t-raise"].message
    assert by["t-sleep"].status == "timeout" and "killed" in by["t-sleep"].message
    # a killed run still says whose run it was and on what: the claims select on these
    killed = RunRecord.for_spec(dataclasses.replace(specs[1], scene_tags=("noisy",
                                                                          "misreads:0.3")),
                                "timeout")
    assert killed.scene_tags == ["noisy", "misreads:0.3"] and killed.kind == "sampling"
    assert RunRecord.for_spec(spec("potplan"), "timeout").tags == \
        sorted(registry.get("potplan").tags)
    assert by["t-hungry"].status in ("memory", "crash"), by["t-hungry"]
    assert by["t-hungry"].status == "memory" or "signal" in by["t-hungry"].message
    assert by["t-abort"].status == "crash" and "SIGABRT" in by["t-abort"].message
    ok = by["rrtconnect"]
    assert ok.status == "solved" and ok.certified and ok.length_ratio >= 1.0
    assert ok.reference_kind == "exact" and ok.motion_checks > 0 and ok.path[0] == [0.8, 5.0]
    assert len(store.records()) == 5
    with pytest.raises(ChildProcessError):  # every run's child was reaped (no zombie left)
        os.waitpid(-1, os.WNOHANG)


#: planners whose runs depend on their seed alone (not the anytime ones, which refine
#: for their whole time limit, nor PRM, whose roadmap thread races its solve)
DETERMINISTIC = ["rrt", "rrtconnect", "rrtconnect+simplify", "potplan-paper", "potplan",
                 "potplan+smooth", "bug2", "ga", "dwa"]


def test_worker_runs_equal_fresh_children_whatever_ran_before():
    # one worker runs all of them in turn (its second runs after every planner's first):
    # each run's record is that of a fresh child of the same spec
    specs = [spec(n, i, time_limit=2.0) for i in range(2) for n in DETERMINISTIC]
    worker = run_many(specs, jobs=1, isolation=Isolation.WORKER)
    fresh = {r.run_id: r for r in run_many(specs, jobs=2)}
    assert [r.run_id for r in worker] == [s.run_id for s in specs]  # the sweep's order
    for r in worker:
        f = fresh[r.run_id]
        assert (r.status, r.path, r.length_m, r.seed) == (f.status, f.path, f.length_m,
                                                         f.seed), r.planner
        assert r.status == "solved" or r.planner == "ga", r.planner  # ga: out of time
    with pytest.raises(ChildProcessError):  # every worker ended and was reaped
        os.waitpid(-1, os.WNOHANG)


def test_a_faulty_run_ends_its_worker_and_the_next_run_gets_a_new_one():
    specs = [spec("t-raise", time_limit=30.0), spec("rrtconnect", 0),
             spec("t-abort", time_limit=30.0), spec("rrtconnect", 1),
             spec("t-sleep", time_limit=0.5), spec("potplan")]
    recs = run_many(specs, jobs=1, grace_s=1.0, isolation=Isolation.WORKER)
    assert [r.status for r in recs] == ["error", "solved", "crash", "solved", "timeout",
                                        "solved"]
    fresh = {r.run_id: r.path for r in run_many([specs[1], specs[3]], jobs=2)}  # any order
    assert fresh == {recs[1].run_id: recs[1].path, recs[3].run_id: recs[3].path}


def test_same_seed_reproduces_the_path():
    a, b = run_many([spec("rrtconnect", 3), spec("rrtconnect", 3)], jobs=2)
    assert a.path == b.path and a.length_m == b.length_m
    c = run_many([spec("rrtconnect", 4)])[0]
    assert c.seed != a.seed


def test_reactive_and_potplan_records():
    recs = {r.planner: r for r in run_many([spec("bug2"), spec("potplan")], jobs=2)}
    assert recs["bug2"].status == "solved" and recs["bug2"].counters["hits"] >= 1
    assert recs["bug2"].config["seed"] == recs["bug2"].seed
    assert recs["potplan"].status == "solved" and recs["potplan"].counters["expanded"] > 0
    assert recs["potplan"].config["hull"] == "convex"


def test_invalid_scene_and_wrong_dimension(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\n")
    r1, r2 = run_many([spec("rrtconnect", scene=str(bad)),
                       spec("bug2", scene=str(SCENES / "3d" / "open.yaml"))])
    assert r1.status == "invalid" and "missing required field" in r1.message
    assert r2.status == "invalid" and "3D" in r2.message


def test_store_survives_a_cut_line(tmp_path):
    import dataclasses

    store = ResultStore(tmp_path / "r.jsonl")
    rec = run_many([spec("rrtconnect", 7)])[0]
    other = dataclasses.replace(rec, run_id="another-run", index=rec.index + 1)
    store.append(rec)
    with open(store.path, "a") as f:
        f.write('{"run_id": "half')  # a harness killed mid-write
    # the next record after the cut is stored on a line of its own: resume rests on it
    store.append(other)
    assert [r.run_id for r in store.records()] == [rec.run_id, other.run_id]
    assert store.done_ids() == {rec.run_id, other.run_id}
    store.append(rec)  # a run stored twice is read once
    assert store.path.read_text().count(rec.run_id) == 2
    assert [r.run_id for r in store.records()] == [rec.run_id, other.run_id]


def test_records_separate_compute_travel_and_time_to_goal():
    # like for like: an offline planner's compute is its solve; a reactive planner's is
    # its controller calls only (the simulator's sensing and motion checks are the
    # world's cost, counted apart); travel is the certified path at 1 m/s
    recs = {r.planner: r for r in run_many([spec("potplan", 0, 5.0), spec("bug2", 0, 5.0)],
                                            jobs=2)}
    pp, bug = recs["potplan"], recs["bug2"]
    for r in (pp, bug):
        assert r.status.value == "solved", r.message
        assert r.travel_s == pytest.approx(r.length_m)
        assert r.time_to_goal_s == pytest.approx(r.compute_s + r.travel_s)
    assert pp.compute_s == pp.time_s
    assert 0 < bug.compute_s < bug.time_s
    assert bug.counters["world_s"] > 0
    assert bug.compute_s + bug.counters["world_s"] <= bug.time_s
