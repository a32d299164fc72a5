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

import dataclasses
import datetime as _dt
import functools
import hashlib
import json
import os
import platform
import socket
import subprocess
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


@functools.lru_cache(maxsize=1)
def code_digest() -> str:
    """A digest (16 hex digits) of the suite's code as this process runs it: every
    ``.py`` file of ``potplan``, ``baselines`` and ``benchmarks``, by path within its
    package.  Two processes with one digest run the same planners, harness and checks,
    installed from a wheel or a checkout alike (the git commit says nothing of an
    installed copy or of uncommitted edits)."""
    import baselines
    import potplan

    h = hashlib.sha256()
    for package in (potplan, baselines, Path(__file__).resolve().parents[1]):
        root = Path(package) if isinstance(package, Path) else Path(package.__file__).parent
        for f in sorted(root.rglob("*.py")):
            h.update(f"{root.name}/{f.relative_to(root).as_posix()}\0".encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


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
        "code_digest": code_digest(),
        "versions": versions,
        "machine": {"hostname": socket.gethostname(), "platform": platform.platform(),
                    "processor": platform.processor() or platform.machine(),
                    "cpus": os.cpu_count()},
        "command": " ".join(["benchmark", *argv]),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        **sweep,
    }


TABLE_DROP = ("path", "cycle_positions", "collision_cycles", "cycle_plans", "subgoals",
              "agent_positions",
              "progress")  # in runs.jsonl and the OMPL logs


#: rows written per chunk of the tables: a sweep's tables are written chunk by chunk, so
#: the parent never holds a 100,000-row frame
TABLE_CHUNK = 10_000


def table_row(r, meta: dict) -> dict:
    """One run's row of ``runs.csv`` / ``runs.parquet``: the record's fields without its
    per-step lists, lists and dicts as text, plus provenance columns (``machine`` is the
    sweep's host, ``host`` the run's: on a cluster, its worker's)."""
    d = {name: getattr(r, name) for name, _ in _record_columns()}
    d["status"] = r.status.value
    d["tags"] = ",".join(r.tags)
    d["scene_tags"] = ",".join(r.scene_tags)
    d["config"] = json.dumps(r.config, sort_keys=True)
    d["counters"] = json.dumps(r.counters, sort_keys=True)
    d["suite_version"] = meta.get("suite_version", "")
    d["git_commit"] = meta.get("git_commit", "")
    d["machine"] = meta.get("machine", {}).get("hostname", "")
    return d


def table_columns() -> dict[str, str]:
    """Column -> type (``float``, ``int``, ``bool``, ``str``) of the tables, in order:
    the record's fields (lists and dicts written as text) and the provenance columns.
    The Parquet schema comes from here, not from one chunk's values (a chunk whose
    messages are all empty must not type the column for the next)."""
    return dict(_record_columns()) | {"suite_version": "str", "git_commit": "str",
                                      "machine": "str"}


@functools.lru_cache(maxsize=1)
def _record_columns() -> tuple[tuple[str, str], ...]:
    from .records import RunRecord

    return tuple((f.name, f.type if f.type in ("float", "int", "bool") else "str")
                 for f in dataclasses.fields(RunRecord) if f.name not in TABLE_DROP)


def write_tables(records, out: Path, meta: dict) -> int:
    """Write ``runs.csv`` and ``runs.parquet`` from ``records`` (any iterable: read once,
    :data:`TABLE_CHUNK` rows at a time); returns the number of rows.  Each table is
    written beside and then moved over the old one, so a failure leaves the old."""
    import pandas as pd

    cols = table_columns()
    floats = {c: "float64" for c, t in cols.items() if t == "float"}
    from .folder import fresh

    csv_tmp, pq_tmp = fresh(out / "runs.csv.tmp"), fresh(out / "runs.parquet.tmp")
    parquet = _ParquetChunks(pq_tmp, cols)
    n = 0
    with open(csv_tmp, "x", encoding="utf-8", newline="") as csv:
        for chunk in _chunks((table_row(r, meta) for r in records), TABLE_CHUNK):
            # typed by the columns, not by the chunk's values: a float field holding 2
            # in a chunk of ints would be written "2" there and "2.0" elsewhere
            df = pd.DataFrame(chunk, columns=list(cols)).astype(floats)
            df.to_csv(csv, index=False, header=n == 0)
            parquet.write(df)
            n += len(df)
        if n == 0:
            pd.DataFrame(columns=list(cols)).to_csv(csv, index=False)
    os.replace(csv_tmp, out / "runs.csv")
    if parquet.close():
        os.replace(pq_tmp, out / "runs.parquet")
    return n


def _chunks(items, size: int):
    chunk = []
    for item in items:
        chunk.append(item)
        if len(chunk) == size:
            yield chunk
            chunk = []
    if chunk:
        yield chunk


class _ParquetChunks:
    """A Parquet file written one row group per chunk with the tables' fixed schema;
    nothing (and ``close`` False) without pyarrow: the CSV and JSON lines carry the same
    data."""

    TYPES = {"float": "float64", "int": "int64", "bool": "bool_", "str": "string"}

    def __init__(self, path: Path, cols: dict[str, str]):
        try:
            import pyarrow as pa
        except ImportError:
            self.schema = None
            return
        self.path, self.writer = path, None
        self.schema = pa.schema([(c, getattr(pa, self.TYPES[t])()) for c, t in cols.items()])

    def write(self, df) -> None:
        if self.schema is None:
            return
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(df, schema=self.schema, preserve_index=False)
        if self.writer is None:
            self.writer = pq.ParquetWriter(self.path, table.schema)
        self.writer.write_table(table)

    def close(self) -> bool:
        if self.schema is None:
            return False
        if self.writer is None:  # no rows: an empty table with the columns
            import pandas as pd

            self.write(pd.DataFrame(columns=list(self.schema.names)))
        self.writer.close()
        return True


def write_meta(out: Path, meta: dict) -> None:
    from .folder import write_atomic

    write_atomic(out / "meta.json", json.dumps(meta, indent=2, sort_keys=True))
