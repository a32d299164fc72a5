"""``benchmark run``: every planner on scene sets, isolated, certified, scored, stored.

One writer per results folder (:class:`~benchmarks.harness.store.SweepLock`).  A folder
holds one sweep: resuming it with another config of a planner, other scene content or
another schema version is refused (``--fresh`` starts over); runs of the same sweep
already stored are skipped by run id.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections import Counter
from pathlib import Path

from baselines import registry
from potplan.problem import Perception

from ..errors import SceneError, SweepInterrupted, UsageError
from ..harness.execute import applicable, prepare_scene
from ..harness.export import provenance, write_meta, write_tables
from ..harness.folder import check_resumable, check_writable, sweep_identity
from ..harness.isolation import Isolation, run_many
from ..harness.ompl_logs import LogIndex
from ..harness.records import RunSpec, run_seed
from ..harness.store import ResultStore, SweepLock
from ..report.analysis import summary_rows
from ..world.scenesets import resolve, select_scenarios, set_names
from ._common import load_plugins, plugin_argument, positive_float, read_plugins
from .planners import load_sweep, planner_names
from .presets import (
    QUICK_SETS,
    Preset,
    SceneFilter,
    default_planners,
    default_sets,
    expected_duration_s,
    is_named_file,
    runs_per_scene,
    uses_seed,
)
from .problem_defaults import MIN_CFG_MEMORY_MB, problem_defaults, problem_planners
from .progress import Progress, eta_text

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
                   help="'run' (default): every run in a fresh forked child; 'worker': --jobs "
                        "long-lived workers run one run after another, each run seeded anew "
                        "and a worker replaced after a crash, hang, error or memory limit "
                        "(no fork per run: for corpora of short runs; docs/sweeps.md)")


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


def collect_scenes(args_scenes, preset: Preset = Preset.QUICK,
                   selection: dict | None = None) -> tuple[list, list[str]]:
    """Scene sources that load and the preset keeps (:mod:`benchmarks.cli.presets`), and
    one problem line per file that does not load.  ``selection`` (``buckets``, ``sample``,
    ``seed``) picks MovingAI scenarios instead of the preset's rule."""
    sources, problems, seen = [], [], set()
    keep = SceneFilter(preset, scenarios_chosen=bool(selection))
    for arg in args_scenes or default_sets(preset, set_names()):
        named = is_named_file(arg)
        found = resolve(arg)
        for src in select_scenarios(found, **selection) if selection else found:
            if src.id in seen:
                continue
            seen.add(src.id)
            try:
                scene = src.load()
            except SceneError as e:
                problems.extend(str(p) for p in e.problems)
                continue
            if keep.keeps(src, scene, named):
                sources.append((src, scene))
    return sources, problems


def build_specs(sources, planners, args, identity: dict) -> list[RunSpec]:
    """Every run of the sweep; scene and config hashes from :func:`sweep_identity`."""
    specs = []
    per_set = Counter(src.set_name for src, _ in sources)
    for src, scene in sources:
        key, chash = src.key, identity["scenes"][src.key]
        for name in planners:
            spec = registry.get(name)
            if not applicable(spec, scene):
                continue  # e.g. planar reactive planners on 3D scenes, the human row on
                # scenes without a recorded walk
            limit = (args.dynamic_time_limit if scene.is_dynamic else
                     args.drive_time_limit if spec.simulated else args.time_limit)
            sim = args.sim_time_limit if spec.simulated and not scene.is_dynamic else 0.0
            runs = args.runs or runs_per_scene(args.preset, uses_seed(spec, scene, args.perception),
                                               per_set[src.set_name])
            limit, memory, runs = problem_defaults(scene, args, limit, runs)
            for i in range(runs):
                specs.append(RunSpec(src.id, name, i, run_seed(args.seed, key, name, i),
                                     limit, memory, src.set_name, key, chash,
                                     identity["configs"][name], args.perception, sim,
                                     tuple(str(t) for t in scene.tags)))
    return specs


