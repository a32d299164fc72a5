"""What a fresh child costs a solve: each planner's first solve in a child forked from a
runner that holds every kernel and scene (as ``benchmark run --isolation cold`` forks
one per run), against its second and third solves in the same child (as after the
warm-up of ``--isolation run``, the default, or in a long-lived worker,
``--isolation worker``), with the page faults each solve took.

    python benchmarks/perf/cold_child.py [SCENE ...] [--planners potplan,rrtconnect]
                                         [--children 7]

Per scene and planner: the median over ``--children`` children of the first, second
and third solve's time and minor page faults (copy-on-write copies of the runner's
pages and fresh pages), each on a fresh ``SimpleSetup`` as ``benchmark run`` builds it.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import resource
import statistics
import time
from pathlib import Path

from ompl import base as ob
from ompl import util as ou

from baselines import registry
from benchmarks.harness.execute import preload, preload_planners, prepare_scene
from benchmarks.world.loader import load_scene
from benchmarks.world.ompl_setup import make_setup
from benchmarks.world.problem import scene_problem

ROOT = Path(__file__).resolve().parents[2] / "scenes"


def one_solve(scene, name: str) -> tuple[float, int]:
    """Seconds and minor page faults of one solve on a fresh setup."""
    spec = registry.get(name)
    ss = make_setup(scene)
    ss.setPlanner(spec.make(ss.getSpaceInformation(), scene_problem(scene), spec.config))
    ss.setup()
    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    t0 = time.perf_counter()
    ss.solve(ob.timedPlannerTerminationCondition(10.0))
    dt = time.perf_counter() - t0
    return dt, resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0


def in_child(scene, name: str, seed: int) -> list:
    """Three solves in a freshly forked child: [(seconds, faults)] * 3."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        ou.RNG.setSeed(seed)
        ou.setLogLevel(ou.LOG_NONE)
        os.write(w, json.dumps([one_solve(scene, name) for _ in range(3)]).encode())
        os._exit(0)
    os.close(w)
    data = b""
    while chunk := os.read(r, 1 << 16):
        data += chunk
    os.close(r)
    os.waitpid(pid, 0)
    return json.loads(data)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="*", default=["basic/boxes.yaml", "cluttered/dense-1.yaml"])
    ap.add_argument("--planners", default="potplan,rrtconnect")
    ap.add_argument("--children", type=int, default=7)
    args = ap.parse_args(argv)
    names = args.planners.split(",")
    preload()
    preload_planners(names)
    scenes = {}
    for s in args.scenes:
        path = Path(s) if Path(s).exists() else ROOT / s
        scenes[s] = load_scene(path)
        prepare_scene(s, scenes[s])
    gc.freeze()  # as the runner does before it forks
    print(f"{'scene':24s} {'planner':12s} {'1st ms':>8s} {'faults':>7s} {'2nd ms':>8s} "
          f"{'faults':>7s} {'3rd ms':>8s} {'faults':>7s}  (medians of {args.children} children)")
    for s, scene in scenes.items():
        for name in names:
            runs = [in_child(scene, name, k + 1) for k in range(args.children)]
            cols = []
            for i in range(3):
                cols.append(statistics.median(x[i][0] for x in runs) * 1e3)
                cols.append(statistics.median(x[i][1] for x in runs))
            print(f"{s:24s} {name:12s} " + " ".join(
                f"{c:8.2f}" if k % 2 == 0 else f"{c:7.0f}" for k, c in enumerate(cols)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
