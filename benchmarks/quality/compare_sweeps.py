"""Two results folders of the same sweep, run by run: which outcomes differ.

    python benchmarks/quality/compare_sweeps.py BEFORE AFTER

For every run id stored in both (same scene content, planner config, seed and limits),
compares what a refactor must not change: status, certified length, the path state by
state, colliding cycles.  Prints one line per differing run (with both compute times:
a run near its time limit may differ because the machine was busier) and a count per
planner.  Exit 1 when any run differs or the folders do not hold the same run ids.
Not part of the test suite (it needs two sweeps).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections import Counter
from pathlib import Path

from benchmarks.harness.store import ResultStore


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def differences(x, y) -> list[str]:
    """What differs between two records of one run id."""
    out = []
    if x.status != y.status:
        out.append(f"status {x.status.value} -> {y.status.value}")
    if not _same(x.length_m, y.length_m):
        out.append(f"length {x.length_m:.4f} -> {y.length_m:.4f}")
    if x.collisions != y.collisions:
        out.append(f"collisions {x.collisions} -> {y.collisions}")
    if x.path != y.path:
        out.append("path")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    args = ap.parse_args(argv)
    a = {r.run_id: r for r in ResultStore(args.before / "runs.jsonl").records()}
    b = {r.run_id: r for r in ResultStore(args.after / "runs.jsonl").records()}
    common = sorted(set(a) & set(b))
    print(f"{len(a)} and {len(b)} runs, {len(common)} run ids in both")
    per_planner: Counter = Counter()
    for run_id in common:
        x, y = a[run_id], b[run_id]
        diff = differences(x, y)
        if diff:
            per_planner[x.planner] += 1
            print(f"  {x.planner:16s} {x.scene_key:45s} {'; '.join(diff)}  "
                  f"(compute {x.compute_s:.3f} s / {y.compute_s:.3f} s)")
    planners = Counter(a[k].planner for k in common)
    for name in sorted(planners):
        print(f"{name:18s} {per_planner[name]:4d} of {planners[name]:4d} runs differ")
    return int(bool(per_planner) or len(common) != len(a) or len(common) != len(b))


if __name__ == "__main__":
    sys.exit(main())
