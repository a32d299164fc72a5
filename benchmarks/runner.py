"""Run planners on scenes in isolated worker processes, under hard time and memory limits.

This is the core of ``benchmark run`` (issue 5, in progress): one forked child process
per run, so that

- OMPL's seed is set before OMPL creates any generator (``ou.RNG.setSeed`` only works
  then), which makes a run reproducible from its own seed alone;
- a planner that hangs is killed ``grace_s`` after its time limit (its own ``ptc``
  fires first), one that exhausts memory meets ``RLIMIT_AS``, one that raises or
  segfaults or aborts ends only its own process; each is recorded with its status and
  message and the sweep goes on.

The parent never creates OMPL objects, so every child starts from the same clean state.
Each finished run is appended to the results file as one JSON line, written with a single
``write`` on an ``O_APPEND`` descriptor and fsynced, so an interrupted sweep loses at most
the runs in flight, and a resumed sweep skips every run id already stored.
"""

from __future__ import annotations

import dataclasses
import faulthandler
import hashlib
import json
import math
import os
import resource
import select
import signal
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

STATUSES = ("solved", "failed", "timeout", "memory", "error", "crash", "invalid")


def run_seed(master_seed: int, scene_id: str, planner: str, index: int) -> int:
    """The seed of one run, derived from the sweep's seed, the scene, planner and index."""
    h = hashlib.sha256(f"{master_seed}|{scene_id}|{planner}|{index}".encode()).digest()
    return int.from_bytes(h[:4], "little") & 0x7FFFFFFF


def run_id(scene_id: str, planner: str, index: int, seed: int = 0, time_limit_s: float = 0.0,
           memory_limit_mb: int = 0) -> str:
    """A stable id: the same run of the same sweep (seed and limits) has the same id, so a
    resumed sweep skips it, and a sweep with other settings never mistakes it for its own."""
    key = f"{scene_id}|{planner}|{index}|{seed}|{time_limit_s!r}|{memory_limit_mb}"
    h = hashlib.sha256(key.encode()).hexdigest()[:12]
    return f"{Path(scene_id.split('#')[0]).stem}-{planner}-{index}-{h}"


@dataclass(frozen=True)
class RunSpec:
    """One run to execute."""

    scene: str  # a scene source id: FILE.yaml or FILE.scen#LINE
    planner: str
    index: int
    seed: int
    time_limit_s: float = 5.0
    memory_limit_mb: int = 4096
    set_name: str = ""

    @property
    def run_id(self) -> str:
        return run_id(self.scene, self.planner, self.index, self.seed, self.time_limit_s,
                      self.memory_limit_mb)


@dataclass
class RunRecord:
    """The typed result of one run (units in the names)."""

    run_id: str
    scene: str
    set_name: str
    planner: str
    index: int
    seed: int
    status: str  # one of STATUSES
    ompl_status: str = ""
    solved: bool = False
    certified: bool = False
    time_s: float = math.nan
    cpu_s: float = math.nan
    peak_memory_mb: float = math.nan
    length_m: float = math.nan
    reference_length_m: float = math.nan
    reference_kind: str = ""
    length_ratio: float = math.nan
    clearance_min_m: float = math.nan
    clearance_mean_m: float = math.nan
    smoothness: float = math.nan
    turning_rad: float = math.nan
    segments: int = 0
    state_checks: int = 0
    motion_checks: int = 0
    time_limit_s: float = math.nan
    memory_limit_mb: int = 0
    dynamic: bool = False
    collisions: int = 0
    sim_time_s: float = math.nan
    replans: int = 0
    cycle_mean_s: float = math.nan
    cycle_p95_s: float = math.nan
    cycle_max_s: float = math.nan
    over_period_fraction: float = math.nan
    message: str = ""
    config: dict = field(default_factory=dict)
    counters: dict = field(default_factory=dict)
    path: list = field(default_factory=list)

    def to_json(self) -> str:
        d = asdict(self)
        return json.dumps(d, allow_nan=True, separators=(",", ":"))

    @classmethod
    def from_json(cls, line: str) -> RunRecord:
        d = json.loads(line)
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})


_SCENES: dict = {}


def remember_scene(scene_id: str, scene) -> None:
    """Keep a loaded scene in the parent, so forked workers need not parse it again."""
    _SCENES[scene_id] = scene


def preload() -> None:
    """Import and warm everything a run needs, in the parent, before any fork.

    Children then inherit loaded modules and compiled kernels instead of paying for them
    on every run.  Nothing here creates an OMPL object, so OMPL's random number generator
    is still unstarted and each child's ``ou.RNG.setSeed`` takes effect.
    """
    from baselines import registry
    from potplan.planner import warm_up

    from . import dynamic, metrics, ompl_setup, reference, scenesets  # noqa: F401

    registry.names()
    warm_up()


