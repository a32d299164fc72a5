"""Provenance and the stored forms of a sweep's results.

Layout of a results folder (``benchmark run --out DIR``):

- ``runs.jsonl``: one JSON record per finished run, appended as each run ends (the
  source of truth; paths included), see :class:`benchmarks.harness.records.RunRecord`;
- ``runs.csv`` and ``runs.parquet``: the tidy per-run table (one row per run, config and
  counters as JSON text, provenance columns), rewritten at the end of every sweep;
- ``ompl/<scene>.log``: an OMPL-format benchmark log per scene
  (:mod:`benchmarks.harness.ompl_logs`), readable by the ``ompl_benchmark_statistics``
  entry point of the wheel (``ompl_benchmark_statistics DIR/ompl/*.log -d arena.db`` for
  Planner Arena);
- ``meta.json``: the sweep's provenance (suite version, git commit, library versions,
  machine, command line, seed, runs, limits, date);
- ``problems.txt``: scene files that could not be loaded, one line each.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import socket
import subprocess
from dataclasses import asdict
from pathlib import Path

from .. import __version__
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


TABLE_DROP = ("path", "cycle_positions", "collision_cycles", "cycle_plans", "subgoals",
              "progress")  # in runs.jsonl and the OMPL logs


def table_rows(records, meta: dict) -> list[dict]:
    rows = []
    for r in records:
        d = asdict(r)
        for k in TABLE_DROP:
            d.pop(k, None)
        d["status"] = r.status.value
        d["tags"] = ",".join(r.tags)
        d["scene_tags"] = ",".join(r.scene_tags)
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


def write_meta(out: Path, meta: dict) -> None:
    tmp = out / "meta.json.tmp"
    tmp.write_text(json.dumps(meta, indent=2, sort_keys=True), encoding="utf-8")
    os.replace(tmp, out / "meta.json")
