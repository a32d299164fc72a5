"""Throughput at corpus scale: ``benchmark run`` on a MovingAI-format corpus of generated
maps and scenarios, runs per second and the harness's overhead per run.

    python benchmarks/perf/corpus.py [--scenarios 10000] [--sizes 256 512 1024]
                                     [--planners potplan,rrtconnect] [--jobs 2]
                                     [--time-limit 1] [--isolation run worker]
                                     [--keep DIR]

The corpus (seeded, written to a temporary folder or ``--keep DIR``): per size, maps of
three kinds in MovingAI's ``.map`` format, ``random`` (20% of the cells blocked),
``rooms`` (rooms of 32 cells with walls and one or two doors each) and ``mixed`` (both),
and a ``.scen`` file per map whose lines share a few goals; the optimal length of each
line (8-connected, no corner cutting: MovingAI's rule) is computed by scipy's Dijkstra
on the map's own graph, one search from each goal, so the lines are MovingAI scenario
lines in every field.  Then, as a user would:

    python -m benchmarks run CORPUS --planners P --jobs J --time-limit T -q --isolation I

and it prints the sweep's wall time, runs per second, the sum of the runs' own solve
times (``time_s``) and the harness's overhead per run: ``(jobs * wall - sum of solve
times) / runs``, i.e. everything that is not a planner's solve: loading and scoring the
scenes, the fork per run, the run's set-up (OMPL, the collision world), certification,
metrics, storage and the sweep's tables and report.  It also prints the steady state,
from the store's growth (sampled every 0.2 s) between the first and the last tenth of
the runs: runs per second and the overhead per run without the sweep's start and end;
and the overhead of a bare ``fork`` and exit of a process as large as the runner.  By
default it sweeps the corpus twice, ``--isolation run`` (a fresh child per run) and
``--isolation worker`` (long-lived workers), and prints their ratio and how many runs
the two recorded alike (status and path, run by run).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
SQRT2 = math.sqrt(2.0)


def random_map(rng, n: int, density: float = 0.2) -> np.ndarray:
    """Blocked cells ``[row, col]`` (row 0 on top)."""
    return rng.random((n, n)) < density


def rooms_map(rng, n: int, room: int = 32) -> np.ndarray:
    """Walls every ``room`` cells with one or two doors of 2-4 cells in each wall piece."""
    b = np.zeros((n, n), dtype=bool)
    for k in range(room, n, room):
        b[k, :] = True
        b[:, k] = True
    for k in range(room, n, room):  # doors in each wall segment between crossings
        for s in range(0, n, room):
            for _ in range(int(rng.integers(1, 3))):
                at = s + int(rng.integers(1, room - 4))
                w = int(rng.integers(2, 5))
                b[k, at:at + w] = False
                at = s + int(rng.integers(1, room - 4))
                b[at:at + w, k] = False
    return b


def mixed_map(rng, n: int) -> np.ndarray:
    return rooms_map(rng, n) | random_map(rng, n, 0.1)


KINDS = {"random": random_map, "rooms": rooms_map, "mixed": mixed_map}


def octile_graph(blocked: np.ndarray):
    """The map's 8-connected graph without corner cutting (scipy CSR, weights 1 and
    sqrt 2): a diagonal move needs both cells beside it free."""
    from scipy.sparse import csr_matrix

    h, w = blocked.shape
    free = ~blocked
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, wts = [], [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ys, xs = np.mgrid[0:h, 0:w]
        ok = (ys + dy < h) & (xs + dx >= 0) & (xs + dx < w)
        ys, xs = ys[ok], xs[ok]
        ty, tx = ys + dy, xs + dx
        good = free[ys, xs] & free[ty, tx]
        if dy and dx:  # no corner cutting
            good &= free[ys + dy, xs] & free[ys, xs + dx]
        a, b = idx[ys[good], xs[good]], idx[ty[good], tx[good]]
        wt = SQRT2 if dy and dx else 1.0
        rows += [a, b]
        cols += [b, a]
        wts += [np.full(a.size, wt), np.full(a.size, wt)]
    return csr_matrix((np.concatenate(wts), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(h * w, h * w))


def scenario_lines(rng, blocked, name: str, count: int, goals: int = 4) -> list[str]:
    """``count`` scenario lines to ``goals`` goals, each with its optimal length."""
    from scipy.sparse.csgraph import dijkstra

    h, w = blocked.shape
    graph = octile_graph(blocked)
    free = np.flatnonzero(~blocked.reshape(-1))
    lines = []
    per_goal = -(-count // goals)
    while len(lines) < count:
        g = int(rng.choice(free))
        dist = dijkstra(graph, indices=g)
        reach = np.flatnonzero(np.isfinite(dist) & (dist > 0))
        if reach.size < per_goal:
            continue
        for s in rng.choice(reach, min(per_goal, count - len(lines)), replace=False):
            sy, sx = divmod(int(s), w)
            gy, gx = divmod(g, w)
            d = float(dist[s])
            lines.append(f"{int(d // 4)}\t{name}\t{w}\t{h}\t{sx}\t{sy}\t{gx}\t{gy}\t{d:.8f}")
    return lines


def write_corpus(folder: Path, scenarios: int, sizes, seed: int = 0,
                 per_map: int = 100) -> int:
    """Maps and scenario files in ``folder``; returns the number of scenario lines."""
    rng = np.random.default_rng(seed)
    maps = -(-scenarios // per_map)
    total = 0
    for m in range(maps):
        n = sizes[m % len(sizes)]
        kind = list(KINDS)[(m // len(sizes)) % len(KINDS)]
        blocked = KINDS[kind](rng, n)
        name = f"{kind}{n}-{m:03d}.map"
        body = "\n".join("".join("@" if c else "." for c in r) for r in blocked)
        (folder / name).write_text(f"type octile\nheight {n}\nwidth {n}\nmap\n{body}\n")
        count = min(per_map, scenarios - total)
        lines = scenario_lines(rng, blocked, name, count)
        (folder / f"{name}.scen").write_text("version 1\n" + "\n".join(lines) + "\n")
        total += len(lines)
    (folder / "README.md").write_text("A generated corpus (benchmarks/perf/corpus.py).\n")
    return total


class StoreWatch(threading.Thread):
    """Counts a growing store's lines every 0.2 s: when each run was stored."""

    def __init__(self, path: Path):
        super().__init__(daemon=True)
        self.path, self.samples, self._done = path, [], threading.Event()

    def run(self) -> None:
        offset, lines = 0, 0
        while not self._done.wait(0.2):
            try:
                with open(self.path, "rb") as f:
                    if os.fstat(f.fileno()).st_size < offset:  # --fresh: a new store
                        offset, lines = 0, 0
                    f.seek(offset)
                    new = f.read()  # only what was appended since the last sample
            except OSError:
                continue
            offset, lines = offset + len(new), lines + new.count(b"\n")
            self.samples.append((time.perf_counter(), lines))

    def stop(self) -> None:
        self._done.set()
        self.join()

    def steady_rate(self, total: int) -> float:
        """Runs per second between the samples at a tenth and nine tenths of ``total``."""
        inside = [(t, k) for t, k in self.samples if total / 10 <= k <= 9 * total / 10]
        if len(inside) < 2 or inside[-1][1] == inside[0][1]:
            return 0.0
        return (inside[-1][1] - inside[0][1]) / (inside[-1][0] - inside[0][0])


