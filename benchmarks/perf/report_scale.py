"""Time the end of a large sweep and its report (target: 100,000 runs, report < 60 s).

    benchmark run --out results          # any stored sweep to replicate
    python benchmarks/perf/report_scale.py results [--runs 100000]

Replicates the stored records (new indices and run ids) up to ``--runs`` records in a
temporary folder, streaming them to its ``runs.jsonl``, then times, one after the other,
what ``benchmark run`` does after its last run -- read the store, write the tables
(CSV, parquet) and the OMPL logs -- and ``write_report`` (thumbnails included).  Each
phase runs in its own forked process, so each peak memory printed is that phase's own
(the store's replication is not in it): the tables stream the records without their
paths (``ResultStore.iter_records(lite=True)``), the logs hold one scene's runs at a time
(``write_ompl_logs_of_store``), so their memory should not grow with the runs; the
report holds every run's numbers (not their paths) and reads paths only for the few it
draws.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import shutil
import tempfile
import time
from pathlib import Path

from benchmarks.harness.export import write_tables
from benchmarks.harness.ompl_logs import write_ompl_logs_of_store
from benchmarks.harness.store import ResultStore, runs_path
from benchmarks.report import write_report


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def phase(label: str, work) -> None:
    """Run ``work`` in a forked child and print its wall time and its own peak memory."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        t0 = time.perf_counter()
        work()
        os.write(w, json.dumps([time.perf_counter() - t0, peak_mb()]).encode())
        os._exit(0)
    os.close(w)
    with os.fdopen(r) as f:
        data = f.read()
    _, status = os.waitpid(pid, 0)
    if not data:
        raise SystemExit(f"{label}: failed (status {status})")
    wall, mb = json.loads(data)
    print(f"{label}: {wall:.1f} s; peak memory {mb:,.0f} MB")


def replicate(source: Path, out: Path, runs: int) -> int:
    """Write ``runs`` records to ``out/runs.jsonl``, cycling over ``source``'s."""
    base = list(ResultStore(runs_path(source) or source / "runs.jsonl").iter_records())
    if not base:
        raise SystemExit(f"{source}: no runs to replicate")
    written, k = 0, 0
    with open(out / "runs.jsonl", "w", encoding="utf-8") as f:
        while written < runs:
            for r in base[: runs - written]:
                f.write(dataclasses.replace(r, run_id=f"{r.run_id}-x{k}",
                                            index=r.index + 1000 * k).to_json() + "\n")
                written += 1
            k += 1
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", default="results")
    ap.add_argument("--runs", type=int, default=100_000)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        out = Path(d)
        shutil.copy(Path(args.folder) / "meta.json", out / "meta.json")
        n = replicate(Path(args.folder), out, args.runs)
        size = (out / "runs.jsonl").stat().st_size / 1e6
        print(f"{n:,} runs stored ({size:,.0f} MB of JSON lines); peak memory so far "
              f"{peak_mb():,.0f} MB")
        meta = json.loads((out / "meta.json").read_text())
        store = ResultStore(out / "runs.jsonl")
        phase("end of sweep: tables (runs without paths, streamed)",
              lambda: write_tables(store.iter_records(lite=True), out, meta))
        phase("end of sweep: OMPL logs (one scene's runs at a time)",
              lambda: write_ompl_logs_of_store(store, out, meta))
        phase(f"report for {n:,} runs (target < 60 s)", lambda: write_report(out))
        mb = (out / "report.html").stat().st_size / 1e6
        print(f"report.html: {mb:.1f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