def print_summary(records) -> None:
    rows = summary_rows(records)
    w = max([20] + [len(row.planner) for _, row in rows])
    print(f"{'set':10s} {'planner':{w}s} {'runs':>5s} {'success':>8s} {'compute s':>9s} "
          f"{'len ratio':>10s} {'(n)':>5s}")
    for set_name, row in rows:
        t, ratio = row.median_time, row.median_ratio
        tr = f"{t:9.3f}" if math.isfinite(t) else f"{'-':>9s}"
        rr = f"{ratio:10.3f}" if math.isfinite(ratio) else f"{'-':>10s}"
        print(f"{set_name:10s} {row.planner:{w}s} {row.runs:5d} {row.success:8.0%} {tr} {rr} "
              f"{row.n_ratio:5d}")


def prepare_out(path: str) -> Path:
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {path}: cannot create the folder ({e.strerror})") from None
    check_writable(out)  # by writing: as root, or on a read-only mount, access() cannot tell
    return out


def _run_on_cluster(args, todo, scenes: dict, on_record) -> None:
    """The sweep's runs as Dask tasks (``--cluster``); see
    :mod:`benchmarks.harness.cluster`.  The workers get the plugins' bytes as this
    process read, hashed and imported them."""
    from ..harness.cluster import Cluster, ClusterAddress, run_on_cluster

    address = ClusterAddress.parse(args.cluster)
    plugins = {}
    for plugin, data in args.plugins_read:
        try:
            plugins[plugin.path] = data.decode("utf-8")
        except UnicodeDecodeError:
            raise UsageError(f"--plugin {plugin.path}: not UTF-8 text") from None
    with Cluster(address) as cluster:
        if not args.quiet:
            where = f"local cluster of {address.workers} workers" if address.workers \
                else f"scheduler {address.scheduler}"
            board = cluster.dashboard
            print(f"running on a {where}" + (f"; dashboard: {board}" if board else ""))
        run_on_cluster(cluster, todo, scenes, on_record, plugins)


def run(args) -> int:
    args.preset = Preset(args.preset)
    args.given = {k for k in ("time_limit", "memory_limit", "runs") if getattr(args, k) is not None}
    args.time_limit = DEFAULT_TIME_LIMIT if args.time_limit is None else args.time_limit
    args.memory_limit = 4096 if args.memory_limit is None else args.memory_limit
    if (args.runs is not None and args.runs < 1) or args.jobs < 1 or args.memory_limit < 64:
        raise UsageError("--runs and --jobs must be >= 1 and --memory-limit >= 64 MB")
    args.isolation = Isolation(args.isolation)
    if args.cluster and args.isolation is not Isolation.RUN:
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
    with SweepLock(out):
        return _sweep(args, out, planners, plugins)


def _write_outputs(store, specs, out: Path, meta: dict, sources) -> None:
    """The sweep's tables, OMPL logs, report and summary from its stored runs, each read
    from the store as it writes: one read without paths streams the tables and indexes
    the logs, which then hold one scene's runs at a time; the report reads paths only
    for what it draws."""
    wanted = {s.run_id for s in specs}
    logs = LogIndex()

    def runs(index=None):
        for place, r in store.locate(lite=True):
            if r.run_id in wanted:
                if index is not None:
                    index.add(place, r)
                yield r

    stored = write_tables(runs(logs), out, meta)
    logs.write(store, out, meta, {src.id: scene for src, scene in sources})
    from ..report import write_report
    from .report import print_reading

    html_path, _ = write_report(out, on_reading=print_reading)
    print_summary(runs())
    print(f"{stored} of {len(specs)} runs stored in {out}/ (runs.jsonl, runs.csv, "
          f"runs.parquet, ompl/*.log, meta.json); report: {html_path}")


def _sweep(args, out: Path, planners: list[str], plugins: list) -> int:
    from potplan.warm import start_warm_up

    warming = start_warm_up()  # numba compiles while the scenes load (a fresh install)
    try:
        return _sweep_warming(args, out, planners, plugins, warming)
    finally:
        if warming.poll() is None:  # left early (bad input): no compiling after we exit
            warming.kill()
            warming.wait()


def _done_ids(store: ResultStore) -> set[str]:
    """The runs already stored whole; lines of the store that are not usable records are
    said in one line (their runs, if of this sweep, run again)."""
    done = store.done_ids()
    unusable = [u for u in store.unused if u.kind == "invalid"]
    if unusable:
        print(f"{store.path}: {len(unusable)} stored line(s) not usable (first: {unusable[0]}); "
              "their runs, if of this sweep, run again", file=sys.stderr)
    return done