def bare_fork_ms(repeat: int = 15) -> float:
    """Fork and exit of a process holding what a run's child holds (potplan's kernels)."""
    code = ("import os, time, statistics\nfrom potplan.planner import warm_up\nwarm_up()\n"
            f"ts = []\nfor _ in range({repeat}):\n    t = time.perf_counter(); p = os.fork()\n"
            "    if p == 0: os._exit(0)\n    os.waitpid(p, 0); ts.append(time.perf_counter() - t)\n"
            "print(statistics.median(ts) * 1e3)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True)
    return float(out.stdout.strip() or "nan")


def sweep(corpus: Path, out: Path, args, isolation: str) -> dict:
    """One ``benchmark run`` of the corpus with ``--isolation isolation``; prints its
    figures and returns its records by run id and its steady-state overhead."""
    cmd = [sys.executable, "-m", "benchmarks", "run", str(corpus), "--planners",
           args.planners, "--jobs", str(args.jobs), "--time-limit", str(args.time_limit),
           "--out", str(out), "-q", "--fresh", "--preset", "full", "--isolation", isolation]
    t0 = time.perf_counter()
    watch = StoreWatch(out / "runs.jsonl")
    watch.start()
    res = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    watch.stop()
    if res.returncode != 0:
        print(f"benchmark run exited {res.returncode}: {res.stderr.strip()[-500:]}")
    if not (out / "runs.jsonl").is_file():
        print(f"no runs stored in {out}")
        return {}
    recs = [json.loads(x) for x in (out / "runs.jsonl").read_text().splitlines() if x]
    solve = sum(r["time_s"] for r in recs if math.isfinite(r.get("time_s", math.nan)))
    n = len(recs)
    print(f"benchmark run --isolation {isolation}: {n:,} runs in {wall:.1f} s on {args.jobs} "
          f"workers = {n / wall:.1f} runs/s")
    for p in args.planners.split(","):
        mine = [r for r in recs if r["planner"] == p]
        ok = sum(r["certified"] for r in mine)
        med = statistics.median(r["time_s"] for r in mine) if mine else math.nan
        print(f"  {p:12s} {len(mine):6,d} runs, {ok:6,d} certified, median solve "
              f"{med * 1e3:.1f} ms")
        ratios = [r["length_ratio"] for r in mine if r["certified"]]
        if ratios:
            print(f"  {'':12s} lengths / the scenario's optimum: {min(ratios):.9f} to "
                  f"{max(ratios):.9f}")
    overhead = (args.jobs * wall - solve) / max(1, n)
    print(f"  harness overhead per run: {overhead * 1e3:.1f} ms (jobs x wall minus the runs' "
          f"solve times, over the runs; target <= 5)")
    rate = watch.steady_rate(n)
    steady = math.nan
    if rate > 0:
        mean_solve = solve / max(1, n)
        steady = args.jobs / rate - mean_solve
        print(f"  steady state (the runs between the first and last tenth, the sweep's "
              f"loading, warm-up and report left out): {rate:.1f} runs/s, overhead per run "
              f"{steady * 1e3:.1f} ms (jobs / rate minus the mean solve, "
              f"{mean_solve * 1e3:.1f} ms)")
    return {"records": {r["run_id"]: r for r in recs}, "steady": steady, "wall": wall}


def agreement(a: dict, b: dict) -> str:
    """How many runs two sweeps of the same corpus recorded alike (status, path)."""
    same = sum(1 for k, r in a.items() if k in b and r["status"] == b[k]["status"]
               and r["path"] == b[k]["path"])
    return f"{same:,} of {len(a):,} runs recorded alike (status and path) in both"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", type=int, default=10000)
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    ap.add_argument("--planners", default="potplan,rrtconnect")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=1.0)
    ap.add_argument("--isolation", nargs="+", choices=["run", "cold", "worker"],
                    default=["run", "worker"], help="one sweep per isolation, side by side")
    ap.add_argument("--keep", type=Path, help="write the corpus and results here")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        corpus = root / "corpus"
        corpus.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        lines = write_corpus(corpus, args.scenarios, args.sizes)
        print(f"corpus: {lines:,} scenarios on {len(list(corpus.glob('*.map')))} maps "
              f"({', '.join(f'{n}^2' for n in args.sizes)}), written in "
              f"{time.perf_counter() - t0:.0f} s")
        done = {m: sweep(corpus, root / f"results-{m}", args, m) for m in args.isolation}
    if not all(done.values()):
        return 1
    if len(done) == 2:
        run, worker = done["run"], done["worker"]
        print(f"worker / run: wall {worker['wall'] / run['wall']:.2f}x, steady-state overhead "
              f"{worker['steady'] / run['steady']:.2f}x; "
              f"{agreement(run['records'], worker['records'])}")
    print(f"for scale: fork and exit of a process holding potplan's kernels: "
          f"{bare_fork_ms():.1f} ms (pid {os.getpid()})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
