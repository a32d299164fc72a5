"""Make ``basic_sweep_before_refactor.json`` from a checkout of commit bc45b46.

Usage: ``python tests/resources/make_basic_golden.py OLD_CHECKOUT OUT.json``, where
OLD_CHECKOUT is ``git worktree add /tmp/before bc45b46``.  Seeds are computed as today's
harness computes them (sweep seed 1, the scene's key ``basic/NAME.yaml``), so the old and
the new harness run the very same runs.
"""

import hashlib
import json
import sys
from pathlib import Path

PLANNERS = ["rrt", "rrt+simplify", "rrtconnect", "rrtconnect+simplify", "potplan",
            "potplan-exact", "potplan-descent", "potplan+smooth", "bug2", "bug1", "bug-sensor",
            "himm", "himm-vff", "apf"]
TIME_LIMIT_S = 20.0


def seed(master, key, planner, index):
    h = hashlib.sha256(f"{master}|{key}|{planner}|{index}".encode()).digest()
    return int.from_bytes(h[:4], "little") & 0x7FFFFFFF


def path_sha(path) -> str:
    rounded = [[round(float(x), 9) for x in q] for q in path]
    return hashlib.sha256(json.dumps(rounded).encode()).hexdigest()[:16]


def main(old: str, out: str) -> None:
    sys.path.insert(0, old)
    from benchmarks.runner import RunSpec, run_many  # the pre-refactor harness

    specs = [RunSpec(str(p), pl, 0, seed(1, f"basic/{p.name}", pl, 0), TIME_LIMIT_S, 4096,
                     "basic")
             for p in sorted(Path(old, "scenes", "basic").glob("*.yaml")) for pl in PLANNERS]
    recs = sorted(run_many(specs, jobs=2), key=lambda r: (r.scene, r.planner))
    rows = [{"scene": "basic/" + Path(r.scene).name, "planner": r.planner, "seed": r.seed,
             "status": r.status, "length_m": r.length_m, "states": len(r.path),
             "path_sha": path_sha(r.path)} for r in recs]
    Path(out).write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
