"""What the README promises of ``benchmark``, each exercised through the command a user
types (subprocesses, real output), so a broken promise fails a test.

Covered elsewhere: ``--sweep FILE`` and "scenes on the command line win"
(test_honesty, test_presets), a colliding exact solution counted as a failure with
reason ``collision`` (test_honesty), ``--resume`` after ``kill -9`` and a second writer
(test_run_cli), another schema version refused (test_honesty), a lost scheduler or
worker (test_cluster)."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from support import REPO, bench, meta, records

WALL = "scenes/basic/wall.yaml"
OPEN = "scenes/basic/open.yaml"
CROSSER = "scenes/dynamic/one-crosser.yaml"

#: planners that fault on purpose, written per test into its folder (a module under
#: tests/ would be imported by doctest collection and register them in the test process)
FAULTY = textwrap.dedent('''
    import ctypes

    from ompl import base as ob

    from baselines.registry import PlannerKind, register

    class Segfault(ob.Planner):
        def __init__(self, si):
            super().__init__(si, "Segfault")

        def solve(self, ptc):
            ctypes.string_at(0)  # reads address 0: SIGSEGV

    class Hungry(ob.Planner):
        def __init__(self, si):
            super().__init__(si, "Hungry")

        def solve(self, ptc):
            import numpy as np

            blocks = []  # address space, untouched: the limit is met at once, not after
            while True:  # gigabytes of page faults (a bytearray once outlasted 12 s in CI)
                blocks.append(np.empty(64 * 1024 * 1024, dtype=np.uint8))

    register("t-segv", lambda si, problem, config: Segfault(si), kind=PlannerKind.SAMPLING)
    register("t-hungry", lambda si, problem, config: Hungry(si), kind=PlannerKind.SAMPLING)
''')


@pytest.fixture
def faulty(tmp_path):
    path = tmp_path / "faulty.py"
    path.write_text(FAULTY)
    return path


def by_planner(out) -> dict[str, dict]:
    return {r["planner"]: r for r in records(out)}


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """One sweep several promises are read from (each test that changes it works on a
    copy): bug2 (a simulated drive) and RRT-Connect (an offline solve) on the wall scene,
    with a 45 s simulation budget and a 3072 MB memory limit."""
    out = tmp_path_factory.mktemp("promises") / "sweep"
    res = bench("run", WALL, "--planners", "bug2,rrtconnect", "--sim-time-limit", "45",
                "--memory-limit", "3072", "--out", out)
    assert res.returncode == 0, res.stderr
    return out


def copy_of(folder, tmp_path):
    import shutil

    return Path(shutil.copytree(folder, tmp_path / folder.name))


# -- faults end only their own run ----------------------------------------------------------
def test_a_segfaulting_planner_is_a_crash_and_the_sweep_goes_on(tmp_path, faulty):
    out = tmp_path / "r"
    res = bench("run", WALL, "--planners", "t-segv,rrtconnect", "--plugin", faulty,
                "--out", out, "-q")
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stdout + res.stderr and "Fatal Python" not in res.stderr
    recs = by_planner(out)
    crash = recs["t-segv"]
    assert crash["status"] == "crash" and "SIGSEGV" in crash["message"]
    assert crash["solved"] is False and crash["certified"] is False
    assert recs["rrtconnect"]["status"] == "solved" and recs["rrtconnect"]["certified"]


def test_memory_limit_bounds_each_run_and_is_recorded(tmp_path, faulty, sweep):
    out = tmp_path / "r"
    res = bench("run", WALL, "--planners", "t-hungry", "--plugin", faulty,
                "--memory-limit", "3072", "--out", out, "-q")
    assert res.returncode == 0, res.stderr
    (hungry,) = records(out)
    assert hungry["status"] == "memory", hungry
    assert hungry["message"] == "out of memory (limit 3072 MB)"
    assert hungry["memory_limit_mb"] == 3072 and hungry["reason_code"] == "memory"
    shared = by_planner(sweep)["rrtconnect"]
    assert shared["status"] == "solved"  # the same limit, a run within it
    assert shared["memory_limit_mb"] == 3072
    # the limit is part of the run's identity: another limit is another run
    assert _run_id_with(shared, sweep, memory_limit_mb=4096) != shared["run_id"]
    assert _run_id_with(shared, sweep) == shared["run_id"]


def _run_id_with(stored: dict, folder, **changed) -> str:
    """The run id of the stored run's spec with some fields changed (the spec rebuilt
    as ``benchmark replay`` rebuilds it: the perception model is the sweep's)."""
    import dataclasses

    from benchmarks.harness.records import RunSpec
    from benchmarks.harness.store import ResultStore

    (rec,) = [r for r in ResultStore(folder / "runs.jsonl").records()
              if r.run_id == stored["run_id"]]
    spec = RunSpec.of_record(rec, meta(folder).get("perception", "sensor"))
    return dataclasses.replace(spec, **changed).run_id


