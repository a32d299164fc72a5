"""Time potplan's wavefront + A* against other grid planners, side by side in one run.

    pip install '.[perf]'            # pyastar2d and scikit-image, for the comparison
    python benchmarks/perf/potplan_grid.py [--size 1024] [--repeat 7]

On an N x N grid with 15% random obstacles (seeded; corners kept free) and a
corner-to-corner query it times, as medians of ``--repeat`` runs:

- potplan single query: exact distance potentials from the goal, settled in the
  planner's default order (``wave_order="auto"``: with 8 moves ordered toward the start,
  ours: A* from the goal over a ring of narrow buckets), stopped once the start is
  settled, + the path read off the potentials (8 directions, no corner cutting; ours,
  ``read_off``), as the planner runs it;
- potplan ten queries to one goal: one wave (re-keyed to each start and resumed as far
  as it needs), ten paths read off from random starts;
- the same two with A* on the same potentials (``read_off=False``: the planner's search
  when it smooths, and before the read-off);
- potplan with the paper's integer wavefront (moves) + A*, single query;
- potplan with its exact wave in the distance order (``wave_order="distance"``: every
  cell nearer the goal than the start) + A*, single and ten queries;
- pyastar2d (C++ A*, 8-connected), single query and ten queries;
- scikit-image ``MCP_Geometric`` (Cython Dijkstra, fully connected), single query;
- a pure-Python 4-neighbour BFS, for scale;

and the cells waved and expanded by potplan's single query;

then prints ratios against pyastar2d, potplan's memory per cell, and the scaling series
of a single query from 256^2 to 2048^2 (time per cell should stay flat if time grows
linearly with the cell count).  Compilation is excluded (kernels are warmed first).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import deque

import numpy as np

from potplan import PotentialField
from potplan.globalmap.potentials import Potentials, WaveOrder
from potplan.planner import warm_up


def make_grid(n: int, seed: int = 0, density: float = 0.15) -> np.ndarray:
    occ = np.random.default_rng(seed).random((n, n)) < density
    occ[:2, :2] = occ[-2:, -2:] = False
    return occ


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def alternated(fns, repeat: int) -> list[float]:
    """Median times of ``fns``, each run once per round, the rounds' order rotated."""
    times = [[] for _ in fns]
    for r in range(repeat):
        for k in range(len(fns)):
            i = (k + r) % len(fns)
            t0 = time.perf_counter()
            fns[i]()
            times[i].append(time.perf_counter() - t0)
    return [statistics.median(t) for t in times]


def potplan_query(field: PotentialField, start, goal):
    """One query as the planner makes it: the wave from the goal until the start is
    settled, then the path (read off, or A*: the field's ``read_off``)."""
    field.drop_potentials()  # a new goal: the potentials are computed from scratch
    s, g = field.spec.flat(start), field.spec.flat(goal)
    field.potentials(g, until=[s])
    return field.shortest_cells(s, g)


def potplan_multi(field: PotentialField, starts, goal):
    """Ten queries to one goal: the wave resumes as far as each start needs."""
    field.drop_potentials()
    g = field.spec.flat(goal)
    out = []
    for s in starts:
        field.potentials(g, until=[field.spec.flat(s)])
        out.append(field.shortest_cells(field.spec.flat(s), g))
    return out


def potplan_length(field, path) -> float:
    return float(sum(field.lengths[d] for _, d in path[1:])) if path else float("nan")


def python_bfs(occ: np.ndarray, goal) -> np.ndarray:
    n, m = occ.shape
    dist = np.full(occ.shape, -1, dtype=np.int64)
    dist[goal] = 0
    q = deque([goal])
    free = ~occ
    while q:
        x, y = q.popleft()
        d = dist[x, y] + 1
        for nx, ny in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if 0 <= nx < n and 0 <= ny < m and free[nx, ny] and dist[nx, ny] < 0:
                dist[nx, ny] = d
                q.append((nx, ny))
    return dist


