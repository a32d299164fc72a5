"""``benchmark run``: every planner on scene sets, isolated, certified, scored, stored.

One writer per results folder (:class:`~benchmarks.harness.store.SweepLock`).  A folder
holds one sweep: resuming it with another config of a planner, other scene content or
another schema version is refused (``--fresh`` starts over); runs of the same sweep
already stored are skipped by run id.

This module is the command's surface (its options and their checks); the sweep itself
(:mod:`benchmarks.cli.sweep`: the harness, the planners, the kernels) is imported once
the options are good, so ``benchmark --help`` and bad input answer without loading it.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from potplan.problem import Perception

from ..errors import UsageError
from ..harness.folder import check_writable
from ..harness.records import Isolation
from ..harness.store import SweepLock
from ._common import load_plugins, plugin_argument, positive_float, read_plugins
from .planners import load_sweep, planner_names
from .presets import QUICK_SETS, Preset, default_planners
from .problem_defaults import MIN_CFG_MEMORY_MB

#: an offline solve's budget: no built-in offline planner's solved run of the quick sweep
#: uses half of it on 2 cores.  The most: PRM on movingai/rmtst01 #152, whose solve time
#: depends on how its roadmap thread is scheduled: 1.1 to 2.7 s on an idle machine over four
#: sweeps, over 5 s while two other jobs ran.  Sampling planners' solve times have long
#: tails, so the margin is wide; it costs only the runs that fail at the limit (none in the
#: quick sweep)
DEFAULT_TIME_LIMIT = 20.0
#: a simulated drive's compute over all its cycles: set so that no built-in reactive or
#: local planner's solved drive on a shipped scene uses half of it on 2 cores (the longest,
#: HIMM on a 150 m MovingAI scenario, used about 1 s)
DEFAULT_DRIVE_LIMIT = 3.0


def positive_int(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return int(text)


def bucket_list(text: str) -> frozenset[int]:
    """``0-4,10`` -> {0, 1, 2, 3, 4, 10}."""
    out = set()
    for part in text.split(","):
        lo, dash, hi = part.strip().partition("-")
        if not lo.isdigit() or (dash and not hi.isdigit()) or (dash and int(hi) < int(lo)):
            raise argparse.ArgumentTypeError(f"expected buckets like 0-4,10, got {text!r}")
        out.update(range(int(lo), int(hi if dash else lo) + 1))
    return frozenset(out)
DEFAULT_SIM_LIMIT = 20.0


def _add_scale_options(p) -> None:
    """The options for big sweeps: corpora sampling and the Dask engine."""
    p.add_argument("--sample", type=positive_int, default=None, metavar="K",
                   help="of each MovingAI map's bucket, K scenarios drawn from --seed "
                        "(default: the preset's: quick the first of each bucket, full all)")
    p.add_argument("--buckets", type=bucket_list, default=None, metavar="LIST",
                   help="only these MovingAI buckets, e.g. 0-4,10 (default all)")
    p.add_argument("--cluster", metavar="local:N|tcp://HOST:PORT", default=None,
                   help="run on Dask (pip install 'potplan[dask]'): local:N starts N "
                        "single-threaded worker processes here, tcp://HOST:PORT connects to "
                        "a running scheduler; each run still forks its own limited child "
                        "inside its task (default: the forking runner, --jobs)")
    p.add_argument("--isolation", choices=[m.value for m in Isolation], default=Isolation.RUN.value,
                   help="'run' (default): every run in a fresh forked child, which first "
                        "solves a canned problem with the run's planner (a warm solve, as in "
                        "OMPL's Benchmark); 'cold': the fresh child runs only its run (a "
                        "planner's first solve in a process); 'worker': --jobs long-lived "
                        "workers run one run after another, each run seeded anew and a "
                        "worker replaced after a crash, hang, error or memory limit (no fork "
                        "per run: for corpora of short runs; docs/sweeps.md)")


def _add_perception_option(p) -> None:
    p.add_argument("--perception", choices=[m.value for m in Perception], default="sensor",
                   help="what map-based planners (potplan, OMPL replanners) observe of moving "
                        "obstacles: 'sensor' (in the scene sensor's range and sight, no "
                        "velocity), 'oracle' (all, with velocities), 'sonar' (the scene's "
                        "sonar ring's echoes, misreadings included) or 'lidar' (a planar "
                        "scan: outlines in part, occluded, no identities); a scene's "
                        "sensor.perception overrides it; reactive "
                        "planners always sense with their beams (default sensor)")


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(
        name, help="run planners on scene sets and store the results",
        description="Run every selected planner on every selected scene, each run in its own "
                    "process under a hard time and memory limit, certify every path with the "
                    "exact swept collision check, score it, and append the record to "
                    "DIR/runs.jsonl as soon as it ends. Running the same command again (or "
                    "with --resume) runs only what is missing. At the end: per-run tables "
                    "(CSV, parquet), OMPL-format logs per scene, and a summary.")
    p.add_argument("scenes", nargs="*", metavar="SCENES_OR_SETS",
                   help="scene files, folders or set names (default: the preset's sets; "
                        f"quick: {' '.join(QUICK_SETS)}; full: every set)")
    p.add_argument("--preset", choices=[x.value for x in Preset], default=Preset.QUICK.value,
                   help="quick (default, about 3 minutes): the quick sets, and of each "
                        "difficulty family its members tagged 'quick', 1 run; full: every "
                        "set and family member, seeded runs repeated for 96 per set, its "
                        "expected duration printed first")
    p.add_argument("--planners", default=None,
                   help="comma-separated registered names, or 'all' (default all); a "
                        "parameter grid runs each combination as its own variant: "
                        "'rrtconnect[range_fraction=0.1,0.2],potplan[resolution=0.05,0.1;"
                        "directions=8,16]'")
    p.add_argument("--sweep", metavar="FILE.yaml", default=None,
                   help="planners (and optionally scenes) from a YAML sweep file: "
                        "planners: {potplan: {resolution: [0.05, 0.1]}, bug2: {}}")
    p.add_argument("--runs", type=int, default=None,
                   help="runs per planner and scene, each with its own seed (default: 1; "
                        "with --preset full, runs whose result depends on the seed get enough "
                        "for 96 per set, at least 3)")
    p.add_argument("--time-limit", type=positive_float, default=None,
                   help=f"planning time limit per run in seconds; dynamic scenes get "
                        f"--dynamic-time-limit (default {DEFAULT_TIME_LIMIT}, or an OMPL.app "
                        f"problem's own [benchmark] time_limit)")
    p.add_argument("--drive-time-limit", type=positive_float, default=DEFAULT_DRIVE_LIMIT,
                   help="compute budget of a reactive or local planner's whole simulated drive "
                        "on a static scene (its controller calls summed over every cycle; an "
                        "offline planner's one solve gets --time-limit) (default "
                        f"{DEFAULT_DRIVE_LIMIT:g})")
    p.add_argument("--dynamic-time-limit", type=positive_float, default=20.0,
                   help="wall-time limit of one dynamic-scene execution (default 20)")
    p.add_argument("--sim-time-limit", type=positive_float, default=DEFAULT_SIM_LIMIT,
                   help="wall-time budget of a reactive or local planner's simulated drive on "
                        "a static scene; --time-limit then bounds its own compute (controller "
                        f"calls), so a slow simulator is not its failure (default "
                        f"{DEFAULT_SIM_LIMIT:g})")
    _add_perception_option(p)
    _add_scale_options(p)
    p.add_argument("--memory-limit", type=int, default=None, metavar="MB",
                   help="address-space limit per run in MB (default 4096; an OMPL.app "
                        f"problem's mem_limit raises it, never below {MIN_CFG_MEMORY_MB})")
    p.add_argument("--seed", type=int, default=1, help="sweep seed (default 1)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                   help="concurrent worker processes (default: 2, or the CPU count if lower; "
                        "with --cluster its workers set how many runs run at once)")
    p.add_argument("--out", default="results", metavar="DIR",
                   help="results folder (default ./results)")
    p.add_argument("--resume", action="store_true",
                   help="continue a sweep in DIR (the default when DIR holds the same sweep)")
    p.add_argument("--fresh", action="store_true",
                   help="discard DIR's earlier results of this sweep and start over")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress output: only the summary at the end")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="a line per finished run (default: one progress line on a terminal, "
                        "a status line every few percent otherwise)")
    plugin_argument(p, checked=True)


def run(args) -> int:
    args.preset = Preset(args.preset)
    args.given = {k for k in ("time_limit", "memory_limit", "runs") if getattr(args, k) is not None}
    args.time_limit = DEFAULT_TIME_LIMIT if args.time_limit is None else args.time_limit
    args.memory_limit = 4096 if args.memory_limit is None else args.memory_limit
    if (args.runs is not None and args.runs < 1) or args.jobs < 1 or args.memory_limit < 64:
        raise UsageError("--runs and --jobs must be >= 1 and --memory-limit >= 64 MB")
    args.isolation = Isolation(args.isolation)
    if args.cluster and args.isolation is Isolation.WORKER:
        raise UsageError("--isolation worker runs on this machine's --jobs workers; with "
                         "--cluster every run forks its own child in its task")
    if args.cluster:
        from ..harness.cluster import ClusterAddress

        ClusterAddress.parse(args.cluster)  # a bad address is an error before any run
    args.plugins_read = read_plugins(args.plugin)
    plugins = load_plugins(args.plugins_read)
    if args.planners:
        planners = planner_names(args.planners)
    elif args.sweep:
        planners = []
    else:
        from baselines import registry

        planners = default_planners(args.preset, registry.specs())
    if args.sweep:
        swept, scenes = load_sweep(args.sweep)
        planners += [n for n in swept if n not in planners]
        args.scenes = args.scenes or scenes
    out = prepare_out(args.out)
    from .sweep import sweep

    with SweepLock(out):
        return sweep(args, out, planners, plugins)


def prepare_out(path: str) -> Path:
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {path}: cannot create the folder ({e.strerror})") from None
    check_writable(out)  # by writing: as root, or on a read-only mount, access() cannot tell
    return out
