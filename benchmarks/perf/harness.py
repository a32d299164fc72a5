"""Harness throughput and overhead, measured side by side in one run.

    python benchmarks/perf/harness.py [--runs 24]

1. Throughput: the same CPU-bound sweep (bug2, potplan-descent and HIMM runs on basic and
   thick scenes, fixed work per run) with 1 worker and with 2 workers; prints runs per
   second and the ratio (target >= 1.8x on 2 cores).
2. Overhead per run: a planner that returns at once, run through the isolated runner;
   prints the wall time per run minus the planner's own solve time: process hand-off,
   scene loading, OMPL set-up, certification and storage (target < 20 ms for a 2D scene).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from ompl import base as ob

from baselines import registry
from benchmarks.harness.execute import remember_scene
from benchmarks.harness.isolation import run_many
from benchmarks.harness.records import RunSpec, run_seed
from benchmarks.harness.store import ResultStore
from benchmarks.world.loader import load_scene
from benchmarks.world.reference import reference
from benchmarks.world.scenesets import scene_key

ROOT = Path(__file__).resolve().parents[2] / "scenes"


class Instant(ob.Planner):
    """Returns TIMEOUT at once: the run is all harness."""

    def __init__(self, si):
        super().__init__(si, "Instant")

    def solve(self, ptc):
        return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)


def sweep(planners, scenes, runs):
    keys = {s: scene_key(str(s)) for s in scenes}
    return [RunSpec(str(s), p, i, run_seed(0, keys[s], p, i), 30.0, 4096, s.parent.name, keys[s])
            for s in scenes for p in planners for i in range(runs)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=4, help="runs per planner and scene")
    args = ap.parse_args(argv)
    scenes = [ROOT / "basic" / "boxes.yaml", ROOT / "basic" / "wall.yaml",
              ROOT / "thick" / "block.yaml"]
    for s in scenes:  # as `benchmark run` does: load and score scenes once, before forking
        scene = load_scene(s)
        reference(scene)
        remember_scene(str(s), scene)
    specs = sweep(["bug2", "potplan-descent", "himm"], scenes, args.runs)
    rates = {}
    run_many(specs[:4], jobs=2)  # warm the file cache and kernels for both measurements
    for jobs in (1, 2):
        t0 = time.perf_counter()
        recs = run_many(specs, jobs=jobs)
        wall = time.perf_counter() - t0
        rates[jobs] = len(recs) / wall
        print(f"{jobs} worker(s): {len(recs)} runs in {wall:.2f} s = {rates[jobs]:.2f} runs/s")
    print(f"throughput ratio 2 workers / 1 worker: {rates[2] / rates[1]:.2f}x (target >= 1.8)")

    registry.register("perf-instant", lambda si, problem, config: Instant(si), None, "perf",
                      replace=True)
    specs = sweep(["perf-instant"], [ROOT / "basic" / "wall.yaml"], 40)
    with tempfile.TemporaryDirectory() as d:
        store = ResultStore(Path(d) / "runs.jsonl")
        t0 = time.perf_counter()
        recs = []
        run_many(specs, jobs=1, on_record=lambda r: (store.append(r), recs.append(r)))
        wall = time.perf_counter() - t0
    solve = statistics.mean(r.time_s for r in recs)
    per_run = wall / len(recs)
    print(f"harness overhead per 2D run: {(per_run - solve) * 1e3:.1f} ms "
          f"(wall {per_run * 1e3:.1f} ms per run, planner {solve * 1e3:.2f} ms; target < 20)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
