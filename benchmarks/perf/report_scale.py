"""Time the end of a large sweep and its report (target: 100,000 runs, report < 60 s).

    benchmark run --out results          # any stored sweep to replicate
    python benchmarks/perf/report_scale.py results [--runs 100000]

Replicates the stored records (new indices and run ids) up to ``--runs`` records in a
temporary folder, streaming them to its ``runs.jsonl``, then times, one after the other,
what ``benchmark run`` does after its last run -- read the store, write the tables
(CSV, parquet) and the OMPL logs -- and ``write_report`` (thumbnails included).  Prints
each phase's time and this process's peak memory after it: the sweep's parent reads the
records without their paths (``ResultStore.iter_records(lite=True)``), the report only
the few it draws with them, so memory grows with the number of runs' numbers, not with
their paths.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import resource
import shutil
import tempfile
import time
from pathlib import Path

from benchmarks.harness.export import write_tables
from benchmarks.harness.ompl_logs import write_ompl_logs
from benchmarks.harness.store import ResultStore, runs_path
from benchmarks.report import write_report


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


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
        t0 = time.perf_counter()
        records = list(ResultStore(out / "runs.jsonl").iter_records(lite=True))
        write_tables(records, out, meta)
        write_ompl_logs(records, out, meta)
        del records
        t1 = time.perf_counter()
        print(f"end of sweep (read without paths, tables, OMPL logs): {t1 - t0:.1f} s; "
              f"peak memory {peak_mb():,.0f} MB")
        html, _ = write_report(out)
        t2 = time.perf_counter()
        mb = html.stat().st_size / 1e6
        print(f"report for {n:,} runs: {t2 - t1:.1f} s ({mb:.1f} MB HTML), target < 60 s; "
              f"peak memory {peak_mb():,.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
