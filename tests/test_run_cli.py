"""``benchmark run`` / ``replay`` / ``list`` as a user runs them."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from support import REPO, SCENES, bench, bench_background, gate_plugin, records, wait_for

SMALL = ["scenes/basic/wall.yaml", "scenes/basic/open.yaml"]
PLANNERS = "rrtconnect,potplan,bug2"


def test_run_stores_every_form_and_prints_a_summary(tmp_path):
    out = tmp_path / "r"
    res = bench("run", *SMALL, "--planners", PLANNERS, "--runs", "2", "--out", str(out))
    assert res.returncode == 0, res.stderr
    recs = records(out)
    assert len(recs) == 2 * 3 * 2
    assert all(r["status"] == "solved" and r["certified"] for r in recs)
    assert len({r["seed"] for r in recs}) == len(recs)  # every run its own seed
    df = pd.read_parquet(out / "runs.parquet")
    assert len(df) == 12 and {"length_ratio", "git_commit", "config", "time_s"} <= set(df)
    assert len(pd.read_csv(out / "runs.csv")) == 12
    meta = json.loads((out / "meta.json").read_text())
    assert meta["seed"] == 1 and meta["versions"]["ompl"].startswith("2.")
    assert "[12/12]" in res.stdout  # plain progress lines when not a terminal
    assert "basic      bug2" in res.stdout and "100%" in res.stdout
    assert "Traceback" not in res.stderr and "leaked" not in res.stderr


def test_ompl_logs_parse_into_a_planner_arena_database(tmp_path):
    out = tmp_path / "r"
    assert bench("run", SMALL[0], "--planners", PLANNERS, "--out", str(out)).returncode == 0
    logs = sorted(str(p) for p in (out / "ompl").glob("*.log"))
    db = tmp_path / "arena.db"
    stats = Path(sys.executable).parent / "ompl_benchmark_statistics"
    res = subprocess.run([str(stats), *logs, "-d", str(db)], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    with sqlite3.connect(db) as conn:
        n = conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        cols = [c[1] for c in conn.execute("PRAGMA table_info(runs)")]
    assert n == 3 and "certified" in cols and "length_ratio" in cols


def test_resume_after_kill_equals_an_uninterrupted_sweep(tmp_path):
    """kill -9 of the harness and its worker mid-sweep, then the same command again:
    exactly the runs stored before the kill are kept, exactly the rest are run, and the
    results equal an uninterrupted sweep's.  The sweep is held at a known run (the gate
    planner on the third scene) while it is killed, so what was stored is known, not
    raced: the 2 scenes before it x 4 planners x 2 runs, plus the third scene's 3 other
    planners' 2 runs each = 22 of 24."""
    gate = tmp_path / "gate"
    plugin = gate_plugin(gate, "thick-block")
    args = [*SMALL, "scenes/thick/block.yaml", "--planners", PLANNERS + ",t-gate", "--runs",
            "2", "--plugin", str(plugin), "--jobs", "1"]
    (gate / "release").touch()
    full = tmp_path / "full"
    assert bench("run", *args, "--out", str(full)).returncode == 0
    (gate / "release").unlink()
    (gate / "reached").unlink()
    cut = tmp_path / "cut"
    proc = bench_background("run", *args, "--out", str(cut), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        wait_for((gate / "reached").exists, "the sweep reaching the gate", proc=proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the harness and its worker, mid-sweep
        proc.wait()
    assert len(records(cut)) == 22
    (gate / "release").touch()
    res = bench("run", *args, "--out", str(cut))
    assert res.returncode == 0 and "resuming: 22 of 24" in res.stdout, res.stdout + res.stderr
    a = {r["run_id"]: r for r in records(full)}
    b = {r["run_id"]: r for r in records(cut)}
    assert set(a) == set(b) and len(records(cut)) == 24
    for k in a:  # deterministic planners: the same results
        assert a[k]["status"] == b[k]["status"]
        assert a[k]["length_m"] == pytest.approx(b[k]["length_m"], abs=1e-9, nan_ok=True)


def test_replay_reproduces_a_run(tmp_path):
    out = tmp_path / "r"
    res = bench("run", SMALL[0], "--planners", "rrtconnect,bug2", "--out", str(out))
    assert res.returncode == 0
    rid = records(out)[0]["run_id"]
    res = bench("replay", rid, "--out", str(out))
    assert res.returncode == 0 and "reproduced" in res.stdout, res.stdout + res.stderr
    bad = bench("replay", rid[:-2], "--out", str(out))
    assert bad.returncode == 2 and "did you mean" in bad.stderr


def test_a_worker_sweep_is_recorded_as_such_and_replays_in_a_fresh_child(tmp_path):
    out = tmp_path / "w"
    res = bench("run", SMALL[0], "--planners", "rrtconnect,bug2", "--out", str(out),
                "--isolation", "worker", "--jobs", "1")
    assert res.returncode == 0, res.stderr
    assert json.loads((out / "meta.json").read_text())["isolation"] == "worker"
    assert "long-lived workers" in (out / "report.html").read_text()
    last = records(out)[-1]  # run by a worker after every other run of the sweep
    res = bench("replay", last["run_id"], "--out", str(out))
    assert res.returncode == 0 and "reproduced" in res.stdout, res.stdout + res.stderr
    both = bench("run", SMALL[0], "--out", str(tmp_path / "c"), "--isolation", "worker",
                 "--cluster", "local:1")
    assert both.returncode == 2 and "--isolation worker" in both.stderr
    assert "Traceback" not in both.stderr and len(both.stderr.strip().splitlines()) == 1


def test_bad_scene_is_reported_and_the_others_still_run(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: b\nworkspace: {min: [0, 0], max: [1, 1]}\n")
    out = tmp_path / "r"
    res = bench("run", SMALL[0], str(broken), "--planners", "rrtconnect", "--out", str(out))
    assert res.returncode == 0
    assert f"{broken}: robot: missing required field" in res.stderr
    assert len(records(out)) == 1
    assert "missing required field" in (out / "problems.txt").read_text()


def test_unknown_names_and_unwritable_output(tmp_path):
    r1 = bench("run", SMALL[0], "--planners", "rrtconect", "--out", str(tmp_path / "a"))
    assert r1.returncode == 2 and "did you mean 'rrtconnect'" in r1.stderr
    r2 = bench("run", "basik", "--out", str(tmp_path / "b"))
    assert r2.returncode == 2 and "did you mean 'basic'" in r2.stderr
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")  # even root cannot create a folder inside a file
    r3 = bench("run", SMALL[0], "--planners", "rrtconnect", "--out", str(blocker / "x"))
    assert r3.returncode == 2 and "--out" in r3.stderr and "cannot create" in r3.stderr
    for r in (r1, r2, r3):
        assert "Traceback" not in r.stderr


def test_progress_bar_with_eta_on_a_terminal(tmp_path):
    import pty

    out = tmp_path / "r"
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "benchmarks", "run", SMALL[0], "--planners",
                             "rrtconnect,bug2", "--out", str(out)], cwd=REPO, env=env,
                            stdout=slave, stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    proc.wait(timeout=120)
    os.close(master)
    text = b"".join(chunks).decode(errors="replace")
    assert proc.returncode == 0
    # one line redrawn in place: set, done/total, rate, ETA, unsolved so far
    assert "\rbasic:" in text and "2/2 [" in text and "run/s" in text and "unsolved" in text
    assert "[1/2] basic/" not in text and "runs/s, ETA" not in text  # no log lines


def test_quiet_prints_only_the_summary_and_verbose_a_line_per_run(tmp_path):
    res = bench("run", SMALL[0], "--planners", "rrtconnect,bug2", "--out",
                str(tmp_path / "r"), "--quiet")
    assert res.returncode == 0
    lines = res.stdout.splitlines()
    assert lines[0].startswith("set ") and "2 of 2 runs stored" in lines[-1]
    assert "runs/s" not in res.stdout and "preset" not in res.stdout
    res = bench("run", SMALL[0], "--planners", "rrtconnect,bug2", "--out",
                str(tmp_path / "v"), "--verbose")
    assert "[1/2] basic/" in res.stdout and "[2/2] basic/" in res.stdout


def test_list():
    res = bench("list")
    assert res.returncode == 0
    assert "potplan" in res.stdout and "bug-sensor" in res.stdout
    assert "thick" in res.stdout and "sensor range" in res.stdout


def test_a_log_gets_a_status_line_every_few_percent_with_rate_eta_and_unsolved():
    import io
    from types import SimpleNamespace

    from benchmarks.cli.progress import Progress

    log = io.StringIO()  # not a terminal
    progress = Progress(100, stream=log)
    for i in range(100):
        progress(SimpleNamespace(succeeded=i % 10 != 0, set_name="noisy"))
    lines = log.getvalue().splitlines()
    assert len(lines) == 20 and lines[-1].startswith("[100/100] ")
    assert "runs/s, ETA 0 s, 10 unsolved so far, set noisy" in lines[-1]
    assert lines[0].startswith("[5/100] ") and "1 unsolved" in lines[0]
