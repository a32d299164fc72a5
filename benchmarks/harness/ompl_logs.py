"""OMPL-format benchmark logs of a sweep, one per scene, for ``ompl_benchmark_statistics``
and Planner Arena.

What the logs say, so that a Planner Arena database never contradicts our report:

- ``solved`` is our **certified** success
  (:attr:`benchmarks.harness.records.RunRecord.succeeded`): a path that collides
  under the exact swept check, or a dynamic run that collided, is never solved
  there; the planner's own claim is the separate ``claimed solution``.
- ``status`` is a real OMPL ``PlannerStatus`` for every run (:func:`log_status`),
  dynamic and killed runs included.
- Each experiment states the time limit its runs had (a dynamic scene's execution limit,
  not the static one).
- One configuration per planner: run attributes (the seed) and unset values are not
  settings; planners appear in one fixed order in every log (the sweep's order).
- ``solution length`` is OMPL's: for a rotating robot (SE(2), SE(3)) the path's length in
  the state space's metric, turns included; ``distance travelled`` is its reference
  point's (for a translating robot, the same number).
- The seed and the reference length are not plottable run attributes (they are in
  ``runs.csv``; the length ratio to the reference is).
- The ``human`` row of crowd episodes (kind ``replay``, a recorded walk) is no planner
  and is left out of the logs; the report shows it.
- ``+simplify`` entries log what OMPL's ``Benchmark`` logs with ``simplify`` on: ``time``
  is the solve, ``simplification time`` the simplifier, ``solution length`` the
  planner's path before simplification (only if that path is certified too) and the
  ``simplified solution ...`` attributes the certified final path; Planner Arena's
  "include results after simplification" then shows both.  The raw path's clearance,
  smoothness and segments are not measured (left empty).
- Anytime planners (RRT*, BIT*; PRM's roadmap size) carry OMPL's progress properties,
  sampled every 0.05 s (:mod:`benchmarks.harness.anytime`); a run's ``best cost`` is
  written only when its final path is certified.
- Experiment properties (Planner Arena's "problem parameters"): the members of a scene
  family are one experiment (``<set>-<family>``) whose logs differ in the family's
  parameters (``obstacles INTEGER = 20``, ``robot TEXT = square``) and ``scene``; the
  scenarios of one MovingAI map are one experiment (``<set>-<map>``) with ``bucket`` and
  ``line``.  Other scenes are an experiment each (``<set>-<scene>``).  A property is
  written only where it varies among an experiment's logs: Planner Arena 1.0.1's
  Progress tab filters its progress table on a parameter with a single value, a column
  that table lacks, and fails.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from baselines.variants import base_of, settings_of
from potplan.problem import FailureCode

from ..world.ompl_setup import OmplStatus
from .anytime import TIME
from .folder import write_folder
from .records import RunStatus


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return repr(float(v)) if isinstance(v, float) else str(v)


def log_status(r) -> OmplStatus:
    """The OMPL status a run is logged with.

    A static run keeps the planner's own status, except that a claimed exact solution
    that failed certification is logged as ABORT (no valid solution came out).  A run
    the harness ended (timeout kill, crash, memory) is TIMEOUT or CRASH; a dynamic run
    is EXACT_SOLUTION when it reached the goal without a collision, TIMEOUT at its wall
    limit, APPROXIMATE_SOLUTION when it drove but did not arrive, ABORT when it collided.
    """
    if r.status is RunStatus.SOLVED:
        return OmplStatus.EXACT_SOLUTION
    if r.status is RunStatus.TIMEOUT:
        return OmplStatus.TIMEOUT
    if r.status in (RunStatus.CRASH, RunStatus.MEMORY, RunStatus.ERROR):
        return OmplStatus.CRASH
    code = r.reason_code
    if code == FailureCode.INVALID_START.value:
        return OmplStatus.INVALID_START
    if code == FailureCode.INVALID_GOAL.value:
        return OmplStatus.INVALID_GOAL
    if code == FailureCode.COLLISION.value or r.collisions:
        return OmplStatus.ABORT
    if not r.dynamic and r.ompl_status and r.ompl_status != OmplStatus.EXACT_SOLUTION.value:
        return OmplStatus(r.ompl_status)
    return OmplStatus.APPROXIMATE_SOLUTION if len(r.path) > 1 else OmplStatus.ABORT


RUN_PROPERTIES = [
    ("time", "REAL", lambda r: r.time_s),
    ("cpu time", "REAL", lambda r: r.cpu_s),
    ("compute time", "REAL", lambda r: r.compute_s),
    ("time to goal", "REAL", lambda r: r.time_to_goal_s),
    ("memory", "REAL", lambda r: r.peak_memory_mb),
    ("solved", "BOOLEAN", lambda r: r.succeeded),
    ("claimed solution", "BOOLEAN", lambda r: r.solved),
    ("correct solution", "BOOLEAN", lambda r: r.certified),
    ("certified", "BOOLEAN", lambda r: r.certified),
    ("status", "ENUM", lambda r: log_status(r).code),
    # OMPL's: the length in the state space's metric (a rotating robot's turns count)
    ("solution length", "REAL", lambda r: _ompl_length(r, "length_m", "state_length")),
    ("distance travelled", "REAL", lambda r: r.length_m if r.succeeded else math.nan),
    ("length ratio", "REAL", lambda r: r.length_ratio if r.succeeded else math.nan),
    ("solution clearance", "REAL", lambda r: r.clearance_min_m),
    ("mean clearance", "REAL", lambda r: r.clearance_mean_m),
    ("solution smoothness", "REAL", lambda r: r.smoothness),
    ("turning angle", "REAL", lambda r: r.turning_rad),
    ("solution segments", "INTEGER", lambda r: r.segments),
    ("state checks", "INTEGER", lambda r: r.state_checks),
    ("motion checks", "INTEGER", lambda r: r.motion_checks),
    ("collisions", "INTEGER", lambda r: r.collisions),
    ("replans", "INTEGER", lambda r: r.replans),
    ("cycle time p95", "REAL", lambda r: r.cycle_p95_s),
]

def _solution(attr: str):
    return lambda r: getattr(r, attr) if r.succeeded else math.nan


def _ompl_length(r, travel: str, state: str) -> float:
    """A certified path's length as OMPL measures it: the state-space length of a
    rotating robot's path (``state``), else the reference point's (``travel``)."""
    if not r.succeeded:
        return math.nan
    value = getattr(r, state)
    return value if r.space in ("SE2", "SE3") else getattr(r, travel)


#: a ``+simplify`` entry's properties: OMPL's time and length before simplification,
#: then the simplified path's (our certified one)
_RAW = {"time": lambda r: r.time_s - r.simplification_s,
        "solution length": lambda r: _ompl_length(r, "raw_length_m", "raw_state_length"),
        "solution clearance": lambda r: math.nan, "mean clearance": lambda r: math.nan,
        "solution smoothness": lambda r: math.nan, "turning angle": lambda r: math.nan,
        "solution segments": lambda r: None}
SIMPLIFIED_PROPERTIES = [
    ("simplification time", "REAL", lambda r: r.simplification_s),
    ("simplified solution length", "REAL",
     lambda r: _ompl_length(r, "length_m", "state_length")),
    ("simplified solution clearance", "REAL", _solution("clearance_min_m")),
    ("simplified solution smoothness", "REAL", _solution("smoothness")),
    ("simplified solution segments", "INTEGER", lambda r: r.segments if r.succeeded else None),
    ("simplified correct solution", "BOOLEAN", lambda r: r.certified),
]


def run_properties(simplify: bool) -> list:
    """The run properties a planner's block lists (more for ``+simplify`` entries)."""
    if not simplify:
        return RUN_PROPERTIES
    return [(n, t, _RAW.get(n, f)) for n, t, f in RUN_PROPERTIES] + SIMPLIFIED_PROPERTIES