def _write_meta(args, out: Path, planners, plugins, sources, problems, identity) -> dict:
    """The sweep's provenance, written (with the scene problems) before any run: a
    resumed sweep checks its identity against it."""
    sweep = {"seed": args.seed, "runs": args.runs, "preset": args.preset.value,
             "time_limit_s": args.time_limit,
             "drive_time_limit_s": args.drive_time_limit,
             "dynamic_time_limit_s": args.dynamic_time_limit,
             "sim_time_limit_s": args.sim_time_limit,
             "memory_limit_mb": args.memory_limit, "perception": args.perception,
             "isolation": args.isolation.value,
             "planners": planners, "plugins": [p.as_meta() for p in plugins],
             "scene_ids": [s.id for s, _ in sources], **identity}
    meta = provenance(sys.argv[1:], **sweep)
    try:
        (out / "problems.txt").write_text("".join(p + "\n" for p in problems),
                                          encoding="utf-8")
        write_meta(out, meta)
    except OSError as e:
        raise SweepInterrupted(f"{out}: cannot write the sweep's meta.json ({e.strerror}); "
                               "nothing was run") from None
    return meta


def _sweep_warming(args, out: Path, planners: list[str], plugins: list, warming) -> int:
    selection = None
    if args.buckets is not None or args.sample is not None:
        selection = {"buckets": args.buckets, "sample": args.sample, "seed": args.seed}
    sources, problems = collect_scenes(args.scenes, args.preset, selection)
    for line in problems:
        print(line, file=sys.stderr)
    if problems and not sources:
        return 2  # every scene named was bad input: nothing to run
    if not args.planners and not args.sweep:  # OMPL.app problems name their planners
        named, unknown = problem_planners(sources)
        if named:
            planners[:] = named
        if unknown:
            print(f"[planner] names without a planner in the registry (not run): "
                  f"{', '.join(unknown)}", file=sys.stderr)
    identity = sweep_identity(sources, planners)
    specs = build_specs(sources, planners, args, identity)
    store = ResultStore(out / "runs.jsonl")
    if args.fresh and store.path.exists():
        store.path.unlink()
    check_resumable(out, identity, args.plugins_read, args.plugin_changed_ok)
    done = _done_ids(store)
    meta = _write_meta(args, out, planners, plugins, sources, problems, identity)
    todo = [s for s in specs if s.run_id not in done]
    if done and not args.quiet:
        print(f"resuming: {len(specs) - len(todo)} of {len(specs)} runs already in {store.path}")
    if not args.quiet:
        typical, bound = expected_duration_s(
            todo, {n: registry.get(n).kind.value for n in planners}, args.jobs,
            frozenset(src.id for src, scene in sources if scene.is_dynamic))
        print(f"preset {args.preset.value}: {len(todo)} runs on {len(sources)} scenes, "
              f"expected about {eta_text(typical)} on {args.jobs} workers (at most "
              f"{eta_text(bound)} if every run used its whole limit)")
    for src, scene in sources:  # references and oracles once, before forking
        prepare_scene(src.id, scene)
    warming.wait()  # the runs' kernels are in numba's cache: the runner's warm-up loads them
    progress = Progress(len(todo), args.quiet, args.verbose)

    def on_record(rec):
        store.append(rec)
        progress(rec)

    interrupted = False
    try:
        if args.cluster:
            _run_on_cluster(args, todo, {src.id: scene for src, scene in sources}, on_record)
        else:
            run_many(todo, jobs=args.jobs, on_record=on_record, isolation=args.isolation)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        progress.close()
    try:
        _write_outputs(store, specs, out, meta, sources)
    except OSError as e:
        raise SweepInterrupted(f"{out}: cannot write the sweep's tables and report "
                               f"({e.strerror}); the runs are stored in {store.path}: "
                               f"`benchmark report {out}` writes the report once there is "
                               "space") from None
    if interrupted:
        print("interrupted: run the same command again to finish the sweep", file=sys.stderr)
        return 130
    return 0
