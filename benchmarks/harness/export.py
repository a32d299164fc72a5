"""Provenance and the stored forms of a sweep's results.

Layout of a results folder (``benchmark run --out DIR``):

- ``runs.jsonl``: one JSON record per finished run, appended as each run ends (the
  source of truth; paths included), see :class:`benchmarks.harness.records.RunRecord`;
- ``runs.csv`` and ``runs.parquet``: the tidy per-run table (one row per run, config and
  counters as JSON text, provenance columns), rewritten at the end of every sweep;
- ``ompl/<scene>.log``: an OMPL-format benchmark log per scene, with our metrics as run
  properties, readable by the ``ompl_benchmark_statistics`` entry point of the wheel
  (``ompl_benchmark_statistics DIR/ompl/*.log -d arena.db`` for Planner Arena);
- ``meta.json``: the sweep's provenance (suite version, git commit, library versions,
  machine, command line, seed, runs, limits, date);
- ``problems.txt``: scene files that could not be loaded, one line each.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import socket
import subprocess
from dataclasses import asdict
from pathlib import Path

from .. import __version__
from ..world.ompl_setup import OmplStatus
from .records import SCHEMA_VERSION


def git_commit() -> str:
    here = Path(__file__).resolve().parent.parent
    try:
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5)
        return out.stdout.strip() if out.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance(argv: list[str], **sweep) -> dict:
    """Everything needed to say where a sweep's numbers came from."""
    import fcl
    import numpy
    import ompl
    import shapely

    versions = {"potplan": __version__, "ompl": getattr(ompl, "__version__", "2.0.1"),
                "numpy": numpy.__version__, "python-fcl": getattr(fcl, "__version__", "?"),
                "shapely": shapely.__version__, "python": platform.python_version()}
    try:
        from importlib.metadata import version

        versions["ompl"] = version("ompl")
        versions["python-fcl"] = version("python-fcl")
    except Exception:  # noqa: BLE001 - metadata is optional information
        pass
    return {
        "schema_version": SCHEMA_VERSION,
        "suite_version": __version__,
        "git_commit": git_commit(),
        "versions": versions,
        "machine": {"hostname": socket.gethostname(), "platform": platform.platform(),
                    "processor": platform.processor() or platform.machine(),
                    "cpus": os.cpu_count()},
        "command": " ".join(["benchmark", *argv]),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        **sweep,
    }


TABLE_DROP = ("path", "cycle_positions", "collision_cycles", "cycle_plans", "subgoals")


def table_rows(records, meta: dict) -> list[dict]:
    rows = []
    for r in records:
        d = asdict(r)
        for k in TABLE_DROP:
            d.pop(k, None)
        d["status"] = r.status.value
        d["tags"] = ",".join(r.tags)
        d["config"] = json.dumps(d["config"], sort_keys=True)
        d["counters"] = json.dumps(d["counters"], sort_keys=True)
        d["suite_version"] = meta.get("suite_version", "")
        d["git_commit"] = meta.get("git_commit", "")
        d["machine"] = meta.get("machine", {}).get("hostname", "")
        rows.append(d)
    return rows


def write_tables(records, out: Path, meta: dict) -> None:
    import pandas as pd

    df = pd.DataFrame(table_rows(records, meta))
    tmp = out / "runs.csv.tmp"
    df.to_csv(tmp, index=False)
    os.replace(tmp, out / "runs.csv")
    try:
        tmp = out / "runs.parquet.tmp"
        df.to_parquet(tmp, index=False)
        os.replace(tmp, out / "runs.parquet")
    except ImportError:
        pass  # pyarrow missing: the CSV and JSON lines carry the same data


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return repr(float(v)) if isinstance(v, float) else str(v)


RUN_PROPERTIES = [
    ("time", "REAL", lambda r: r.time_s),
    ("cpu time", "REAL", lambda r: r.cpu_s),
    ("memory", "REAL", lambda r: r.peak_memory_mb),
    ("solved", "BOOLEAN", lambda r: r.solved),
    ("correct solution", "BOOLEAN", lambda r: r.certified),
    ("certified", "BOOLEAN", lambda r: r.certified),
    ("status", "ENUM", lambda r: OmplStatus(r.ompl_status).code if r.ompl_status else 0),
    ("solution length", "REAL", lambda r: r.length_m if r.solved else math.nan),
    ("reference length", "REAL", lambda r: r.reference_length_m),
    ("length ratio", "REAL", lambda r: r.length_ratio),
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
    ("seed", "INTEGER", lambda r: r.seed),
]


def write_ompl_logs(records, out: Path, meta: dict) -> list[Path]:
    """One OMPL benchmark log per scene (the format ``ompl_benchmark_statistics`` reads)."""
    folder = out / "ompl"
    folder.mkdir(exist_ok=True)
    by_scene: dict[str, list] = {}
    for r in records:
        by_scene.setdefault(r.scene, []).append(r)
    written = []
    for scene, recs in sorted(by_scene.items()):
        planners: dict[str, list] = {}
        for r in recs:
            planners.setdefault(r.planner, []).append(r)
        name = Path(scene.split("#")[0]).stem + (f"-l{scene.split('#')[1]}" if "#" in scene
                                                 else "")
        lines = [f"potplan version {meta.get('suite_version', '')}",
                 f"Experiment {name}", "0 experiment properties",
                 f"Running on {meta.get('machine', {}).get('hostname', 'unknown')}",
                 f"Starting at {meta.get('date', '')[:19].replace('T', ' ')}",
                 "<<<|", f"scene {scene}", "|>>>",
                 "<<<|", json.dumps(meta.get("machine", {})), "|>>>",
                 f"{meta.get('seed', 0)} is the random seed",
                 f"{meta.get('time_limit_s', 0)} seconds per run",
                 f"{meta.get('memory_limit_mb', 0)} MB per run",
                 f"{max(len(v) for v in planners.values())} runs per planner",
                 f"{sum(r.time_s for r in recs if math.isfinite(r.time_s))} seconds spent to "
                 "collect the data",
                 "1 enum type", "status|" + "|".join(s.label for s in OmplStatus),
                 f"{len(planners)} planners"]
        for pname, prs in planners.items():
            lines.append(pname)
            cfg = prs[0].config or {}
            lines.append(f"{len(cfg)} common properties")
            lines += [f"{k} = {v}" for k, v in sorted(cfg.items())]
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


def write_meta(out: Path, meta: dict) -> None:
    tmp = out / "meta.json.tmp"
    tmp.write_text(json.dumps(meta, indent=2, sort_keys=True), encoding="utf-8")
    os.replace(tmp, out / "meta.json")