#: config keys that are run attributes, not settings
_NOT_SETTINGS = {"seed"}


def settings(config: dict) -> list[tuple[str, object]]:
    """A planner's settings as logged: sorted, without run attributes or unset values."""
    return [(k, v) for k, v in sorted((config or {}).items())
            if k not in _NOT_SETTINGS and v is not None]


@dataclass
class Experiment:
    """What one log is to Planner Arena: an experiment name (logs of one name are one
    "problem") and its properties, ``(name, SQL type, value)``."""

    name: str
    properties: list = field(default_factory=list)


_MOVINGAI = re.compile(r"-b(\d+)-l(\d+)$")
_IDENT = re.compile(r"[a-z][a-z0-9_]*$")
#: names Planner Arena's database already uses, or SQL words (property names are columns)
_TAKEN = {"id", "name", "totaltime", "timelimit", "memorylimit", "runcount", "version",
          "hostname", "cpuinfo", "date", "seed", "setup", "set", "index", "order", "group"}


def log_name(scene_id: str) -> str:
    """A scene's log stem: its file's stem, ``-lLINE`` for a MovingAI scenario."""
    path, _, line = scene_id.partition("#")
    return Path(path).stem + (f"-l{line}" if line else "")


def experiment_of(scene_id: str, set_name: str, scene=None) -> Experiment:
    """The experiment a scene's log belongs to (see the module's docstring)."""
    stem = Path(scene_id.split("#")[0]).stem
    prefix = f"{set_name}-" if set_name else ""
    props = []
    tags = [str(t) for t in getattr(scene, "tags", ())]
    family = next((t.split(":", 1)[1] for t in tags if t.startswith("family:")), None)
    movingai = _MOVINGAI.search(getattr(scene, "name", "") or "")
    if family is not None:
        for t in tags:
            key, sep, value = t.partition(":")
            if sep and key != "family" and _IDENT.match(key) and key not in _TAKEN:
                props.append((key, *_typed(value)))
        props.append(("scene", "TEXT", stem))
        return Experiment(prefix + family, props)
    if movingai is not None:
        props += [("bucket", "INTEGER", int(movingai.group(1))),
                  ("line", "INTEGER", int(movingai.group(2)))]
        return Experiment(prefix + Path(scene_id.split("#")[0]).name.split(".")[0], props)
    return Experiment(prefix + log_name(scene_id), props)


