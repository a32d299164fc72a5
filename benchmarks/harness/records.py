"""The schema of a sweep: what one run is (:class:`RunSpec`), what it gives
(:class:`RunRecord`), its typed status, and the identity that keys it in the store.

A run's id covers everything that changes its outcome: the scene's *content* (hash of
the file, and of the map it references), the planner name and its config hash, the run
index, the seed, the time and memory limits, and the suite version.  So a resumed sweep
never mistakes another sweep's run for its own, and two processes computing the same run
compute the same id.  A run's *seed* depends only on the sweep seed, the scene's key (its
path relative to the scenes folder, so the same checkout anywhere gives the same seeds),
the planner name and the index.

Records carry :data:`SCHEMA_VERSION`; :meth:`RunRecord.from_json` refuses a record of
another schema, a record with unknown fields instead of dropping them, and a record
whose fields break the schema's types (:mod:`benchmarks.harness.validation`: a stored
folder may come from anyone).
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import hashlib
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .. import __version__
from ..errors import PotplanError
from .validation import RecordFault, check_fields


@functools.cache
def _fields_of(cls) -> tuple[dict, dict, frozenset]:
    """(field -> default, field -> default factory, fields without either) of a
    dataclass, computed once."""
    plain, factories, required = {}, {}, set()
    for f in dataclasses.fields(cls):
        if f.default_factory is not dataclasses.MISSING:
            factories[f.name] = f.default_factory
        elif f.default is not dataclasses.MISSING:
            plain[f.name] = f.default
        else:
            required.add(f.name)
    return plain, factories, frozenset(required)


@functools.cache
def _names_of(cls) -> tuple[str, ...]:
    """A dataclass's field names in declaration order (the order lines are written in:
    the heavy per-step lists last)."""
    return tuple(f.name for f in dataclasses.fields(cls))


def _share_strings(d: dict) -> None:
    """One string object for the names every record repeats (planner, scene, set, tags,
    statuses): a report holds every run's numbers, and a hundred thousand copies of
    each name were a sixth of their memory (7.25 -> 6.18 KB a record)."""
    for k, v in d.items():
        if type(v) is str and len(v) <= 256:
            d[k] = sys.intern(v)
        elif k in ("tags", "scene_tags") and type(v) is list:
            d[k] = [sys.intern(t) if type(t) is str else t for t in v]


#: the ``kind`` of a replayed recording (:attr:`baselines.registry.PlannerKind.REPLAY`)
REPLAY_KIND = "replay"

#: version of the run-record schema (bump when a field changes meaning or is removed)
SCHEMA_VERSION = 2


class RunStatus(str, enum.Enum):
    """The outcome of one run.  Only ``SOLVED`` is a success: a certified path."""

    SOLVED = "solved"  #: certified: every segment passes the exact swept check
    FAILED = "failed"  #: the planner ended without a certified path
    TIMEOUT = "timeout"  #: the time limit ended it (its own condition, or the kill)
    MEMORY = "memory"  #: it met the address-space limit
    ERROR = "error"  #: the planner raised
    CRASH = "crash"  #: the worker died (signal, no result)
    INVALID = "invalid"  #: the scene did not load, or the planner does not fit it


class SchemaError(PotplanError):
    """A stored record that this version of the suite cannot read as it was written."""


class UnknownFieldsError(SchemaError):
    """A record with fields this schema lacks (``field``: the first, sorted): a store
    skips that record and names it, a single record refuses to parse."""

    def __init__(self, message: str, field: str, run_id: str = ""):
        super().__init__(message)
        self.field, self.run_id = field, run_id


def _named_id(d: dict) -> str:
    """The run id a parsed line names, for a message about it ("" if it is no string)."""
    rid = d.get("run_id")
    return rid[:200] if type(rid) is str else ""


#: the names a stored status may have
_STATUSES = frozenset(s.value for s in RunStatus)


def run_seed(master_seed: int, scene_key: str, planner: str, index: int) -> int:
    """The seed of one run, from the sweep's seed, the scene's key, planner and index.

    >>> run_seed(1, "basic/wall.yaml", "rrt", 0) == run_seed(1, "basic/wall.yaml", "rrt", 0)
    True
    """
    h = hashlib.sha256(f"{master_seed}|{scene_key}|{planner}|{index}".encode()).digest()
    return int.from_bytes(h[:4], "little") & 0x7FFFFFFF


@dataclass(frozen=True)
class RunSpec:
    """One run to execute.

    scene : a scene source id (``FILE.yaml`` or ``FILE.scen#LINE``), where to load it.
    scene_key : the scene's name relative to the scenes folder (seeds, run ids, logs).
    scene_hash : hash of the scene's content (see :func:`benchmarks.world.scene.content_hash`).
    config_hash : hash of the planner's config as registered.
    perception : what map-based planners observe of moving obstacles in a dynamic scene
        (:class:`potplan.problem.Perception` value; part of the run id).
    sim_limit_s : a simulated drive's wall budget (reactive and local planners on static
        scenes), separate from ``time_limit_s``, which then bounds the controller's own
        compute; 0 means no separate budget.  Part of the run id when set.
    """

    scene: str
    planner: str
    index: int
    seed: int
    time_limit_s: float = 5.0
    memory_limit_mb: int = 4096
    set_name: str = ""
    scene_key: str = ""
    scene_hash: str = ""
    config_hash: str = ""
    perception: str = "sensor"
    sim_limit_s: float = 0.0
    scene_tags: tuple = ()  # the scene's tags, for the records of runs that never ran

    @classmethod
    def of_record(cls, rec, perception: str = "sensor") -> RunSpec:
        """The spec the stored record ``rec`` ran from, to run it again (``benchmark
        replay``): ``perception`` is the sweep's model (``meta.json``), which the record
        of a static run does not keep."""
        return cls(rec.scene, rec.planner, rec.index, rec.seed, rec.time_limit_s,
                   rec.memory_limit_mb, rec.set_name, rec.scene_key, rec.scene_hash,
                   rec.config_hash, perception, rec.sim_limit_s)

    @property
    def wall_limit_s(self) -> float:
        """The run's wall-time limit: the larger of its two budgets."""
        return max(self.time_limit_s, self.sim_limit_s)

    @property
    def run_id(self) -> str:
        parts = [self.scene_key or self.scene, self.scene_hash, self.planner, self.config_hash,
                 self.index, self.seed, repr(float(self.time_limit_s)), self.memory_limit_mb,
                 self.perception, __version__, SCHEMA_VERSION]
        if self.sim_limit_s:
            parts.append(f"sim={float(self.sim_limit_s)!r}")
        key = "|".join(str(x) for x in parts)
        h = hashlib.sha256(key.encode()).hexdigest()[:12]
        stem = Path((self.scene_key or self.scene).split("#")[0]).stem
        line = (self.scene_key or self.scene).partition("#")[2]
        return f"{stem}{'-l' + line if line else ''}-{self.planner}-{self.index}-{h}"


