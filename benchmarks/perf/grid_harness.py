"""Large grid maps through the whole harness: ``benchmark run`` on an N x N map under a
memory limit, with each run's peak memory, status and certification.

    python benchmarks/perf/grid_harness.py [--sizes 4096 8192] [--memory-limits 2048 4096]
                                           [--planners potplan,rrtconnect]

For each size it writes a MovingAI ``.map`` (15% random blocked cells, seed 0, the
corners free: the map of ``potplan_grid_scene.py``) and a scene naming it (a 0.8-cell
square robot, corner to corner) into a temporary folder, then runs, as a user would,

    python -m benchmarks run SCENE --planners P --runs 1 --jobs 1 --memory-limit M

and prints, per planner, the run's status, whether it was certified, its compute time
and the peak resident memory of the run's child process (``ru_maxrss``: the planner and
the certifier together), next to the limit, plus the parent's own peak (loading the
map, scheduling, storing).  The limit is the child's address space (``RLIMIT_AS``), so
a run over it fails with MemoryError or SIGABRT instead of finishing.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]


def write_scene(folder: Path, n: int, seed: int = 0, density: float = 0.15) -> Path:
    """An N x N MovingAI map and the scene over it; returns the scene's path."""
    rows = np.random.default_rng(seed).random((n, n)) < density  # row 0 on top
    rows[-3:, :3] = rows[:3, -3:] = False  # start (bottom left) and goal (top right)
    chars = np.where(rows, ord("@"), ord(".")).astype(np.uint8)
    body = b"\n".join(r.tobytes() for r in chars)
    (folder / f"grid{n}.map").write_bytes(
        f"type octile\nheight {n}\nwidth {n}\nmap\n".encode() + body + b"\n")
    scene = folder / f"grid{n}.yaml"
    scene.write_text(
        f"name: grid{n}\nversion: 1\nworkspace: {{min: [0, 0], max: [{n}, {n}]}}\n"
        "robot: {polygon: [[-0.4, -0.4], [0.4, -0.4], [0.4, 0.4], [-0.4, 0.4]]}\n"
        f"start: [0.5, 0.5]\ngoal: [{n - 0.5}, {n - 0.5}]\n"
        f"grid: {{origin: [0, 0], cell_size: 1.0, map: grid{n}.map}}\n")
    return scene


def run_sweep(scene: Path, out: Path, planners: str, limit_mb: int, time_limit: float):
    cmd = [sys.executable, "-m", "benchmarks", "run", str(scene), "--planners", planners,
           "--runs", "1", "--jobs", "1", "--memory-limit", str(limit_mb), "--time-limit",
           str(time_limit), "--out", str(out), "-q"]
    t0 = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    res = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    parent = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    records = []
    runs = out / "runs.jsonl"
    if runs.exists():
        records = [json.loads(x) for x in runs.read_text().splitlines() if x.strip()]
    return res, wall, max(parent, before / 1024), records


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[4096, 8192])
    ap.add_argument("--memory-limits", type=int, nargs="+", default=[2048, 4096],
                    help="MB, one per size")
    ap.add_argument("--planners", default="potplan")
    ap.add_argument("--time-limit", type=float, default=60.0)
    args = ap.parse_args(argv)
    if len(args.memory_limits) != len(args.sizes):
        ap.error("give one --memory-limits value per size")
    print(f"{'map':>10s} {'planner':12s} {'status':10s} {'certified':>9s} {'compute s':>10s} "
          f"{'peak MB':>8s} {'limit MB':>9s} {'parent MB':>10s} {'sweep s':>8s}")
    with tempfile.TemporaryDirectory() as tmp:
        for n, limit in zip(args.sizes, args.memory_limits):
            folder = Path(tmp) / str(n)
            folder.mkdir()
            scene = write_scene(folder, n)
            res, wall, parent, records = run_sweep(scene, folder / "out", args.planners,
                                                   limit, args.time_limit)
            if not records:
                print(f"{n:>5d}^2    no records (exit {res.returncode}): "
                      f"{res.stderr.strip().splitlines()[-1:] or ''}")
                continue
            for r in records:
                certified = str(bool(r.get("certified")))
                print(f"{n:>5d}^2    {r['planner']:12s} {r['status']:10s} "
                      f"{certified:>9s} {r.get('compute_s', float('nan')):10.2f} "
                      f"{r.get('peak_memory_mb', float('nan')):8.0f} {limit:9d} "
                      f"{parent:10.0f} {wall:8.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
