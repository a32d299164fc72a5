#!/usr/bin/env bash
# Regenerate reports/example/ at the current commit: the Quickstart's default sweep
# (`benchmark run`, --preset quick), its runs compressed beside the report, so that
# `benchmark report reports/example` regenerates the report from them (byte-for-byte:
# the date shown is the sweep's, stored in meta.json).
#   bash reports/make_example.sh            # from the repository root, potplan installed
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-python}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$python" -m benchmarks run --out "$out" -q
mkdir -p reports/example
rm -rf reports/example/runs.jsonl.gz reports/example/meta.json reports/example/ompl
gzip -9n -c "$out/runs.jsonl" > reports/example/runs.jsonl.gz
cp "$out/meta.json" reports/example/meta.json
cp -r "$out/ompl" reports/example/ompl  # `benchmark arena reports/example` opens them
"$python" -m benchmarks report reports/example
if command -v chromium >/dev/null; then
  bash reports/screenshot.sh reports/example/report.html reports/example/first-screen.png
fi
echo "reports/example/: runs.jsonl.gz ($(zcat reports/example/runs.jsonl.gz | wc -l) runs), meta.json, ompl/, report.html, report.md"