@dataclass(slots=True)
class RunRecord:
    """The typed result of one run (units in the names).  Slotted: a report holds every
    run's record, and without a ``__dict__`` each is 4.2 KB instead of 6.2 KB."""

    run_id: str
    scene: str
    set_name: str
    planner: str
    index: int
    seed: int
    status: RunStatus
    schema_version: int = SCHEMA_VERSION
    scene_key: str = ""
    scene_hash: str = ""
    config_hash: str = ""
    kind: str = ""
    tags: list = field(default_factory=list)  # the planner's registry tags (its roles)
    scene_tags: list = field(default_factory=list)  # the scene's tags (family, parameters)
    ompl_status: str = ""
    reason_code: str = ""
    solved: bool = False
    certified: bool = False
    time_s: float = math.nan
    cpu_s: float = math.nan
    # like-for-like times (issue 12): the planner's own deciding, the drive, and both
    compute_s: float = math.nan  # offline: the solve; reactive: its controller calls only
    travel_s: float = math.nan  # driving the path at the robot's speed limit (simulated)
    time_to_goal_s: float = math.nan  # plan then drive (offline, reactive); interleaved
    peak_memory_mb: float = math.nan
    length_m: float = math.nan  # the distance the robot's reference point travels
    # a rotating robot (SE(2), SE(3)): the path's length in OMPL's metric of the space
    state_length: float = math.nan
    space: str = ""  # the robot's state space: R2, R3, SE2, SE3
    reference_length_m: float = math.nan
    reference_kind: str = ""
    reference_lower_m: float = math.nan  # a lower bound, where the reference is an upper one
    grid_optimum_m: float = math.nan  # MovingAI: the 8-connected grid graph's optimum
    length_ratio: float = math.nan
    clearance_min_m: float = math.nan
    clearance_mean_m: float = math.nan
    smoothness: float = math.nan
    turning_rad: float = math.nan
    segments: int = 0
    state_checks: int = 0
    motion_checks: int = 0
    time_limit_s: float = math.nan
    sim_limit_s: float = 0.0  # a simulated drive's separate wall budget (0: none)
    memory_limit_mb: int = 0
    host: str = ""  # the machine the run ran on (on a cluster: its worker's)
    dynamic: bool = False
    perception: str = ""
    control_period_s: float = math.nan
    collisions: int = 0
    sim_time_s: float = math.nan
    stopped_s: float = math.nan
    stopped_fraction: float = math.nan
    oracle_arrival_s: float = math.nan
    free_arrival_s: float = math.nan  # agents: the static shortest path at full speed
    arrival_basis: str = ""  # what arrival_ratio divides by: "oracle" or "static path"
    arrival_ratio: float = math.nan
    collision_cycles: list = field(default_factory=list)  # dynamic: cycles that collided
    replans: int = 0
    cycle_mean_s: float = math.nan
    cycle_p95_s: float = math.nan
    cycle_max_s: float = math.nan
    over_period_fraction: float = math.nan
    cycle_p95_crowded_s: float = math.nan  # cycles with 30+ moving obstacles in range
    max_in_range: int = 0  # the most moving obstacles within sensor range in a cycle
    accel_limit_mps2: float = math.nan  # dynamic: the loop's robot model (NaN: none)
    clamped_cycles: int = 0  # dynamic: cycles whose command the robot model clamped
    # dynamic: nearness to the moving obstacles and the motion's quality
    # (benchmarks.harness.proximity)
    min_distance_m: float = math.nan
    intimate_s: float = math.nan
    min_ttc_s: float = math.nan
    path_irregularity: float = math.nan
    jerk_mps3: float = math.nan
    simplification_s: float = math.nan  # +simplify: OMPL's simplifier (inside time_s)
    raw_length_m: float = math.nan  # +simplify: the planner's certified path before it
    raw_state_length: float = math.nan  # ... and its state-space length (rotating robots)
    progress: list = field(default_factory=list)  # anytime: OMPL's progress samples
    message: str = ""
    config: dict = field(default_factory=dict)
    counters: dict = field(default_factory=dict)
    # the per-step lists last (only drawings and replays use them; a lite read stops here)
    cycle_positions: list = field(default_factory=list)  # dynamic: robot at t = k * period
    cycle_plans: list = field(default_factory=list)  # dynamic, GRID: local path per cycle
    subgoals: list = field(default_factory=list)  # dynamic, GRID: the local map's sub-goals
    agent_positions: list = field(default_factory=list)  # agents: [x, y] present per cycle
    path: list = field(default_factory=list)

    @classmethod
    def for_spec(cls, spec: RunSpec, status: RunStatus, message: str = "",
                 reason_code: str = "") -> RunRecord:
        """A record of ``spec`` with nothing measured yet, carrying its planner's kind and
        roles and its scene's tags (a killed or crashed run is still the paper's planner's
        run on a noisy scene, for the claims)."""
        from baselines import registry

        try:
            planner = registry.get(spec.planner)
            kind, tags = planner.kind.value, sorted(planner.tags)
        except registry.RegistryError:  # e.g. a plugin's planner no longer loaded
            kind, tags = "", []
        return cls(spec.run_id, spec.scene, spec.set_name, spec.planner, spec.index, spec.seed,
                   RunStatus(status), scene_key=spec.scene_key, scene_hash=spec.scene_hash,
                   config_hash=spec.config_hash, message=message, reason_code=str(reason_code),
                   time_limit_s=spec.time_limit_s, sim_limit_s=spec.sim_limit_s,
                   memory_limit_mb=spec.memory_limit_mb, kind=kind, tags=tags,
                   scene_tags=[str(t) for t in spec.scene_tags])

    @property
    def succeeded(self) -> bool:
        return self.status is RunStatus.SOLVED

    @property
    def replayed(self) -> bool:
        """A replayed recording (the ``human`` row, kind ``replay``), not a planner's run:
        in no claim, no set's winner, no OMPL log."""
        return self.kind == REPLAY_KIND

    def to_json(self) -> str:
        """One JSON line.  The fields are plain values, lists and dicts (no nested
        dataclasses), so they are written as they are: ``dataclasses.asdict`` deep-copied
        every path point first, 4 ms of a run's 9 ms of bookkeeping."""
        d = {name: getattr(self, name) for name in _names_of(type(self))}
        d["status"] = self.status.value
        return json.dumps(d, allow_nan=True, separators=(",", ":"))

    @classmethod
    def from_json(cls, line: str) -> RunRecord:
        """Parse one stored line.

        Raises
        ------
        SchemaError
            For a record of another schema version; :class:`UnknownFieldsError` for
            one with fields this schema lacks.
        RecordFault
            For a field missing or of a type, value or size the schema does not allow
            (:mod:`benchmarks.harness.validation`).
        ValueError
            For a line that is not a JSON object (e.g. cut by a crash).
        """
        d = json.loads(line)
        if not isinstance(d, dict):
            raise ValueError("not a JSON object")
        version = d.get("schema_version", 1)
        if version != SCHEMA_VERSION:
            raise SchemaError(f"record {d.get('run_id', '?')} has schema version {version}, "
                              f"this suite reads {SCHEMA_VERSION}")
        plain, factories, required = _fields_of(cls)
        unknown = sorted(d.keys() - plain.keys() - factories.keys() - required)
        if unknown:
            raise UnknownFieldsError(f"record {d.get('run_id', '?')} has unknown fields "
                                     f"{', '.join(unknown)}", unknown[0], _named_id(d))
        try:
            missing = required - d.keys()
            if missing:
                raise RecordFault(sorted(missing)[0], "missing")
            check_fields(d, cls, _STATUSES)
        except RecordFault as e:
            e.run_id = _named_id(d)
            raise
        d["status"] = RunStatus(d["status"])
        _share_strings(d)
        # what __init__ would do, without its 70 keyword arguments (a 100,000-run store
        # reads in seconds): the stored values, and defaults or fresh lists and dicts for
        # the fields a line lacks
        rec = object.__new__(cls)
        put = object.__setattr__
        for k, v in plain.items():
            if k not in d:
                put(rec, k, v)
        for k, f in factories.items():
            if k not in d:
                put(rec, k, f())
        for k, v in d.items():
            put(rec, k, v)
        return rec


class Isolation(str, enum.Enum):
    """How runs are separated from each other (``benchmark run --isolation``)."""

    #: a fresh child forked for every run (default): nothing of one run reaches the next;
    #: before its run, the child solves a canned problem with the run's planner, so that
    #: the run's solve is a warm one, as in OMPL's ``Benchmark`` (ours:
    #: :mod:`benchmarks.harness.warm_child`)
    RUN = "run"
    #: a fresh child per run that runs only its run: its solve pays the fork's
    #: first-touch costs (a planner's first solve in a process; the default before the
    #: warm children)
    COLD = "cold"
    #: ``--jobs`` long-lived forked workers run one run after another (ours, for corpora of
    #: short runs: no fork, teardown and copy-on-write faults per run); each run is seeded
    #: before it creates its OMPL objects, as in a fresh child, and a run that crashes,
    #: hangs or exhausts memory ends its worker, which is replaced
    #: (:mod:`benchmarks.harness.workers`)
    WORKER = "worker"
