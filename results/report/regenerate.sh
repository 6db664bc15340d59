#!/bin/bash
# Regenerates results/report/: the `lotus report` page of results/debris_chase and a screenshot of
# it in headless Chromium (Debian's chromium). Run from the repository root:
#   bash results/report/regenerate.sh [LOTUS_EXECUTABLE]      (default build/studies/lotus)
set -eu
LOTUS=${1:-build/studies/lotus}
"$LOTUS" report results/debris_chase --out results/report/debris_chase.html --overwrite
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking \
  --disable-component-update --disable-sync --disable-dev-shm-usage --hide-scrollbars --user-data-dir="$profile" \
  --window-size=1280,2400 --screenshot=results/report/debris_chase.png \
  "file://$PWD/results/report/debris_chase.html" 2> /dev/null
echo "results/report: debris_chase.html ($(stat -c %s results/report/debris_chase.html) bytes), debris_chase.png"
