"""potplan in generic mode (only OMPL's validity checker, no geometry) on a 512^2 grid
scene, side by side with its per-cell fallback, in one run.

    python benchmarks/perf/potplan_generic.py [--size 512] [--queries 10]

The scene is the one of ``potplan_grid_scene.py`` (15% random blocked cells, seed 0, a
0.8 x 0.8 cell square robot), set up as the suite sets up every OMPL problem
(``make_setup``: the validity checker is :class:`SceneValidityChecker`, which offers the
batch ``valid_many``).  potplan is given only the ``SpaceInformation`` (resolution 1
cell), as plain OMPL code would use it.  It times:

- potplan, batch: the first query (the grid classified by ``valid_many`` slices, wave,
  A*, certification by ``si.checkMotion``) and the median of further queries to new
  random goals on the kept grid;
- potplan, per cell: the same first query when the checker has no batch method (a
  plain function checker: one ``si.isValid`` per cell);

and prints the ratio.  (RRTConnect is not a useful anchor here: on this map it solves
none of the queries within 10 s.)  Target (issue 11): <= 0.1 s per query with the suite's checker.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import util as ou

sys.path.insert(0, str(Path(__file__).resolve().parent))
from potplan_grid_scene import grid_scene  # noqa: E402

from benchmarks.world.ompl_setup import make_setup, state_to_tuple  # noqa: E402
from potplan import PotentialAStar, PotentialAStarConfig  # noqa: E402
from potplan.planner import warm_up  # noqa: E402


def queries(blocked: np.ndarray, count: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    free = np.argwhere(~blocked)
    pick = free[rng.choice(len(free), size=2 * count, replace=False)]
    return [(tuple(a + 0.5), tuple(b + 0.5)) for a, b in zip(pick[::2], pick[1::2])]


def set_query(ss, si, start, goal) -> None:
    a, b = si.allocState(), si.allocState()
    a[0], a[1] = start
    b[0], b[1] = goal
    ss.setStartAndGoalStates(a, b)


def time_solve(ss, limit: float = 30.0) -> tuple[float, bool]:
    t0 = time.perf_counter()
    ss.solve(ob.timedPlannerTerminationCondition(limit))
    return time.perf_counter() - t0, bool(ss.haveExactSolutionPath())


def potplan_runs(scene, qs, batch: bool):
    ss = make_setup(scene)
    si = ss.getSpaceInformation()
    if not batch:  # the same answers through a checker without valid_many
        world = ss.world
        ss.setStateValidityChecker(lambda s: world.is_valid(state_to_tuple(s, 2)))
    planner = PotentialAStar(si, PotentialAStarConfig(resolution=1.0))
    ss.setPlanner(planner)
    set_query(ss, si, *qs[0])
    first, ok = time_solve(ss)
    grid_s = planner.timings["grid_s"]
    later, solved = [], int(ok)
    for q in qs[1:] if batch else []:
        set_query(ss, si, *q)
        t, ok2 = time_solve(ss)
        later.append(t)
        solved += ok2
    return first, grid_s, (statistics.median(later) if later else float("nan")), solved


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--queries", type=int, default=10)
    args = ap.parse_args(argv)
    ou.setLogLevel(ou.LOG_WARN)
    warm_up()
    small, b = grid_scene(16)
    potplan_runs(small, queries(b, 2), True)  # compile the batch kernels
    scene, blocked = grid_scene(args.size)
    qs = queries(blocked, args.queries)
    first, grid_s, later, solved = potplan_runs(scene, qs, True)
    first_pc, grid_pc, _, solved_pc = potplan_runs(scene, qs[:1], False)
    n = args.size
    print(f"{n}x{n} grid scene, 15% blocked, {len(qs)} random queries; generic mode "
          "(SpaceInformation only)")
    print(f"{'':44s} {'s':>9s}")
    print(f"{'potplan batch: first query':44s} {first:9.3f}   (grid {grid_s:.3f} s)")
    print(f"{'potplan batch: later query (median)':44s} {later:9.3f}")
    print(f"{'potplan per cell: first query':44s} {first_pc:9.3f}   (grid {grid_pc:.3f} s)")
    print()
    print(f"per-cell first query / batch first query:  {first_pc / first:7.1f}x")
    print(f"batch first query: {first:.3f} s, later queries {later:.3f} s "
          "(target <= 0.1 s per query)")
    print(f"solved (certified): batch {solved}/{len(qs)} (some random pairs may be walled "
          f"off), per cell {solved_pc}/1")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
