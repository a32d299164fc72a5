"""The Dask path against the forking runner, side by side in one run.

    python benchmarks/perf/cluster.py [--runs 8] [--rounds 5] [--instant 60]

Needs the ``[dask]`` extra.  Both measurements use the same specs through both paths:

1. Throughput: a CPU-bound sweep (bug2, potplan-descent and HIMM on basic and thick
   scenes, fixed work per run) through ``run_many(jobs=2)`` (``--jobs 2``) and through a
   ``LocalCluster`` of 2 single-threaded workers (``--cluster local:2``), in ``--rounds``
   rounds whose order alternates (local first, then the cluster first, ...): on a
   shared VM one round of a few seconds varies by +-20% with the machine's speed, so
   one round each says little.  Prints each round's runs per second and ratio, and the
   ratio of the total times (goal >= 0.9x).
2. Overhead per run: a planner that returns at once, one run at a time (1 job; a
   1-worker cluster), so the difference of the wall times per run is what the Dask path
   adds: task submission, the scene and record round trip, the worker's fork
   (goal < 30 ms).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from benchmarks.harness.cluster import Cluster, ClusterAddress, run_on_cluster
from benchmarks.harness.execute import prepare_scene
from benchmarks.harness.isolation import run_many
from benchmarks.harness.records import RunSpec, run_seed
from benchmarks.world.loader import load_scene
from benchmarks.world.scenesets import scene_key

ROOT = Path(__file__).resolve().parents[2] / "scenes"
#: the instant planner, as a plugin the workers load (they share no files with us)
INSTANT = '''
from ompl import base as ob
from baselines.registry import register

class Instant(ob.Planner):
    def __init__(self, si):
        super().__init__(si, "Instant")

    def solve(self, ptc):
        return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)

register("perf-instant", lambda si, problem, config: Instant(si), None, "perf", replace=True)
'''


def sweep(planners, scenes, runs):
    keys = {s: scene_key(str(s)) for s in scenes}
    return [RunSpec(str(s), p, i, run_seed(0, keys[s], p, i), 30.0, 4096, s.parent.name, keys[s])
            for s in scenes for p in planners for i in range(runs)]


def timed(label, fn, n):
    t0 = time.perf_counter()
    fn()
    wall = time.perf_counter() - t0
    print(f"{label}: {n} runs in {wall:.2f} s = {n / wall:.2f} runs/s "
          f"({wall / n * 1e3:.1f} ms per run)")
    return wall


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=8, help="runs per planner and scene")
    ap.add_argument("--rounds", type=int, default=5, help="throughput rounds (order alternates)")
    ap.add_argument("--instant", type=int, default=60, help="runs of the instant planner")
    args = ap.parse_args(argv)
    paths = [ROOT / "basic" / "boxes.yaml", ROOT / "basic" / "wall.yaml",
             ROOT / "thick" / "block.yaml"]
    scenes = {}
    for p in paths:
        scenes[str(p)] = load_scene(p)
        prepare_scene(str(p), scenes[str(p)])
    specs = sweep(["bug2", "potplan-descent", "himm"], paths, args.runs)
    exec(compile(INSTANT, "instant", "exec"), {})  # the same planner in this process
    instant = sweep(["perf-instant"], [ROOT / "basic" / "wall.yaml"], args.instant)
    plugins = {"instant.py": INSTANT}

    def on_cluster(cluster, todo):
        return lambda: run_on_cluster(cluster, todo, scenes, lambda r: None, plugins)

    with Cluster(ClusterAddress(workers=2)) as cluster:
        run_on_cluster(cluster, specs[:4], scenes, lambda r: None, plugins)  # warm workers
        run_many(specs[:4], jobs=2)
        local = dask = 0.0
        for i in range(args.rounds):
            print(f"round {i + 1}:")
            paths = [("--jobs 2        ", lambda: run_many(specs, jobs=2), "local"),
                     ("--cluster local:2", on_cluster(cluster, specs), "dask")]
            walls = {}
            for label, fn, name in (paths if i % 2 == 0 else paths[::-1]):
                walls[name] = timed(f"  {label}", fn, len(specs))
            print(f"  ratio {walls['local'] / walls['dask']:.2f}x")
            local += walls["local"]
            dask += walls["dask"]
    print(f"throughput ratio cluster / local over {args.rounds} rounds (total times): "
          f"{local / dask:.2f}x (goal >= 0.9)")

    with Cluster(ClusterAddress(workers=1)) as cluster:
        run_on_cluster(cluster, instant[:4], scenes, lambda r: None, plugins)
        local = timed("instant, 1 job     ", lambda: run_many(instant, jobs=1), len(instant))
        dask = timed("instant, 1 worker  ", on_cluster(cluster, instant), len(instant))
    extra = (dask - local) / len(instant) * 1e3
    print(f"Dask overhead per run over the local path: {extra:.1f} ms (goal < 30)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
