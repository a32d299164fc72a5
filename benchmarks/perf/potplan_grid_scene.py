"""potplan on grid *scenes* (the whole planner: layer growth, fill, wavefront, A*, exact
checks) against pyastar2d on the same grid, side by side in one run.

    pip install '.[perf]'
    python benchmarks/perf/potplan_grid_scene.py [--sizes 256 1024] [--repeat 3]

For each size N it builds an N x N grid scene (15% random blocked cells, seed 0, the
corner cells free, a 0.8 x 0.8 cell square robot, corner to corner) as ``benchmark plan``
loads it, and times, as medians of ``--repeat`` runs:

- potplan: a fresh ``PotentialAStar`` per run through OMPL's ``solve`` on the scene's
  ``Problem`` (the grid reaches it as an occupancy layer: raster growth, scan-line fill,
  wavefront potentials, A*, the exact check of the path);
- pyastar2d (C++ A*, 8-connected, no map growth needed: the robot fits any free cell) on
  the same blocked cells.

It prints both times, their ratio, potplan's time per cell (flat across sizes means a
linear cost) and both path lengths (pyastar2d may cut a blocked cell's corner on a
diagonal move, which the robot cannot; potplan does not, so its path is longer).
Compilation is excluded (kernels are warmed first).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from ompl import base as ob
from ompl import util as ou

from baselines import registry
from benchmarks.world.loader import parse_scene
from benchmarks.world.ompl_setup import make_setup
from benchmarks.world.problem import scene_problem
from potplan.planner import warm_up


def grid_scene(n: int, seed: int = 0, density: float = 0.15):
    """The scene and its blocked cells ``[x, y]``."""
    rows = np.random.default_rng(seed).random((n, n)) < density  # row 0 on top
    rows[-3:, :3] = rows[:3, -3:] = False  # start (bottom left) and goal (top right)
    data = {"name": f"grid{n}", "version": 1,
            "workspace": {"min": [0, 0], "max": [n, n]},
            "robot": {"polygon": [[-0.4, -0.4], [0.4, -0.4], [0.4, 0.4], [-0.4, 0.4]]},
            "start": [0.5, 0.5], "goal": [n - 0.5, n - 0.5], "obstacles": [],
            "grid": {"origin": [0, 0], "cell_size": 1.0,
                     "rows": ["".join("@" if c else "." for c in r) for r in rows]}}
    return parse_scene(data, f"grid{n}.yaml"), rows[::-1].T


def time_potplan(scene, repeat: int):
    spec = registry.get("potplan")
    problem = scene_problem(scene)
    times, length = [], float("nan")
    for _ in range(repeat):
        ss = make_setup(scene)
        si = ss.getSpaceInformation()
        ss.setPlanner(spec.make(si, problem, spec.config))
        t0 = time.perf_counter()
        ss.solve(ob.timedPlannerTerminationCondition(60.0))
        times.append(time.perf_counter() - t0)
        if ss.haveExactSolutionPath():
            length = ss.getSolutionPath().length()
    return statistics.median(times), length


def time_pyastar(blocked: np.ndarray, repeat: int):
    import pyastar2d

    weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
    n = blocked.shape[0]
    times, path = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        path = pyastar2d.astar_path(weights, (0, 0), (n - 1, n - 1), allow_diagonal=True)
        times.append(time.perf_counter() - t0)
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if path is not None \
        else float("nan")
    return statistics.median(times), length


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 1024])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    try:
        import pyastar2d  # noqa: F401
    except ImportError as e:
        raise SystemExit(f"needs the perf extra: pip install '.[perf]' ({e})") from None
    ou.setLogLevel(ou.LOG_WARN)
    warm_up()
    small, _ = grid_scene(16)
    time_potplan(small, 1)  # compile the layer kernels
    print(f"{'size':>6} {'potplan s':>10} {'pyastar2d s':>12} {'ratio':>8} "
          f"{'potplan ns/cell':>16} {'potplan length':>15} {'pyastar2d length':>17}")
    for n in args.sizes:
        scene, blocked = grid_scene(n)
        t_pp, len_pp = time_potplan(scene, args.repeat)
        t_pa, len_pa = time_pyastar(blocked, args.repeat)
        print(f"{n:>6} {t_pp:>10.4f} {t_pa:>12.5f} {t_pp / t_pa:>7.1f}x "
              f"{t_pp / n / n * 1e9:>16.1f} {len_pp:>15.2f} {len_pa:>17.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
