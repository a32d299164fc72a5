"""``benchmark run``'s sweep once its options are checked (:mod:`benchmarks.cli.run`):
the scenes loaded and filtered, every run specified, resumed runs skipped, the runs
forked (or sent to Dask), and the tables, OMPL logs, report and summary written."""

from __future__ import annotations

import math
import sys
from collections import Counter
from pathlib import Path

from baselines import registry

from ..errors import SceneError, SweepInterrupted, UsageError
from ..harness.execute import applicable, prepare_scene
from ..harness.export import provenance, write_meta, write_tables
from ..harness.folder import check_resumable, sweep_identity
from ..harness.isolation import run_many
from ..harness.ompl_logs import write_ompl_logs
from ..harness.records import RunSpec, run_seed
from ..harness.store import ResultStore
from ..harness.warm_child import warm_up_meta
from ..report.analysis import summary_rows
from ..world.scenesets import resolve, select_scenarios, set_names
from .presets import (
    Preset,
    SceneFilter,
    default_sets,
    expected_duration_s,
    is_named_file,
    runs_per_scene,
    uses_seed,
)
from .problem_defaults import problem_defaults, problem_planners
from .progress import Progress, eta_text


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


def print_summary(rows) -> None:
    """The summary table of ``summary_rows``' rows, one line per set and planner."""
    w = max([20] + [len(row.planner) for _, row in rows])
    print(f"{'set':10s} {'planner':{w}s} {'runs':>5s} {'success':>8s} {'compute s':>9s} "
          f"{'len ratio':>10s} {'(n)':>5s}")
    for set_name, row in rows:
        t, ratio = row.median_time, row.median_ratio
        tr = f"{t:9.3f}" if math.isfinite(t) else f"{'-':>9s}"
        rr = f"{ratio:10.3f}" if math.isfinite(ratio) else f"{'-':>10s}"
        print(f"{set_name:10s} {row.planner:{w}s} {row.runs:5d} {row.success:8.0%} {tr} {rr} "
              f"{row.n_ratio:5d}")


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
        run_on_cluster(cluster, todo, scenes, on_record, plugins, isolation=args.isolation)


def _write_outputs(store, specs, out: Path, meta: dict, sources) -> None:
    """The sweep's tables, OMPL logs, report and summary from its stored runs: one read
    without paths streams the tables and keeps the records (without paths) for the
    summary's rows (printed last) and the logs, which are written from them (not read
    again); meanwhile the report, in a forked child (:class:`_ReportChild`), reads the
    store itself, with paths only for what it draws, and lists the data files once the
    tables and logs are written."""
    wanted = {s.run_id for s in specs}
    read: list = []

    def runs():
        for r in store.iter_records(lite=True, only=wanted):
            read.append(r)
            yield r

    scenes = {src.id: scene for src, scene in sources}
    report = _ReportChild(out, scenes)
    try:
        stored = write_tables(runs(), out, meta)
        rows = summary_rows(read)
        write_ompl_logs(read, out, meta, scenes)
    except BaseException:
        report.stop()
        raise
    read.clear()
    html_path = report.finish()
    print_summary(rows)
    print(f"{stored} of {len(specs)} runs stored in {out}/ (runs.jsonl, runs.csv, "
          f"runs.parquet, ompl/*.log, meta.json); report: {html_path}")


class _ReportChild:
    """``write_report`` of a sweep's folder in a forked child, while the parent writes
    the tables and logs (ours: the two halves of a sweep's end overlap on two cores; a
    10,000-run sweep's end took 11.8 s, one after the other).  The child waits for
    :meth:`finish` before it lists the data files; it reports a failure to write as the
    error's words and any other fault as its traceback, which :meth:`finish` raises here
    (``OSError``; ``RuntimeError``)."""

    def __init__(self, out: Path, scenes: dict):
        import os

        self.out = out
        go_r, self._go = os.pipe()
        self._err, err_w = os.pipe()
        self.pid = os.fork()
        if self.pid == 0:  # the child: never returns
            os.close(self._go)
            os.close(self._err)
            self._run(go_r, err_w, scenes)
        os.close(go_r)
        os.close(err_w)

    def _run(self, go_r: int, err_w: int, scenes: dict) -> None:
        import os
        import traceback

        from ..harness.child import write_all
        from ..report import write_report
        from .report import print_reading

        def ready():
            if os.read(go_r, 1) != b"1":  # the parent failed or stopped: no report
                raise SystemExit(1)

        code = 0
        try:
            write_report(self.out, on_reading=print_reading, scenes=scenes, files_ready=ready)
        except OSError as e:
            write_all(err_w, b"O" + str(e.strerror or e).encode())
            code = 1
        except SystemExit:
            code = 1
        except BaseException:  # noqa: BLE001 - a bug: its traceback goes to the parent
            write_all(err_w, b"B" + traceback.format_exc().encode())
            code = 1
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)

    def finish(self) -> Path:
        """Let the child list the data files, wait for its report; its path."""
        import os

        try:
            os.write(self._go, b"1")
        except OSError:
            pass  # it ended already: its error is in the pipe
        os.close(self._go)
        chunks = []
        while chunk := os.read(self._err, 1 << 16):
            chunks.append(chunk)
        os.close(self._err)
        _, status = os.waitpid(self.pid, 0)
        err = b"".join(chunks).decode(errors="replace")
        if err.startswith("O"):
            raise OSError(0, err[1:])
        if err:
            raise RuntimeError(f"the report's process failed:\n{err[1:]}")
        if status:  # it died without a word (a signal): no report to point to
            raise RuntimeError(f"the report's process ended with wait status {status} "
                               "and wrote no report")
        return self.out / "report.html"

    def stop(self) -> None:
        """End the child (the parent's half failed or was interrupted)."""
        import os
        import signal

        for fd in (self._go, self._err):
            try:
                os.close(fd)
            except OSError:
                pass
        try:
            os.kill(self.pid, signal.SIGKILL)
            os.waitpid(self.pid, 0)
        except OSError:
            pass


def sweep(args, out: Path, planners: list[str], plugins: list) -> int:
    """Run the sweep into ``out`` (locked by the caller); returns the exit code."""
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
             "isolation": args.isolation.value, "warm_up": warm_up_meta(args.isolation),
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