def _base(spec: RunSpec, status: str, message: str = "") -> RunRecord:
    return RunRecord(spec.run_id, spec.scene, spec.set_name, spec.planner, spec.index,
                     spec.seed, status, message=message, time_limit_s=spec.time_limit_s,
                     memory_limit_mb=spec.memory_limit_mb)


def execute(spec: RunSpec) -> RunRecord:
    """Run one planner on one scene in this process (the child); certify and score it."""
    from ompl import base as ob
    from ompl import util as ou

    ou.RNG.setSeed(spec.seed)  # first thing: before OMPL creates any generator
    ou.setLogLevel(ou.LOG_NONE)
    from baselines import registry

    from .errors import SceneError
    from .metrics import path_metrics
    from .ompl_setup import make_setup, path_states, status_name
    from .scenesets import SceneSource

    scene = _SCENES.get(spec.scene)
    if scene is None:
        try:
            scene = SceneSource.from_id(spec.scene).load()
        except SceneError as e:
            return _base(spec, "invalid", "; ".join(str(p) for p in e.problems))
    planner_spec = registry.get(spec.planner)
    config = planner_spec.config
    if config is not None and hasattr(config, "seed"):
        config = dataclasses.replace(config, seed=spec.seed)
    rec = _base(spec, "failed")
    rec.config = asdict(config) if config is not None else {}
    if scene.dim not in planner_spec.dims:
        rec.status, rec.message = "invalid", f"{spec.planner} does not plan in {scene.dim}D"
        return rec
    if scene.is_dynamic:
        return _execute_dynamic(spec, scene, planner_spec, config, rec)
    ss = make_setup(scene)
    planner = planner_spec.make(ss.getSpaceInformation(), scene, config)
    ss.setPlanner(planner)
    ss.setup()
    world = ss.world
    checks0 = world.state_checks, world.segment_checks
    t0, c0 = time.perf_counter(), time.process_time()
    status = ss.solve(ob.timedPlannerTerminationCondition(spec.time_limit_s))
    if ss.haveExactSolutionPath() and planner_spec.simplify:
        ss.simplifySolution()
    rec.time_s = time.perf_counter() - t0
    rec.cpu_s = time.process_time() - c0
    rec.state_checks = world.state_checks - checks0[0]
    rec.motion_checks = world.segment_checks - checks0[1]
    rec.ompl_status = status_name(status)
    _set_reference(rec, scene)
    result = getattr(planner, "last_result", None)
    rec.message = getattr(result, "reason", "") or getattr(planner, "last_reason", "")
    rec.counters = dict(getattr(planner, "counters", {}) or {})
    if ss.haveExactSolutionPath():
        states = path_states(ss.getSolutionPath(), scene.dim)
        m = path_metrics(world, states)
        rec.solved = True
        rec.certified = m.certified
        rec.length_m, rec.segments = m.length_m, m.segments
        rec.clearance_min_m, rec.clearance_mean_m = m.clearance_min_m, m.clearance_mean_m
        rec.smoothness, rec.turning_rad = m.smoothness, m.turning_rad
        rec.path = [list(s) for s in states]
        rec.length_ratio = _ratio(rec.length_m, rec.reference_length_m)
        rec.status = "solved" if m.certified else "failed"
        if not m.certified:
            rec.message = "the planner's solution collides under the exact swept check"
    else:
        trajectory = getattr(planner, "trajectory", None)
        if trajectory:
            rec.path = [list(s) for s in trajectory]
        rec.status = "timeout" if rec.ompl_status == "timeout" else "failed"
    rec.peak_memory_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return rec


def _set_reference(rec: RunRecord, scene) -> None:
    from .reference import reference

    ref = reference(scene)
    rec.reference_length_m, rec.reference_kind = ref.length, ref.kind


def _ratio(length: float, ref: float) -> float:
    return length / ref if math.isfinite(ref) and ref > 0 else math.nan


def _execute_dynamic(spec, scene, planner_spec, config, rec: RunRecord) -> RunRecord:
    from .dynamic import DynamicConfig, run_dynamic
    from .metrics import path_length, smoothness, turning_angle

    cfg = DynamicConfig()
    t0, c0 = time.perf_counter(), time.process_time()
    res = run_dynamic(scene, planner_spec, config, spec.seed, spec.time_limit_s, cfg)
    rec.time_s = time.perf_counter() - t0
    rec.cpu_s = time.process_time() - c0
    rec.dynamic = True
    rec.collisions, rec.replans, rec.sim_time_s = res.collisions, res.replans, res.sim_time_s
    for k, v in res.cycle_stats(cfg.control_period_s).items():
        setattr(rec, k, v)
    rec.path = [list(q) for q in res.trajectory]
    rec.length_m = path_length(res.trajectory)
    rec.segments = max(0, len(res.trajectory) - 1)
    rec.smoothness, rec.turning_rad = smoothness(res.trajectory), turning_angle(res.trajectory)
    rec.solved = res.reached
    rec.certified = res.reached and res.collisions == 0
    _set_reference(rec, scene)
    if rec.certified:
        rec.length_ratio = _ratio(rec.length_m, rec.reference_length_m)
    rec.status = "solved" if rec.certified else (
        "timeout" if "wall-time limit" in res.message else "failed")
    rec.message = res.message
    rec.peak_memory_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return rec


