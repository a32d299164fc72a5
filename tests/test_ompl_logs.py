"""The OMPL-format logs, through OMPL's own ``ompl_benchmark_statistics`` into a Planner
Arena database: it must never call a colliding or uncertified run solved."""

from __future__ import annotations

import math
import sqlite3
import subprocess
import sys
from pathlib import Path

from benchmarks.harness.ompl_logs import log_status, write_ompl_logs
from benchmarks.harness.records import RunRecord, RunStatus
from benchmarks.world.ompl_setup import OmplStatus
from potplan.problem import FailureCode

from support import bench_background, free_port


def _rec(planner, scene, index, status, *, solved=False, certified=False, dynamic=False,
         ompl="", code="", collisions=0, limit=0.5, seed=7):
    r = RunRecord(f"{planner}-{scene}-{index}", scene, "s", planner, index, seed,
                  RunStatus(status), solved=solved, certified=certified, dynamic=dynamic,
                  ompl_status=ompl, reason_code=code, collisions=collisions,
                  time_s=0.1, time_limit_s=limit, length_m=1.0 if certified else math.nan,
                  path=[[0.0, 0.0], [1.0, 0.0]])
    r.config = {"range": 1.0, "seed": seed, "goal_bias": None}
    return r


def _records():
    static, dynamic = "/x/wall.yaml", "/x/crosser.yaml"
    return [
        _rec("rrt", static, 0, "solved", solved=True, certified=True, ompl="exact_solution"),
        # the planner claimed an exact solution that collides under the exact swept check
        _rec("rrt", static, 1, "failed", solved=True, ompl="exact_solution",
             code=FailureCode.COLLISION.value),
        _rec("bug1", static, 0, "timeout", code=FailureCode.SIM_BUDGET.value, seed=11),
        _rec("bug1", static, 1, "crash", code=FailureCode.CRASH.value, seed=12),
        # dynamic: reached the goal but collided on the way; and a clean arrival
        _rec("potplan", dynamic, 0, "failed", solved=True, dynamic=True, collisions=3,
             code=FailureCode.COLLISION.value, limit=20.0),
        _rec("potplan", dynamic, 1, "solved", solved=True, certified=True, dynamic=True,
             limit=20.0),
        _rec("rrt", dynamic, 0, "timeout", dynamic=True, limit=20.0),
    ]


def test_log_status_is_a_real_ompl_status_for_every_run():
    got = [log_status(r) for r in _records()]
    assert got == [OmplStatus.EXACT_SOLUTION, OmplStatus.ABORT, OmplStatus.TIMEOUT,
                   OmplStatus.CRASH, OmplStatus.ABORT, OmplStatus.EXACT_SOLUTION,
                   OmplStatus.TIMEOUT]


def test_a_planner_arena_database_says_solved_only_for_certified_runs(tmp_path):
    records = _records()
    meta = {"planners": ["potplan", "rrt", "bug1"], "time_limit_s": 0.5, "seed": 1,
            "memory_limit_mb": 4096, "date": "2026-12-15T00:00:00", "suite_version": "t"}
    logs = write_ompl_logs(records, tmp_path, meta)
    stats = Path(sys.executable).parent / "ompl_benchmark_statistics"
    db = tmp_path / "arena.db"
    res = subprocess.run([str(stats), *map(str, logs), "-d", str(db)], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    with sqlite3.connect(db) as conn:
        rows = conn.execute("SELECT runs.solved, runs.status, plannerConfigs.name FROM runs "
                            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id").fetchall()
        configs = conn.execute("SELECT name, settings FROM plannerConfigs").fetchall()
        limits = dict(conn.execute("SELECT name, timelimit FROM experiments").fetchall())
    assert sorted(s for s, _, _ in rows) == sorted(int(r.succeeded) for r in records)
    assert sum(s for s, _, _ in rows) == 2  # the colliding "solutions" are not solved
    assert {st for _, st, _ in rows} <= {s.code for s in OmplStatus} and \
        all(st != OmplStatus.UNKNOWN.code for _, st, _ in rows)
    # one configuration per planner: the seed is a run attribute, None no setting
    assert len({n for n, _ in configs}) == len(configs) == 3
    assert all("seed" not in (s or "") and "None" not in (s or "") for _, s in configs)
    assert limits == {"s-wall": 0.5, "s-crosser": 20.0}
    # planners in the sweep's order in every log
    for log in logs:
        text = log.read_text().splitlines()
        names = [ln for ln in text if ln in ("potplan", "rrt", "bug1")]
        assert names == [p for p in meta["planners"] if p in names]




def test_benchmark_arena_builds_the_database_and_serves_planner_arena(tmp_path):
    import signal
    import time
    import urllib.error
    import urllib.request

    write_ompl_logs(_records(), tmp_path, {"planners": ["potplan", "rrt", "bug1"]})
    out, err = bench_background("arena", str(tmp_path), "--db-only").communicate(timeout=120)
    assert "wrote" in out and (tmp_path / "arena.db").exists(), err
    with sqlite3.connect(tmp_path / "arena.db") as conn:
        assert conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == len(_records())
    empty = bench_background("arena", str(tmp_path / "none"), "--db-only")
    assert empty.wait(timeout=60) == 2 and "no ompl/*.log" in empty.communicate()[1]
    port = free_port()
    proc = bench_background("arena", str(tmp_path), "--port", str(port))
    try:
        deadline, status = time.monotonic() + 90, None
        while time.monotonic() < deadline and status is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5) as resp:
                    status = resp.status
            except urllib.error.HTTPError as e:  # it serves, but an error: say which
                status = e.code
            except OSError:  # not listening yet
                time.sleep(0.5)
        assert status == 200
    finally:
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=30)
    assert f"Planner Arena on http://127.0.0.1:{port}/" in out
    time.sleep(0.5)
    try:  # the server went with the command
        urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2)
        raise AssertionError("Planner Arena still serving after the command ended")
    except urllib.error.HTTPError as e:  # an answer, even an error, is a server still up
        raise AssertionError(f"Planner Arena still answering (HTTP {e.code})") from None
    except OSError:
        pass


