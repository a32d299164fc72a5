"""potplan against RRTConnect on scene files, side by side in one run: median solve time,
ratio and path length per scene.

    python benchmarks/perf/potplan_scenes.py [SCENE ...] [--repeat 7]

Default scenes: the 3D volume with 150 random boxes (``scenes/3d/boxes150.yaml``) and one
scene of each static 2D set the issue names (basic, cluttered, thick).  Each planner runs
through OMPL's ``solve`` on a fresh ``SimpleSetup`` per run, in this process (kernels
warmed first), with the suite's exact motion validator, as ``benchmark run`` sets them up
(but without its per-run child process, whose start-up costs are the harness's).  The
lengths are OMPL's path lengths; RRTConnect is random (OMPL's generator seeded once with
1), so its median over the runs is shown.  The last columns: potplan without its direct
connection (``direct=False``: the grid is always built), for what that costs or saves,
and potplan with the other order of its exact wave (``wave_order``: "distance", where
the default ``auto`` orders it toward the start in 3D and with the 2D 8 moves, else
"toward"; the cells each settles are in the phase table).
Targets (issue 11): 3D <= 2x RRTConnect's time with potplan's shorter path kept; 2D <=
1.0x.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from pathlib import Path

from ompl import base as ob
from ompl import util as ou

from baselines import registry
from benchmarks.world.loader import load_scene
from benchmarks.world.ompl_setup import make_setup
from benchmarks.world.problem import scene_problem
from potplan.globalmap.potentials import WaveOrder
from potplan.planner import warm_up

ROOT = Path(__file__).resolve().parents[2] / "scenes"
DEFAULT = ["3d/boxes150.yaml", "basic/boxes.yaml", "basic/open.yaml", "cluttered/dense-1.yaml",
           "cluttered/sparse-1.yaml", "thick/wide-block.yaml"]


def solve_times(scene, name: str, repeat: int, **changes):
    """Median solve time, path length, solved runs and phases of planner ``name`` (its
    registered config with ``changes``)."""
    spec = registry.get(name)
    config = dataclasses.replace(spec.config, **changes) if changes else spec.config
    problem = scene_problem(scene)
    times, lengths, phases = [], [], {}
    for _ in range(repeat):
        ss = make_setup(scene)
        planner = spec.make(ss.getSpaceInformation(), problem, config)
        ss.setPlanner(planner)
        ss.setup()
        t0 = time.perf_counter()
        ss.solve(ob.timedPlannerTerminationCondition(10.0))
        times.append(time.perf_counter() - t0)
        if ss.haveExactSolutionPath():
            lengths.append(ss.getSolutionPath().length())
        for key, value in getattr(planner, "timings", {}).items():
            phases.setdefault(key, []).append(value)
        if hasattr(planner, "timings"):  # potplan: the cells its wave settled
            phases.setdefault("cells waved", []).append(planner.counters.get("wave_expanded", 0))
    length = statistics.median(lengths) if lengths else float("nan")
    return statistics.median(times), length, len(lengths), \
        {k: statistics.median(v) for k, v in phases.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="*", default=DEFAULT)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args(argv)
    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(1)  # once, before OMPL samples anything: the runs are reproducible
    warm_up()
    print(f"{'scene':26s} {'potplan ms':>11s} {'rrtconnect ms':>14s} {'ratio':>7s} "
          f"{'potplan m':>10s} {'rrtconnect m':>13s} {'solved':>9s} {'no direct ms':>13s} "
          f"{'other order ms':>15s}")
    phases = {}
    for name in args.scenes:
        path = Path(name) if Path(name).exists() else ROOT / name
        scene = load_scene(path)
        tp, lp, sp, phases[name] = solve_times(scene, "potplan", args.repeat)
        tr, lr, sr, _ = solve_times(scene, "rrtconnect", args.repeat)
        tn, *_ = solve_times(scene, "potplan", args.repeat, direct=False)
        config = registry.get("potplan").config
        default = config.wave_order.resolve(scene.dim, config.directions)
        other = WaveOrder.TOWARD if default is WaveOrder.DISTANCE else WaveOrder.DISTANCE
        to, _, _, phases[f"{name} ({other.value})"] = solve_times(
            scene, "potplan", args.repeat, direct=False, wave_order=other)
        print(f"{name:26s} {tp * 1e3:11.2f} {tr * 1e3:14.2f} {tp / tr:6.2f}x "
              f"{lp:10.2f} {lr:13.2f} {sp:>4d}/{sr:<4d} {tn * 1e3:13.2f} {to * 1e3:15.2f}")
    print("\npotplan's solve by phase (medians, ms; the planner's own timings: growing and "
          "filling the grid, the wave, the search with joins and path points, its exact "
          "checks; the cells the wave settled)")
    for name, ph in phases.items():
        print(f"{name:37s} " + "  ".join(f"{k[:-2]} {v * 1e3:.2f}" if k.endswith("_s") else
                                         f"{k} {v:,.0f}" for k, v in ph.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
