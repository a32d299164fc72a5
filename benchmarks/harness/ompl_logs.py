"""OMPL-format benchmark logs of a sweep, one per scene, for ``ompl_benchmark_statistics``
and Planner Arena.

What the logs say, so that a Planner Arena database never contradicts our report:

- ``solved`` is our **certified** success (:attr:`RunRecord.succeeded`): a path that
  collides under the exact swept check, or a dynamic run that collided, is never solved
  there; the planner's own claim is the separate ``claimed solution``.
- ``status`` is a real OMPL ``PlannerStatus`` for every run (:func:`log_status`),
  dynamic and killed runs included.
- Each experiment states the time limit its runs had (a dynamic scene's execution limit,
  not the static one).
- One configuration per planner: run attributes (the seed) and unset values are not
  settings; planners appear in one fixed order in every log (the sweep's order).
- The seed and the reference length are not plottable run attributes (they are in
  ``runs.csv``; the length ratio to the reference is).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from potplan.problem import FailureCode

from ..world.ompl_setup import OmplStatus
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
    ("solution length", "REAL", lambda r: r.length_m if r.succeeded else math.nan),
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
#: config keys that are run attributes, not settings
_NOT_SETTINGS = {"seed"}


def settings(config: dict) -> list[tuple[str, object]]:
    """A planner's settings as logged: sorted, without run attributes or unset values."""
    return [(k, v) for k, v in sorted((config or {}).items())
            if k not in _NOT_SETTINGS and v is not None]


def _header(name: str, scene: str, recs, meta: dict, planners: dict) -> list[str]:
    limits = sorted({r.time_limit_s for r in recs if math.isfinite(r.time_limit_s)})
    limit = limits[-1] if limits else meta.get("time_limit_s", 0)
    return [f"potplan version {meta.get('suite_version', '')}",
            f"Experiment {name}", "0 experiment properties",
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


def write_ompl_logs(records, out: Path, meta: dict) -> list[Path]:
    """One OMPL benchmark log per scene (the format ``ompl_benchmark_statistics`` reads)."""
    folder = out / "ompl"
    folder.mkdir(exist_ok=True)
    by_scene: dict[str, list] = {}
    for r in records:
        by_scene.setdefault(r.scene, []).append(r)
    order = {p: k for k, p in enumerate(meta.get("planners") or [])}
    written = []
    for scene, recs in sorted(by_scene.items()):
        planners: dict[str, list] = {}
        for r in sorted(recs, key=lambda r: (order.get(r.planner, len(order)), r.planner)):
            planners.setdefault(r.planner, []).append(r)
        name = Path(scene.split("#")[0]).stem + (f"-l{scene.split('#')[1]}" if "#" in scene
                                                 else "")
        lines = _header(name, scene, recs, meta, planners)
        for pname, prs in planners.items():
            cfg = settings(prs[0].config)
            lines += [pname, f"{len(cfg)} common properties"]
            lines += [f"{k} = {v}" for k, v in cfg]
            lines.append(f"{len(RUN_PROPERTIES)} properties for each run")
            lines += [f"{n} {t}" for n, t, _ in RUN_PROPERTIES]
            lines.append(f"{len(prs)} runs")
            for r in sorted(prs, key=lambda r: r.index):
                lines.append("; ".join(_fmt(f(r)) for _, _, f in RUN_PROPERTIES) + "; ")
            lines.append(".")
        path = folder / f"{name}.log"
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        written.append(path)
    return written
