#!/usr/bin/env bash
# The integrator table of docs/simulator.md ("Integrators"): the 100 s disturbed helix (bb-fbsmc) at 250 Hz,
# 500 Hz, 1 kHz and 10 kHz, without and with a 30 ms motor lag, each method against CVODE Adams at rtol 1e-12.
# Writes docs/integrators.json and rewrites the table between the markers in docs/simulator.md.
#
#   scripts/integrators.sh              about 2-4 minutes on the 2-core development machine
#   DURATION=10 scripts/integrators.sh  a short pass (checks the script; do not commit its figures)
#
# Environment: BUILD_DIR (default build/release, configured and built here if needed).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BUILD_DIR=${BUILD_DIR:-build/release}
DURATION=${DURATION:-100}
# The measurement apps are off in the test command's release tree (scripts/test.sh): switched on here.
if [ ! -f "$BUILD_DIR/build.ninja" ]; then cmake --preset release -DBIOQUAD_BUILD_MEASUREMENT_APPS=ON >/dev/null
else cmake "$BUILD_DIR" -DBIOQUAD_BUILD_MEASUREMENT_APPS=ON >/dev/null; fi
cmake --build "$BUILD_DIR" --target bioquad_integrator_bench >/dev/null
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bench=$BUILD_DIR/apps/bioquad_integrator_bench
"$bench" --duration "$DURATION" --json "$tmp/none.json"
"$bench" --duration "$DURATION" --motor-lag 0.03 --json "$tmp/lag.json"
python3 scripts/integrators_table.py "$tmp/none.json" "$tmp/lag.json" --json docs/integrators.json \
  --doc docs/simulator.md --commit "$(git rev-parse --short HEAD)"