def polyline_length(path) -> float:
    p = np.asarray(path, dtype=float)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-scaling", action="store_true")
    args = ap.parse_args(argv)
    try:
        import pyastar2d
        from skimage.graph import MCP_Geometric
    except ImportError as e:
        raise SystemExit(f"needs the perf extra: pip install '.[perf]' ({e})") from None

    warm_up()
    n, rep = args.size, args.repeat
    occ = make_grid(n, args.seed)
    start, goal = (0, 0), (n - 1, n - 1)
    rng = np.random.default_rng(args.seed + 1)
    starts = []
    while len(starts) < 10:
        s = (int(rng.integers(n)), int(rng.integers(n)))
        if not occ[s]:
            starts.append(s)

    t0 = time.perf_counter()
    field = PotentialField.from_occupancy(occ, 8, order=WaveOrder.AUTO)
    build_s = time.perf_counter() - t0
    weights = np.where(occ, np.inf, 1.0).astype(np.float32)
    costs = np.where(occ, -1.0, 1.0)  # MCP: negative = impassable

    rows = head_to_head(pyastar2d, occ, field, weights, start, goal, starts, rep)
    t_pp, t_pp10, t_ast, t_ast10 = rows[0][1], rows[1][1], rows[4][1], rows[5][1]

    def mcp():
        m = MCP_Geometric(costs, fully_connected=True)
        m.find_costs([start], [goal])
        return m.traceback(goal)

    t_mcp = median_time(mcp, max(1, rep // 2))
    rows.append(("skimage MCP_Geometric (Dijkstra)", t_mcp, polyline_length(mcp())))
    paper = PotentialField.from_occupancy(occ, 8, potentials=Potentials.WAVEFRONT)
    t_paper = median_time(lambda: potplan_query(paper, start, goal), rep)
    rows.append(("potplan, paper's wavefront (moves) + A*", t_paper,
                 potplan_length(paper, potplan_query(paper, start, goal))))
    dist = PotentialField.from_occupancy(occ, 8, order=WaveOrder.DISTANCE)
    t_dist = median_time(lambda: potplan_query(dist, start, goal), rep)
    rows.append(("potplan, wave in distance order + read-off", t_dist,
                 potplan_length(dist, potplan_query(dist, start, goal))))
    rows.append(("potplan, distance order, 10 queries", median_time(
        lambda: potplan_multi(dist, starts, goal), rep), float("nan")))
    rows.append(("pure-Python 4-dir BFS", median_time(lambda: python_bfs(occ, goal), 1),
                 float("nan")))

    print_table(rows, n, args.seed, rep, t_ast, t_ast10, t_pp, t_pp10, t_mcp, field, build_s)
    print_waves(field, dist, n, rep)
    if not args.no_scaling:
        print_scaling(args.seed, rep)
    return 0


def head_to_head(pyastar2d, occ, field, weights, start, goal, starts, rep: int) -> list:
    """The rows potplan's targets are read from, alternated round by round (this VM's speed
    drifts by 10-40% over a minute: timed one after the other, the first rows paid for
    it): potplan with the read-off and with A*, and pyastar2d, single and ten queries."""
    searched = PotentialField.from_occupancy(occ, 8, order=WaveOrder.AUTO, read_off=False)
    t_pp, t_pp10, t_a, t_a10, t_ast, t_ast10 = alternated([
        lambda: potplan_query(field, start, goal),
        lambda: potplan_multi(field, starts, goal),
        lambda: potplan_query(searched, start, goal),
        lambda: potplan_multi(searched, starts, goal),
        lambda: pyastar2d.astar_path(weights, start, goal, allow_diagonal=True),
        lambda: [pyastar2d.astar_path(weights, s, goal, allow_diagonal=True) for s in starts],
    ], rep)
    ast_path = pyastar2d.astar_path(weights, start, goal, allow_diagonal=True)
    return [("potplan wave + read-off (8 dir)", t_pp,
             potplan_length(field, potplan_query(field, start, goal))),
            ("potplan 10 queries, one goal", t_pp10, float("nan")),
            ("potplan wave + A* (read_off=False)", t_a,
             potplan_length(searched, potplan_query(searched, start, goal))),
            ("potplan 10 queries, A* (read_off=False)", t_a10, float("nan")),
            ("pyastar2d A* (C++, 8-connected)", t_ast, polyline_length(ast_path)),
            ("pyastar2d 10 queries", t_ast10, float("nan"))]


def print_table(rows, n, seed, rep, t_ast, t_ast10, t_pp, t_pp10, t_mcp, field, build_s) -> None:
    """The side-by-side table and the ratios against the targets."""
    print(f"grid {n}x{n}, 15% obstacles (seed {seed}), corner to corner; "
          f"medians of {rep} runs")
    print(f"{'planner':44s} {'time ms':>10s} {'vs pyastar2d':>13s} {'length':>10s}")
    for name, t, length in rows:
        ref = t_ast10 if "10 queries" in name else t_ast
        print(f"{name:44s} {t * 1e3:10.2f} {t / ref:12.2f}x {length:10.3f}")
    print()
    print(f"potplan single query / pyastar2d:           {t_pp / t_ast:6.3f}x   (target <= 1.0)")
    print(f"potplan 10 queries / pyastar2d 10 queries:  {t_pp10 / t_ast10:6.3f}x   "
          "(target <= 0.3)")
    print(f"MCP_Geometric / potplan single query:       {t_mcp / t_pp:6.1f}x   (target >= 20)")
    print(f"potplan memory: {field.bytes_per_cell():.1f} bytes per cell held after a query "
          "(target <= 16)")
    print("potplan grid construction (the field from the occupancy mask; A*'s arrays come "
          f"with its first search), not timed above: {build_s * 1e3:.1f} ms")
    print("note: potplan forbids corner cutting (MovingAI rule); pyastar2d's 8-connected "
          "moves may cut corners, so its paths can be shorter")


def print_waves(field, dist, n: int, rep: int) -> None:
    """The wave alone, in both orders: cells settled, time, cells per ms, ns a cell."""
    for name, f in (("default order (toward the start)", field), ("distance order", dist)):
        waves = []
        for _ in range(rep):
            potplan_query(f, (0, 0), (n - 1, n - 1))
            waves.append(f.wave_time_s)
        wave_s = statistics.median(waves)
        print(f"potplan wave, {name}: {f.wave_expanded:,} cells settled, "
              f"{f.search.expanded:,} path cells read off; {wave_s * 1e3:.2f} ms, "
              f"{f.wave_expanded / wave_s / 1e3:,.0f} cells per ms, "
              f"{wave_s / f.wave_expanded * 1e9:.1f} ns per cell settled (target <= 10)")


def print_scaling(seed: int, rep: int) -> None:
    """Single-query time of potplan against the number of cells."""
    print()
    print(f"{'cells':>12s} {'single query ms':>16s} {'ns per cell':>12s}")
    for m in (256, 512, 1024, 2048):
        o = make_grid(m, seed)
        f = PotentialField.from_occupancy(o, 8, order=WaveOrder.AUTO)
        t = median_time(lambda f=f, m=m: potplan_query(f, (0, 0), (m - 1, m - 1)), max(3, rep // 2))
        print(f"{m * m:12,d} {t * 1e3:16.2f} {t / (m * m) * 1e9:12.1f}")


if __name__ == "__main__":
    raise SystemExit(main())