def _with_settings(exp: Experiment, swept: tuple) -> Experiment:
    """A variant's log: its planner settings are the experiment's properties, as OMPL's
    ``Benchmark::addExperimentParameter`` records a swept parameter (Planner Arena filters
    on them); the planner keeps its base name, so the values line up in one plot."""
    extra = [(k if k not in _TAKEN else f"p_{k}", *_typed(v)) for k, v in swept]
    return Experiment(exp.name, exp.properties + extra)


def varying(experiments: list[Experiment]) -> list[Experiment]:
    """The experiments with only the properties that vary among the logs of one name."""
    values: dict[tuple[str, str], set] = {}
    for e in experiments:
        for n, _, v in e.properties:
            values.setdefault((e.name, n), set()).add(v)
    return [Experiment(e.name, [(n, t, v) for n, t, v in e.properties
                                if len(values[(e.name, n)]) > 1]) for e in experiments]


def _typed(value: str) -> tuple[str, object]:
    for kind, cast in (("INTEGER", int), ("REAL", float)):
        try:
            return kind, cast(value)
        except ValueError:
            continue
    return "TEXT", value.replace("=", "-")


def _header(exp: Experiment, scene: str, recs, meta: dict, planners: dict) -> list[str]:
    limits = sorted({r.time_limit_s for r in recs if math.isfinite(r.time_limit_s)})
    limit = limits[-1] if limits else meta.get("time_limit_s", 0)
    return [f"potplan version {meta.get('suite_version', '')}",
            f"Experiment {exp.name}", f"{len(exp.properties)} experiment properties",
            *(f"{n} {t} = {v}" for n, t, v in exp.properties),
            f"Running on {meta.get('machine', {}).get('hostname', 'unknown')}",
            f"Starting at {meta.get('date', '')[:19].replace('T', ' ')}",
            "<<<|", f"scene {scene}", "|>>>",
            "<<<|", json.dumps(meta.get("machine", {})), "|>>>",
            f"{meta.get('seed', 0)} is the random seed",
            f"{limit} seconds per run",
            f"{meta.get('memory_limit_mb', 0)} MB per run",
            f"{max(len(v) for v in planners.values())} runs per planner",
            f"{sum(r.time_s for r in recs if math.isfinite(r.time_s))} seconds spent to "
            "collect the data",
            "1 enum type", "status|" + "|".join(s.label for s in OmplStatus),
            f"{len(planners)} planners"]


def _simplifies(planner: str, recs) -> bool:
    from baselines import registry

    try:
        return registry.get(planner).simplify
    except registry.RegistryError:  # a plugin's planner no longer registered
        return any(math.isfinite(r.simplification_s) for r in recs)


def _progress(recs) -> list[str]:
    """A planner block's progress section (OMPL's format), or nothing without samples."""
    names = sorted({k for r in recs for s in r.progress for k in s} - {TIME})
    if not names:
        return []
    lines = [f"{len(names) + 1} progress properties", TIME, *names, f"{len(recs)} runs"]
    for r in recs:  # an uncertified run's best cost is not a solution's cost
        shown = [n for n in (TIME, *names) if r.succeeded or not n.startswith("best cost")]
        lines.append("".join(",".join(_fmt(s.get(n, math.nan)) if n in shown else ""
                                      for n in (TIME, *names)) + ",;" for s in r.progress))
    return lines


def _planner_block(pname: str, prs) -> list[str]:
    cfg = settings(prs[0].config)
    props = run_properties(_simplifies(pname, prs))
    lines = [pname, f"{len(cfg)} common properties", *(f"{k} = {v}" for k, v in cfg),
             f"{len(props)} properties for each run", *(f"{n} {t}" for n, t, _ in props),
             f"{len(prs)} runs"]
    lines += ["; ".join(_fmt(f(r)) for _, _, f in props) + "; " for r in prs]
    return lines + _progress(prs) + ["."]


