"""What a ``benchmark`` command costs before and around its work: each command as a user
types it, in a fresh process, against the floor any OMPL script in Python pays
(the interpreter with ``ompl.base`` and ``ompl.geometric`` imported), and optionally
against another checkout of potplan (an older release, run from its own tree).

    python benchmarks/perf/cli_startup.py [--repeat 5] [--against OTHER_CHECKOUT]

Medians of ``--repeat`` runs, alternated command by command (and tree by tree), so a
slow minute of the machine hits every row alike.  The numba cache must be warm (run any
command once first): a cold cache times the compiler, not the start-up.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FLOOR = ("python -c 'from ompl import base, geometric'",
         ["-c", "from ompl import base, geometric"])


def commands(out: Path) -> list[tuple[str, list[str]]]:
    """(label, arguments after ``python``) of each row; ``out`` is scratch space."""
    bench = ["-m", "benchmarks"]
    return [
        ("python -c pass", ["-c", "pass"]),
        FLOOR,
        ("benchmark --help", bench + ["--help"]),
        ("benchmark check scenes/basic/open.yaml", bench + ["check", "scenes/basic/open.yaml"]),
        ("benchmark plan basic/open (rrtconnect)",
         bench + ["plan", "scenes/basic/open.yaml", "--planner", "rrtconnect"]),
        ("benchmark plan basic/open -o PNG (potplan)",
         bench + ["plan", "scenes/basic/open.yaml", "--planner", "potplan", "-o",
                  str(out / "p.png")]),
        ("benchmark run basic/wall, 2 runs, report",
         bench + ["run", "scenes/basic/wall.yaml", "--planners", "rrtconnect,bug2", "-q",
                  "--out", str(out / "sweep")]),
    ]


def time_once(tree: Path, argv: list[str], out: Path) -> float:
    """Wall seconds of one command run from ``tree`` (its code first on the path)."""
    shutil.rmtree(out / "sweep", ignore_errors=True)
    env = {**os.environ, "PYTHONPATH": str(tree), "POTPLAN_SCENES": str(tree / "scenes")}
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, *argv], cwd=tree, env=env,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.perf_counter() - t0
    if done.returncode not in (0, 1):
        raise SystemExit(f"{tree}: {' '.join(argv)} exited {done.returncode}: "
                         f"{done.stderr.strip()[-500:]}")
    return elapsed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--against", type=Path, default=None,
                    help="another potplan checkout to time beside this one")
    args = ap.parse_args(argv)
    trees = [REPO] + ([args.against.resolve()] if args.against else [])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        rows = commands(out)
        for tree in trees:  # once each, untimed: the numba caches and .pyc files are written
            for _, cmd in rows:
                time_once(tree, cmd, out)
        times = {(t, label): [] for t in trees for label, _ in rows}
        for _ in range(args.repeat):
            for label, cmd in rows:
                for tree in trees:
                    times[tree, label].append(time_once(tree, cmd, out))
    med = {k: statistics.median(v) for k, v in times.items()}
    floor = med[REPO, FLOOR[0]]
    print(f"medians of {args.repeat} runs, each in a fresh process; floor = {FLOOR[0]}")
    head = f"{'command':44s} {'this s':>8s} {'/ floor':>8s}"
    if args.against:
        head += f" {'other s':>8s} {'this/other':>11s}"
    print(head)
    for label, _ in rows:
        line = f"{label:44s} {med[REPO, label]:8.2f} {med[REPO, label] / floor:7.2f}x"
        if args.against:
            other = med[args.against.resolve(), label]
            line += f" {other:8.2f} {med[REPO, label] / other:10.2f}x"
        print(line)
    if args.against:
        print(f"other = {args.against}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
