#!/usr/bin/env bash
# Screenshot the first screen of a report in headless Chromium and report console errors.
#   apt-get install -y chromium     # Debian's package, once
#   bash reports/screenshot.sh results/report.html reports/example/first-screen.png
set -euo pipefail
html=$(realpath "${1:-results/report.html}")
png=${2:-first-screen.png}
profile=$(mktemp -d)
log=$(mktemp)
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$profile" --enable-logging=stderr --v=0 \
  --window-size=1300,1000 --screenshot="$png" "file://$html" 2>"$log" || true
rm -rf "$profile"
if grep -E "CONSOLE|Uncaught" "$log" >/dev/null; then
  echo "console errors:"; grep -E "CONSOLE|Uncaught" "$log"; rm -f "$log"; exit 1
fi
rm -f "$log"
[ -s "$png" ] && echo "wrote $png (no console errors)"
