"""potplan against RRTConnect through ``benchmark run`` itself: the median compute time
of each scene set and their ratio, as the report's claims see them.

    python benchmarks/perf/sweep_medians.py [--sets basic cluttered thick] [--runs 5]
                                            [--planners potplan,rrtconnect] [--jobs 1]
                                            [--isolation run cold worker] [--repeat 1]

Runs ``python -m benchmarks run SETS --planners A,B --runs N --jobs J -q`` into a
temporary folder (each run in its own child process, as a user's sweep) and prints, per
set, each planner's median ``compute_s`` over its runs and the first planner's median
over the second's (target of the speed issue: <= 1.0 on each set); by default once per
isolation, side by side: a fresh child per run, warmed on a canned problem first
(``--isolation run``, the default of ``benchmark run``), a fresh child that runs only its
run (``cold``: a planner's first solve in a process), and long-lived workers
(``worker``).  ``--repeat N`` makes N sweeps per isolation (the isolations alternated)
and prints each set's ratios and their median: on a shared machine one sweep's ratio
moves by +-15% between consecutive runs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def medians(args, isolation: str) -> dict | None:
    """``benchmark run`` of the sets with ``--isolation isolation``: the median
    ``compute_s`` per (set, planner)."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "benchmarks", "run", *args.sets, "--planners",
               args.planners, "--runs", str(args.runs), "--jobs", str(args.jobs), "--out",
               tmp, "-q", "--isolation", isolation]
        res = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
        if res.returncode != 0:
            print(f"benchmark run exited {res.returncode}: {res.stderr.strip()[-500:]}")
            return None
        records = [json.loads(x) for x in (Path(tmp) / "runs.jsonl").read_text().splitlines()
                   if x]
    by = defaultdict(list)
    for r in records:
        by[(r["set_name"], r["planner"])].append(r["compute_s"])
    return {k: statistics.median(v) for k, v in by.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", nargs="+", default=["basic", "cluttered", "thick"])
    ap.add_argument("--planners", default="potplan,rrtconnect")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--isolation", nargs="+", choices=["run", "cold", "worker"],
                    default=["run", "cold", "worker"], help="one sweep per isolation, side by side")
    ap.add_argument("--repeat", type=int, default=1,
                    help="sweeps per isolation (the isolations alternated); with more than "
                         "one, each set's ratios and their median are printed at the end")
    args = ap.parse_args(argv)
    first, second = args.planners.split(",")[:2]
    ratios = defaultdict(list)  # (isolation, set) -> the ratio of each sweep
    for _ in range(max(1, args.repeat)):
        for isolation in args.isolation:
            med = medians(args, isolation)
            if med is None:
                return 1
            print(f"--isolation {isolation}")
            print(f"{'set':10s} {first + ' ms':>14s} {second + ' ms':>16s} {'ratio':>7s}  "
                  f"(median compute_s, {args.runs} runs per scene, {args.jobs} job(s))")
            for s in args.sets:
                a, b = med.get((s, first)), med.get((s, second))
                if a is None or b is None:
                    print(f"{s:10s} no runs of both planners")
                    continue
                print(f"{s:10s} {a * 1e3:14.2f} {b * 1e3:16.2f} {a / b:6.2f}x")
                ratios[(isolation, s)].append(a / b)
    if args.repeat > 1:
        print(f"ratios over {args.repeat} sweeps (median; the sweeps' own, in order; how "
              "many at most 1.0)")
        for (isolation, s), rs in ratios.items():
            print(f"--isolation {isolation:7s} {s:10s} {statistics.median(rs):5.2f}x  " +
                  " ".join(f"{r:.2f}" for r in rs) + f"  ({sum(r <= 1.0 for r in rs)} of "
                  f"{len(rs)} <= 1.0)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
