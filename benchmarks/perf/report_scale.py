"""Time the report for a large sweep (target: 10,000 runs in under 30 s).

    benchmark run --out results          # any stored sweep to replicate
    python benchmarks/perf/report_scale.py results [--runs 10000]

Replicates the stored records (new indices and run ids) up to ``--runs`` records in a
temporary folder, then times ``write_report`` on it, thumbnails included.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import tempfile
import time
from pathlib import Path

from benchmarks.harness.store import ResultStore
from benchmarks.report import write_report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", default="results")
    ap.add_argument("--runs", type=int, default=10_000)
    args = ap.parse_args(argv)
    base = ResultStore(Path(args.folder) / "runs.jsonl").records()
    if not base:
        raise SystemExit(f"{args.folder}: no runs to replicate")
    with tempfile.TemporaryDirectory() as d:
        out = Path(d)
        shutil.copy(Path(args.folder) / "meta.json", out / "meta.json")
        lines = []
        k = 0
        while len(lines) < args.runs:
            for r in base:
                if len(lines) >= args.runs:
                    break
                lines.append(dataclasses.replace(r, run_id=f"{r.run_id}-x{k}",
                                                 index=r.index + 1000 * k).to_json())
            k += 1
        (out / "runs.jsonl").write_text("\n".join(lines) + "\n")
        t0 = time.perf_counter()
        html, _ = write_report(out)
        elapsed = time.perf_counter() - t0
        size = html.stat().st_size / 1e6
    print(f"report for {len(lines):,} runs: {elapsed:.1f} s ({size:.1f} MB HTML); target < 30 s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