def _anytime(index, certified):
    r = _rec("rrtstar+simplify", "/x/clutter-obstacles10-s0.yaml", index,
             "solved" if certified else "failed", solved=True, certified=certified,
             ompl="exact_solution", code="" if certified else FailureCode.COLLISION.value)
    r.time_s, r.simplification_s, r.raw_length_m = 0.6, 0.1, 1.4
    r.progress = [{"time REAL": 0.05 * k, "best cost REAL": 2.0 - 0.1 * k,
                   "iterations INTEGER": 100.0 * k} for k in (1, 2, 3)]
    return r


def test_anytime_progress_simplification_and_experiment_properties_reach_the_database(
        tmp_path):
    from types import SimpleNamespace

    records = [_anytime(0, True), _anytime(1, False),
               _rec("rrt", "/x/clutter-obstacles10-s0.yaml", 0, "solved", solved=True,
                    certified=True, ompl="exact_solution"),
               _rec("rrt", "/x/clutter-obstacles20-s0.yaml", 0, "failed")]
    for r in records:
        r.set_name = "cluttered"
    scenes = {"/x/clutter-obstacles10-s0.yaml": SimpleNamespace(
                  name="c10", tags=["cluttered", "family:clutter", "obstacles:10", "convex",
                                    "robot:square"]),
              "/x/clutter-obstacles20-s0.yaml": SimpleNamespace(
                  name="c20", tags=["cluttered", "family:clutter", "obstacles:20", "star",
                                    "robot:square"])}
    logs = write_ompl_logs(records, tmp_path, {"planners": ["rrtstar+simplify", "rrt"]}, scenes)
    stats = Path(sys.executable).parent / "ompl_benchmark_statistics"
    db = tmp_path / "arena.db"
    res = subprocess.run([str(stats), *map(str, logs), "-d", str(db)], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    with sqlite3.connect(db) as conn:
        exps = conn.execute("SELECT name, obstacles, scene FROM experiments "
                            "ORDER BY obstacles").fetchall()
        columns = {c[1] for c in conn.execute("PRAGMA table_info(experiments)")}
        runs = conn.execute(
            "SELECT p.name, r.solved, r.time, r.simplification_time, r.solution_length, "
            "r.simplified_solution_length FROM runs r JOIN plannerConfigs p "
            "ON p.id = r.plannerid ORDER BY r.id").fetchall()
        progress = conn.execute("SELECT runid, time, best_cost, iterations FROM progress "
                                "ORDER BY runid, time").fetchall()
    # one problem for the family, its members told apart by their parameters
    assert exps == [("cluttered-clutter", 10, "clutter-obstacles10-s0"),
                    ("cluttered-clutter", 20, "clutter-obstacles20-s0")]
    # a parameter with one value in its problem is left out (Planner Arena's Progress
    # tab fails on one): both members have the same robot
    assert "robot" not in columns and "obstacles" in columns
    simplified = [r for r in runs if r[0] == "rrtstar+simplify"]
    assert [r[1] for r in simplified] == [1, 0]
    # OMPL's convention: time without the simplifier, lengths before and after it;
    # nothing of the colliding run's path is logged as a solution length
    assert simplified[0][2:] == (0.5, 0.1, 1.4, 1.0)
    assert simplified[1][4] is None and simplified[1][5] is None
    assert all(r[3] is None for r in runs if r[0] == "rrt")
    by_run = {}
    for runid, t, cost, iters in progress:
        by_run.setdefault(runid, []).append((round(t, 6), cost, iters))
    first, second = sorted(by_run)
    assert [c for _, c, _ in by_run[first]] == [1.9, 1.8, 1.7]
    assert [i for _, _, i in by_run[first]] == [100, 200, 300]
    # the uncertified run keeps its iterations but no best cost
    assert [c for _, c, _ in by_run[second]] == [None] * 3 and len(by_run) == 2


def test_the_logs_of_a_store_are_the_logs_of_its_records(tmp_path):
    """A sweep's end writes the logs from the store, one scene's runs at a time
    (``locate`` and ``read_at``): the same files as from the records in memory, the
    runs not wanted (another sweep's in the same folder) left out."""
    from benchmarks.harness.ompl_logs import write_ompl_logs_of_store
    from benchmarks.harness.store import ResultStore

    records = _records() + [_rec("rrt[range=2]", "/x/wall.yaml", k, "solved", solved=True,
                                 certified=True) for k in range(2)]
    store = ResultStore(tmp_path / "runs.jsonl")
    for r in records + [_rec("bug1", "/x/other.yaml", 0, "failed")]:
        store.append(r)
    meta = {"planners": ["potplan", "rrt", "bug1"], "date": "2026-12-15T00:00:00"}
    wanted = {r.run_id for r in records}
    (tmp_path / "mem").mkdir()
    expected = write_ompl_logs(records, tmp_path / "mem", meta)
    got = write_ompl_logs_of_store(store, tmp_path, meta, wanted=wanted)
    assert [p.name for p in got] == [p.name for p in expected] and len(got) == 3
    assert [p.read_text() for p in got] == [p.read_text() for p in expected]
    placed = list(store.locate(lite=True))
    assert [r.run_id for r in store.read_at([p for p, _ in placed][::-1], lite=True)] == \
        [r.run_id for _, r in placed][::-1]
    assert all(r.path == [] for r in store.read_at([p for p, _ in placed], lite=True))
    assert next(store.read_at([placed[0][0]])).path == [[0.0, 0.0], [1.0, 0.0]]


def test_tables_are_written_in_chunks_with_one_schema(tmp_path, monkeypatch):
    """``runs.csv``/``runs.parquet`` are written a chunk at a time (a 100,000-run sweep
    never builds one frame): chunked, they are the whole table's; a column empty in the
    first chunk keeps its type; no runs still gives the columns."""
    import pandas as pd

    from benchmarks.harness import export

    records = [_rec("rrt", "/x/wall.yaml", k, "solved", solved=True, certified=True)
               for k in range(5)]
    records[3].message = "a message only in the second chunk"
    records[4].time_s = 2  # an int where floats were: still a float column
    meta = {"suite_version": "t", "machine": {"hostname": "h"}}
    (tmp_path / "whole").mkdir()
    assert export.write_tables(iter(records), tmp_path / "whole", meta) == 5
    monkeypatch.setattr(export, "TABLE_CHUNK", 2)
    assert export.write_tables(iter(records), tmp_path, meta) == 5
    assert (tmp_path / "runs.csv").read_text() == (tmp_path / "whole" / "runs.csv").read_text()
    df = pd.read_parquet(tmp_path / "runs.parquet")
    pd.testing.assert_frame_equal(df, pd.read_parquet(tmp_path / "whole" / "runs.parquet"))
    assert df["message"].tolist()[3] == "a message only in the second chunk"
    assert df["time_s"].dtype == "float64" and df["index"].dtype == "int64"
    assert list(df.columns) == list(export.table_columns())
    assert "path" not in df.columns and df["machine"].tolist() == ["h"] * 5
    export.write_tables([], tmp_path, meta)
    assert list(pd.read_csv(tmp_path / "runs.csv").columns) == list(export.table_columns())
    assert len(pd.read_parquet(tmp_path / "runs.parquet")) == 0


def test_scenes_of_one_file_name_in_two_sets_each_keep_their_own_log(tmp_path):
    # basic/open.yaml and 3d/open.yaml: one log name, where the second log overwrote the
    # first (its runs lost to Planner Arena); each now has its own file, set name first
    flat, solid, again = "/s/basic/open.yaml", "/s/3d/open.yaml", "/s/3d/again/open.yaml"
    records = [_rec("rrt", flat, 0, "solved", solved=True, certified=True),
               _rec("rrt", solid, 0, "timeout"), _rec("rrt", solid, 1, "timeout"),
               _rec("rrt", again, 0, "timeout"), _rec("rrt", "/s/basic/wall.yaml", 0, "timeout")]
    for r, set_name in zip(records, ("basic", "3d", "3d", "3d", "basic")):
        r.set_name = set_name
    logs = write_ompl_logs(records, tmp_path, {"planners": ["rrt"]})
    names = sorted(p.name for p in logs)
    assert len(names) == 4 and names == sorted(p.name for p in (tmp_path / "ompl").iterdir())
    assert "basic-open.log" in names and "wall.log" in names  # an unshared name stays
    runs = {p.name: int(next(x for x in p.read_text().splitlines() if x.endswith(" runs"))
                        .split()[0]) for p in logs}
    assert runs["basic-open.log"] == 1 and sorted(runs.values()) == [1, 1, 1, 2]