def write_ompl_logs(records, out: Path, meta: dict, scenes: dict | None = None) -> list[Path]:
    """One OMPL benchmark log per scene (the format ``ompl_benchmark_statistics`` reads)
    of ``records``, held in memory; ``scenes`` (scene id -> loaded scene) gives the
    experiments their properties.  A sweep's end passes the records it read for its
    tables (without paths); :func:`write_ompl_logs_of_store` holds one log's at a time."""
    by_log: dict[tuple, list] = {}  # (scene, a variant's settings): its runs
    for r in records:
        if r.replayed:
            continue  # the human row: a recording, no planner (see the module docstring)
        by_log.setdefault(_log_key(r), []).append(r)
    set_names = {key: recs[0].set_name for key, recs in by_log.items()}
    return _write_logs(set_names, by_log.__getitem__, out, meta, scenes)


def write_ompl_logs_of_store(store, out: Path, meta: dict, scenes: dict | None = None,
                             wanted: set[str] | None = None) -> list[Path]:
    """The same logs, of the runs ``wanted`` (all without it) of a
    :class:`~benchmarks.harness.store.ResultStore`, holding one log's runs at a time: a
    first read without paths finds each log's runs' places in the file (a
    :class:`LogIndex`), then each log reads its own (a 100,000-run sweep's records are
    never all in memory)."""
    index = LogIndex()
    for place, r in store.locate(lite=True):
        if wanted is None or r.run_id in wanted:
            index.add(place, r)
    return index.write(store, out, meta, scenes)


class LogIndex:
    """Where each log's runs are in a store: filled by :meth:`add` during any pass over
    :meth:`~benchmarks.harness.store.ResultStore.locate`, so that a store too large to
    hold is written one log's runs at a time (:func:`write_ompl_logs_of_store`)."""

    def __init__(self):
        self.places: dict[tuple, list[int]] = {}
        self.set_names: dict[tuple, str] = {}

    def add(self, place: int, r) -> None:
        if r.replayed:
            return  # the human row: a recording, no planner
        key = _log_key(r)
        self.places.setdefault(key, []).append(place)
        self.set_names.setdefault(key, r.set_name)

    def write(self, store, out: Path, meta: dict, scenes: dict | None = None) -> list[Path]:
        """Write the indexed logs, reading each log's runs from ``store``."""
        return _write_logs(self.set_names,
                           lambda key: list(store.read_at(self.places[key], lite=True)),
                           out, meta, scenes)


def _log_key(r) -> tuple:
    """The log a run belongs to: its scene and its planner variant's settings."""
    return r.scene, tuple(settings_of(r.planner).items())


def _write_logs(set_names: dict, runs_of, out: Path, meta: dict, scenes) -> list[Path]:
    """Write the log of each key of ``set_names`` (key -> its set), its runs from
    ``runs_of(key)``, in key order, as the folder ``out/ompl`` (:func:`write_folder`:
    the sweep's logs replace the folder's as one set; each log's text is built as it is
    written)."""
    order = {p: k for k, p in enumerate(meta.get("planners") or [])}
    keys = sorted(set_names)
    experiments = varying([_with_settings(experiment_of(scene, set_names[scene, s],
                                                        (scenes or {}).get(scene)), s)
                           for scene, s in keys])

    names = _unique_names(keys, set_names)

    def files():
        for (scene, swept), exp, name in zip(keys, experiments, names):
            recs = runs_of((scene, swept))
            planners: dict[str, list] = {}
            for r in sorted(recs, key=lambda r: (order.get(r.planner, len(order)), r.planner,
                                                 r.index)):
                planners.setdefault(base_of(r.planner) if swept else r.planner, []).append(r)
            lines = _header(exp, scene, recs, meta, planners)
            for pname, prs in planners.items():
                lines += _planner_block(pname, prs)
            yield name, "\n".join(lines) + "\n"

    return write_folder(out / "ompl", files())


def _unique_names(keys: list, set_names: dict) -> list[str]:
    """Each log's file name: the scene's stem (:func:`log_name`) and its variant's
    settings; a name two logs would share (one scene file name in two sets, as
    ``basic/open.yaml`` and ``3d/open.yaml``: the second overwrote the first) takes its
    set's name in front, and one still shared (one stem twice in a set) a digest of its
    scene's id instead."""
    def name(key, prefix: str = "") -> str:
        scene, swept = key
        tail = "".join(f"--{k}-{v}" for k, v in swept)
        return f"{prefix}{log_name(scene)}{re.sub(r'[^A-Za-z0-9_.=-]', '_', tail)}.log"

    names = [name(k) for k in keys]
    for prefix in (lambda k: f"{set_names[k]}-",
                   lambda k: hashlib.sha256(k[0].encode()).hexdigest()[:8] + "-"):
        seen = Counter(names)
        names = [n if seen[n] < 2 else name(k, prefix(k)) for n, k in zip(names, keys)]
    return names