# -- isolation -------------------------------------------------------------------------------
@dataclass
class _Child:
    spec: RunSpec
    pid: int
    fd: int
    started: float
    chunks: list = field(default_factory=list)


def _start(spec: RunSpec) -> _Child:
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child
        os.close(r)
        faulthandler.disable()  # a crash is recorded by the parent, not dumped on the terminal
        code = 0
        try:
            limit = spec.memory_limit_mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            try:
                rec = execute(spec)
            except MemoryError:
                rec = _base(spec, "memory", f"out of memory (limit {spec.memory_limit_mb} MB)")
            except BaseException as e:  # a planner that raises ends its run, not the sweep
                tb = traceback.format_exception_only(type(e), e)[-1].strip()
                rec = _base(spec, "error", tb)
            data = (rec.to_json() + "\n").encode()
            view = memoryview(data)
            while view:
                n = os.write(w, view)
                view = view[n:]
        except BaseException:
            code = 3
        finally:
            os._exit(code)
    os.close(w)
    return _Child(spec, pid, r, time.monotonic())


def _finish(child: _Child, killed: bool) -> RunRecord:
    _, status = os.waitpid(child.pid, 0)
    os.close(child.fd)
    data = b"".join(child.chunks)
    spec = child.spec
    if killed:
        return _base(spec, "timeout", f"killed {time.monotonic() - child.started:.1f} s after "
                     f"start (time limit {spec.time_limit_s:g} s plus grace)")
    if data.strip():
        try:
            return RunRecord.from_json(data.decode().strip().splitlines()[-1])
        except (ValueError, TypeError) as e:
            return _base(spec, "crash", f"unreadable result from the worker: {e}")
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else sig
        return _base(spec, "crash", f"worker died from signal {name}")
    return _base(spec, "crash", f"worker exited with code {os.WEXITSTATUS(status)} and no "
                                "result")


def run_many(specs, jobs: int = 1, grace_s: float = 2.0, on_record=None) -> list[RunRecord]:
    """Run specs in up to ``jobs`` concurrent isolated children; calls ``on_record(rec)``
    as each finishes (in finishing order) and returns all records."""
    preload()
    pending = list(specs)
    running: dict[int, _Child] = {}
    out: list[RunRecord] = []

    def done(child, killed):
        rec = _finish(child, killed)
        out.append(rec)
        if on_record is not None:
            on_record(rec)

    try:
        while pending or running:
            while pending and len(running) < max(1, jobs):
                c = _start(pending.pop(0))
                running[c.fd] = c
            now = time.monotonic()
            deadline = min(c.started + c.spec.time_limit_s + grace_s for c in running.values())
            ready, _, _ = select.select(list(running), [], [], max(0.0, deadline - now))
            for fd in ready:
                c = running[fd]
                chunk = os.read(fd, 1 << 16)
                if chunk:
                    c.chunks.append(chunk)
                else:
                    del running[fd]
                    done(c, killed=False)
            now = time.monotonic()
            for fd, c in list(running.items()):
                if now > c.started + c.spec.time_limit_s + grace_s:
                    os.kill(c.pid, signal.SIGKILL)
                    del running[fd]
                    done(c, killed=True)
    finally:  # interrupted: take no orphan along
        for c in running.values():
            try:
                os.kill(c.pid, signal.SIGKILL)
                os.waitpid(c.pid, 0)
            except OSError:
                pass
    return out


# -- storage ---------------------------------------------------------------------------------------
class ResultStore:
    """Append-only JSON-lines store of run records (one line per finished run)."""

    def __init__(self, path):
        self.path = Path(path)

    def done_ids(self) -> set[str]:
        return {r.run_id for r in self.records()}

    def records(self) -> list[RunRecord]:
        if not self.path.exists():
            return []
        out = []
        for line in self.path.read_text(encoding="utf-8").splitlines():
            if line.strip():
                try:
                    out.append(RunRecord.from_json(line))
                except (ValueError, TypeError):
                    continue  # a line cut by a crash of the harness itself
        return out

    def append(self, rec: RunRecord) -> None:
        data = (rec.to_json() + "\n").encode()
        if self.path.exists() and self.path.stat().st_size:
            with open(self.path, "rb") as f:  # a line cut by a killed harness: end it
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    data = b"\n" + data
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)