# -- what the planners are told -------------------------------------------------------------
def test_perception_reaches_the_map_based_planners_and_the_run_id(tmp_path):
    runs = {}
    for model, planners in (("sensor", "potplan-paper,bug2"), ("oracle", "potplan-paper")):
        out = tmp_path / model
        res = bench("run", CROSSER, "--planners", planners, "--perception", model,
                    "--out", out, "-q")
        assert res.returncode == 0, res.stderr
        runs[model] = by_planner(out)
        assert meta(out)["perception"] == model
    assert runs["sensor"]["potplan-paper"]["perception"] == "sensor"
    assert runs["oracle"]["potplan-paper"]["perception"] == "oracle"
    # the reactive planner senses with its own beams (the model is for map-based ones)
    assert runs["sensor"]["bug2"]["perception"] == "range-sensor"
    assert runs["sensor"]["potplan-paper"]["run_id"] != runs["oracle"]["potplan-paper"]["run_id"]
    bad = bench("run", CROSSER, "--planners", "potplan", "--perception", "telepathy",
                "--out", tmp_path / "bad")
    assert bad.returncode == 2 and "invalid choice: 'telepathy'" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_sim_time_limit_is_the_drive_budget_of_simulated_planners_only(tmp_path, sweep):
    recs = by_planner(sweep)
    assert recs["bug2"]["sim_limit_s"] == 45.0 and recs["bug2"]["status"] == "solved"
    assert recs["rrtconnect"]["sim_limit_s"] == 0.0  # an offline solve has no drive
    assert _run_id_with(recs["bug2"], sweep) == recs["bug2"]["run_id"]
    assert _run_id_with(recs["bug2"], sweep, sim_limit_s=30.0) != recs["bug2"]["run_id"]
    bad = bench("run", WALL, "--planners", "bug2", "--sim-time-limit", "-1", "--out",
                tmp_path / "bad")
    assert bad.returncode == 2 and "--sim-time-limit" in bad.stderr


# -- resuming -------------------------------------------------------------------------------
def test_resume_flag_runs_only_what_is_missing(tmp_path, sweep):
    out = copy_of(sweep, tmp_path)
    args = [WALL, OPEN, "--planners", "bug2,rrtconnect", "--sim-time-limit", "45",
            "--memory-limit", "3072", "--out", out]
    again = bench("run", *args, "--resume")
    assert again.returncode == 0, again.stderr
    assert f"resuming: 2 of 4 runs already in {out / 'runs.jsonl'}" in again.stdout
    assert [r["scene_key"] for r in records(out)] == ["basic/wall.yaml"] * 2 + \
        ["basic/open.yaml"] * 2
    # (--fresh: tests/test_house.py, test_resume_refuses_a_changed_config_and_fresh_...)


# -- replay ---------------------------------------------------------------------------------
def test_replay_says_not_reproduced_when_the_stored_path_differs(tmp_path, sweep):
    out = copy_of(sweep, tmp_path)
    stored = by_planner(out)["bug2"]
    ok = bench("replay", stored["run_id"], "--out", out)
    assert ok.returncode == 0 and "reproduced: same status and path" in ok.stdout
    # someone's results folder with a path of another shape but the same length
    path = stored["path"]
    moved = [path[0], *[[x, y + 1e-3] for x, y in path[1:-1]], path[-1]]
    if len(path) == 2:
        moved = [path[0], [(path[0][0] + path[1][0]) / 2, (path[0][1] + path[1][1]) / 2 + 0.5],
                 path[1]]
    edited = {**stored, "path": moved}
    (out / "runs.jsonl").write_text(json.dumps(edited, separators=(",", ":")) + "\n")
    changed = bench("replay", stored["run_id"], "--out", out)
    assert changed.returncode == 1, changed.stdout + changed.stderr
    assert "NOT reproduced" in changed.stdout and "path" in changed.stdout
    longer = {**stored, "length_m": stored["length_m"] + 0.5}
    (out / "runs.jsonl").write_text(json.dumps(longer, separators=(",", ":")) + "\n")
    assert bench("replay", stored["run_id"], "--out", out).returncode == 1


# -- the genetic planner's chromosome -------------------------------------------------------
def test_train_ga_writes_the_same_genome_from_the_same_seed(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    for out in (a, b):
        res = bench("train-ga", "--seed", 3, "--population", 4, "--generations", 1,
                    "--out", out)
        assert res.returncode == 0, res.stderr
    assert a.read_bytes() == b.read_bytes()  # deterministic from the seed
    namespace: dict = {}
    exec(compile(a.read_text(), str(a), "exec"), namespace)  # a module the planner imports
    genome = namespace["GENOME"]
    assert len(genome) > 0 and all(isinstance(g, int) for g in genome)
    assert "--seed 3" in a.read_text()


# -- a sweep on a Dask cluster of local processes -------------------------------------------
def test_cluster_local_gives_the_local_sweeps_records(tmp_path, sweep):
    pytest.importorskip("distributed", reason="the [dask] extra is not installed")
    there = tmp_path / "there"
    res = bench("run", WALL, "--planners", "bug2,rrtconnect", "--sim-time-limit", "45",
                "--memory-limit", "3072", "--cluster", "local:2", "--out", there, "-q")
    assert res.returncode == 0, res.stderr[-2000:]
    a = {r["run_id"]: r for r in records(sweep)}
    b = {r["run_id"]: r for r in records(there)}
    assert set(a) == set(b) and len(a) == 2
    for k in a:  # the same seeds, the same deterministic planners: the same results
        assert (a[k]["status"], a[k]["path"]) == (b[k]["status"], b[k]["path"])


# -- the shipped report ---------------------------------------------------------------------
def test_the_shipped_html_report_regenerates_byte_for_byte(tmp_path):
    """``benchmark report reports/example`` rewrites report.html and report.md in place
    with the same bytes (run on a copy: a test never writes into the repository)."""
    import shutil

    example = REPO / "reports" / "example"
    copy = tmp_path / "example"
    shutil.copytree(example, copy, ignore=shutil.ignore_patterns("report.*"))
    res = bench("report", copy)
    assert res.returncode == 0, res.stderr
    for name in ("report.html", "report.md"):
        assert (copy / name).read_bytes() == (example / name).read_bytes(), \
            f"reports/example/{name} is stale: run bash reports/make_example.sh"
