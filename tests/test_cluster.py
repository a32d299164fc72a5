"""Sweeps on a Dask cluster (``--cluster``): the same records as the local runner, the
same isolation inside each task, nothing lost when a worker dies.

Each test starts its own ``LocalCluster(n_workers=2, threads_per_worker=1,
processes=True)`` on 127.0.0.1 and closes it."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import socket
import subprocess
import sys
import textwrap

import pytest

from baselines import registry
from benchmarks.errors import UsageError
from benchmarks.harness.isolation import run_many
from benchmarks.harness.records import RunSpec, RunStatus, run_seed
from benchmarks.world.scene import content_hash
from benchmarks.world.scenesets import resolve

from support import REPO, SCENES, free_port, gate_plugin, wait_for

distributed = pytest.importorskip("distributed", reason="the [dask] extra is not installed")

from benchmarks.harness.cluster import (  # noqa: E402
    Cluster,
    ClusterAddress,
    run_on_cluster,
)

#: a planner that ignores its termination condition (hangs), and one that is slow
PLUGIN = textwrap.dedent('''
    import time
    from ompl import base as ob
    from baselines.registry import PlannerKind, register

    class Hang(ob.Planner):
        def __init__(self, si):
            super().__init__(si, "Hang")

        def solve(self, ptc):
            time.sleep(600)  # ignores ptc

    class Slow(ob.Planner):
        def __init__(self, si):
            super().__init__(si, "Slow")

        def solve(self, ptc):
            time.sleep(0.4)
            return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)

    register("t-hang", lambda si, problem, config: Hang(si), kind=PlannerKind.SAMPLING)
    register("t-slow", lambda si, problem, config: Slow(si), kind=PlannerKind.SAMPLING)
''')


def specs_for(set_name, planners, time_limit=0.5):
    out, scenes = [], {}
    for src in resolve(set_name, SCENES):
        scene = src.load()
        scenes[src.id] = scene
        for name in planners:
            h = registry.get(name).config_hash() if name in registry.names() else "x"
            out.append(RunSpec(src.id, name, 0, run_seed(1, src.key, name, 0), time_limit,
                               4096, src.set_name, src.key, content_hash(scene), h))
    return out, scenes


@pytest.fixture(scope="module")
def cluster():
    with Cluster(ClusterAddress(workers=2)) as c:
        yield c


def collect(cluster, specs, scenes, **kw):
    got = []
    run_on_cluster(cluster, specs, scenes, got.append, **kw)
    return got


def test_the_cluster_address_is_local_n_or_a_scheduler():
    assert ClusterAddress.parse("local:3") == ClusterAddress(workers=3)
    assert ClusterAddress.parse("tcp://10.0.0.2:8786").scheduler == "tcp://10.0.0.2:8786"
    for bad in ("local:0", "local:x", "10.0.0.2:8786", "tcp://:8786", "tcp://host"):
        with pytest.raises(UsageError, match="--cluster"):
            ClusterAddress.parse(bad)


def test_a_basic_sweep_on_the_cluster_gives_the_local_runners_records(cluster):
    # a limit no run comes near on a loaded machine: the same statuses are then certain
    # a variant too: each worker rebuilds it from its name
    specs, scenes = specs_for("basic", ["potplan", "potplan[directions=16]", "bug2",
                                        "rrtconnect"], time_limit=5.0)
    from benchmarks.harness.execute import remember_scene

    for sid, scene in scenes.items():
        remember_scene(sid, scene)
    local = {r.run_id: r for r in run_many(specs, jobs=2)}
    remote = {r.run_id: r for r in collect(cluster, specs, scenes)}
    assert set(remote) == set(local) == {s.run_id for s in specs}  # each run once
    for rid, r in remote.items():
        mine = local[rid]
        assert (r.seed, r.status, r.planner, r.scene) == \
            (mine.seed, mine.status, mine.planner, mine.scene)
        assert r.host == mine.host == socket.gethostname()  # where each run ran
        if registry.get(r.planner).deterministic:
            assert r.path == mine.path and r.length_m == mine.length_m


def test_a_hung_planner_is_killed_at_its_limit_inside_its_task(cluster):
    specs, scenes = specs_for("basic", ["t-hang"], time_limit=0.3)
    (rec,) = collect(cluster, specs[:1], scenes, plugins={"hang.py": PLUGIN}, grace_s=0.5)
    assert rec.status is RunStatus.TIMEOUT and "killed" in rec.message


def test_a_worker_killed_mid_sweep_loses_no_run_and_doubles_none(cluster):
    specs, scenes = specs_for("basic", ["t-slow"])
    specs += [dataclasses.replace(s, index=1, seed=s.seed + 1) for s in specs]
    pids = list(cluster.client.run(os.getpid).values())
    got = []

    def on_record(rec):
        got.append(rec)
        if len(got) == 2:  # mid-sweep: kill -9 one worker process
            os.kill(pids[0], signal.SIGKILL)

    run_on_cluster(cluster, specs, scenes, on_record, plugins={"slow.py": PLUGIN})
    ids = [r.run_id for r in got]
    assert sorted(ids) == sorted(s.run_id for s in specs) and len(ids) == len(set(ids))
    assert {r.status for r in got} == {RunStatus.TIMEOUT}, [r.message for r in got]  # its own end


def _stored_ids(runs) -> list[str]:
    if not runs.exists():
        return []
    return [json.loads(line)["run_id"] for line in runs.read_text().splitlines()
            if line.strip().endswith("}")]


def test_a_killed_client_resumes_when_its_command_is_rerun(cluster, tmp_path):
    """kill -9 the client (``benchmark run --cluster tcp://...``) mid-sweep: the same
    command again runs only what is missing; every run is stored once and the first
    client's records are kept as they were.  The gate planner holds one run (on
    ``basic-wall``) while the cluster's other worker finishes the other 13 of 14, so the
    kill lands at a known point: 13 stored."""
    gate = tmp_path / "gate"
    plugin = gate_plugin(gate, "basic-wall")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "benchmarks", "run", "basic", "--planners", "t-gate,bug2",
           "--plugin", str(plugin), "--cluster", cluster.client.scheduler.address,
           "--time-limit", "300", "--out", str(out)]  # the held run is never killed
    first = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    runs = out / "runs.jsonl"
    try:
        wait_for(lambda: (gate / "reached").exists() and len(_stored_ids(runs)) == 13,
                 "13 runs stored and the 14th held at the gate", proc=first)
    finally:
        first.kill()
        first.wait()
    before = runs.read_text()
    kept = _stored_ids(runs)
    assert len(kept) == 13
    (gate / "release").touch()
    again = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr[-2000:]
    assert "resuming: 13 of 14 runs already in" in again.stdout
    ids = _stored_ids(runs)
    assert len(ids) == len(set(ids)) == 14  # 7 scenes x 2 planners, each once
    assert runs.read_text().startswith(before) and ids[:13] == kept


def test_a_lost_scheduler_ends_the_sweep_with_one_line_and_keeps_its_runs(tmp_path):
    """The scheduler (``dask scheduler``, with a ``dask worker`` of 2 processes) is
    killed mid-sweep: the client says so in one line (no traceback), exits 1, and every
    run it stored stays stored."""
    from pathlib import Path

    dask_cli = str(Path(sys.executable).parent / "dask")
    address = f"tcp://127.0.0.1:{free_port()}"
    port = address.rsplit(":", 1)[1]
    scheduler = subprocess.Popen([dask_cli, "scheduler", "--host", "127.0.0.1", "--port",
                                  port, "--no-dashboard"], stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([dask_cli, "worker", address, "--nthreads", "1", "--nworkers",
                               "2", "--no-dashboard"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    gate = tmp_path / "gate"
    plugin = gate_plugin(gate, "basic-wall")
    out = tmp_path / "out"
    try:
        client = subprocess.Popen(
            [sys.executable, "-m", "benchmarks", "run", "basic", "--planners", "t-gate,bug2",
             "--plugin", str(plugin), "--cluster", address, "--time-limit", "300",
             "--out", str(out), "-q"],
            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        runs = out / "runs.jsonl"
        wait_for(lambda: (gate / "reached").exists() and len(_stored_ids(runs)) == 13,
                 "13 runs stored and the 14th held at the gate", proc=client)
        scheduler.kill()
        scheduler.wait()
        _, err = client.communicate(timeout=120)
    finally:
        (gate / "release").touch()  # the held task ends; then its worker is stopped
        for proc in (scheduler, worker):
            proc.kill()
            proc.wait()
    kept = _stored_ids(runs)
    assert len(kept) == 13
    assert client.returncode == 1 and "Traceback" not in err, err[-2000:]
    (line,) = [ln for ln in err.splitlines() if ln.startswith("benchmark run:")]
    assert f"lost the scheduler after {len(kept)} of 14 runs" in line
    assert "run the same command again to resume" in line
    assert len(kept) == len(set(kept))


def test_a_worker_running_other_code_is_refused_with_one_line(cluster, monkeypatch):
    """Records of two versions must never mix in one store: a worker whose code digest
    is not the client's runs nothing, and the sweep stops with a one-line error."""
    import benchmarks.harness.cluster as cluster_module

    specs, scenes = specs_for("basic", ["bug2"])
    monkeypatch.setattr(cluster_module, "code_digest", lambda: "0" * 16)  # the client only
    got = []
    with pytest.raises(UsageError, match="runs other potplan code .* than this client "
                                         r"\(0{16}\): install the same version"):
        run_on_cluster(cluster, specs, scenes, got.append)
    assert got == []
