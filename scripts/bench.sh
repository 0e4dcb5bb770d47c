#!/usr/bin/env bash
# The benchmark report of issue 6 in one command: builds bioquad (Release) with the benchmark suite, runs it,
# and writes docs/benchmarks.md and docs/benchmarks.json (every figure and the machine it ran on).
#
#   scripts/bench.sh            the whole report (about 4-5 minutes on the 2-core development machine)
#   QUICK=1 scripts/bench.sh    a fast pass of every step (short runs; for checking the script, not for figures)
#
# Environment: BUILD_DIR (default build/bench), OUT_DIR (default docs), TMPDIR (CSV scratch files, default
# /tmp). Needs what scripts/setup.sh installs; valgrind for the instruction profiles (installed if missing
# and root, else that section is skipped).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
BUILD_DIR=${BUILD_DIR:-$ROOT/build/bench}
OUT_DIR=${OUT_DIR:-$ROOT/docs}
QUICK=${QUICK:-0}
RAW=$BUILD_DIR/bench-raw
log() { printf 'bench: %s\n' "$*" >&2; }

start_s=$(date +%s)
mkdir -p "$RAW" "$OUT_DIR"
rm -f "$RAW"/*.json "$RAW"/*.txt "$RAW"/*.out

log "configure + build (Release) in $BUILD_DIR"
cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBIOQUAD_BUILD_TESTS=OFF \
  -DBIOQUAD_BUILD_EXAMPLES=OFF -DBIOQUAD_BUILD_FIRMWARE_TESTS=OFF -DBIOQUAD_BUILD_BENCHMARKS=ON \
  -DBIOQUAD_BUILD_MEASUREMENT_APPS=ON >"$RAW/cmake.txt"
PY_TARGETS=()
if [ -x "$ROOT/.venv/bin/python" ] && grep -q '^BIOQUAD_BUILD_PYTHON:BOOL=ON' "$BUILD_DIR/CMakeCache.txt"; then
  PY_TARGETS=(_core bioquad_python_sources)
fi
cmake --build "$BUILD_DIR" --target bioquad_bench_micro bioquad_bench_sim bioquad_bench_profile bioquad_bench_rss bioquad_sim \
  bioquad_cvode_bench "${PY_TARGETS[@]}" >"$RAW/build.txt"

if [ "$QUICK" = 1 ]; then
  MICRO_FLAGS=(--benchmark_min_time=0.01 --benchmark_repetitions=1)
  SIM_FILTER='1kHz|format'
  SIM_REPS=1
  CVODE_1K=(--duration 10 --rtol 1e-6 1e-8 --bdf-rtol 1e-8)
  CVODE_10K=(--duration 1 --rtol 1e-6 1e-8 --bdf-rtol 1e-8)
  LONG_S=100
  PROFILE_S=0.2
  PY_FLAGS=(--reps 1 --calls 20000)
else
  MICRO_FLAGS=(--benchmark_min_time=0.3 --benchmark_repetitions=3)
  SIM_FILTER='.'
  SIM_REPS=3
  CVODE_1K=(--rtol 1e-5 1e-6 1e-7 1e-8 1e-9 --bdf-rtol 1e-6 1e-8)
  CVODE_10K=(--rtol 1e-6 1e-7 1e-8 1e-9 --bdf-rtol 1e-6 1e-8)
  LONG_S=1000
  PROFILE_S=2
  PY_FLAGS=(--reps 5 --calls 200000)
fi

log "micro-benchmarks (controller, plant, mixer, shunting)"
"$BUILD_DIR/bench/bioquad_bench_micro" "${MICRO_FLAGS[@]}" --benchmark_report_aggregates_only=true \
  --benchmark_out="$RAW/micro.json" --benchmark_out_format=json >"$RAW/micro.txt"

log "simulator benchmarks (100 s disturbed, 1 kHz and 10 kHz, with and without CSV)"
"$BUILD_DIR/bench/bioquad_bench_sim" --benchmark_filter="$SIM_FILTER" --benchmark_repetitions=$SIM_REPS \
  --benchmark_report_aggregates_only=false --benchmark_out="$RAW/sim.json" --benchmark_out_format=json >"$RAW/sim.txt"

log "bioquad_sim processes: wall time and peak resident memory"
python3 "$ROOT/bench/report.py" processes --sim "$BUILD_DIR/apps/bioquad_sim" --rss "$BUILD_DIR/bench/bioquad_bench_rss" --long "$LONG_S" \
  --out "$RAW/processes.json"

if [ "${#PY_TARGETS[@]}" -gt 0 ]; then
  log "Python package: simulate() against the bioquad_sim process, Controller.update from Python"
  PYTHONPATH="$BUILD_DIR/python" "$ROOT/.venv/bin/python" "$ROOT/bench/python_bench.py" --sim "$BUILD_DIR/apps/bioquad_sim" \
    "${PY_FLAGS[@]}" --out "$RAW/python.json"
else
  log "no .venv with nanobind (scripts/setup.sh): the Python section is left out of the report"
fi

log "CVODE configuration at 1 kHz (bb-fbsmc) and 10 kHz (bb-bsmc)"
RESTARTS=(--restarts reinit reinit_last_step keep_history)
"$BUILD_DIR/apps/bioquad_cvode_bench" --rate 1000 --controller bb-fbsmc "${RESTARTS[@]}" "${CVODE_1K[@]}" \
  --json "$RAW/cvode_1khz.json" >"$RAW/cvode_1khz.txt"
"$BUILD_DIR/apps/bioquad_cvode_bench" --controller bb-bsmc "${RESTARTS[@]}" "${CVODE_10K[@]}" \
  --json "$RAW/cvode_10khz.json" >"$RAW/cvode_10khz.txt"

if ! command -v valgrind >/dev/null 2>&1 && [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
  log "installing valgrind (instruction profiles)"
  DEBIAN_FRONTEND=noninteractive apt-get -qq -y -o DPkg::Lock::Timeout=600 install --no-install-recommends \
    valgrind >/dev/null 2>&1 || true
fi
if command -v valgrind >/dev/null 2>&1; then
  log "callgrind instruction profiles"
  cg() {  # cg NAME TOGGLE COMMAND...
    local name=$1 toggle=$2
    shift 2
    valgrind --tool=callgrind --callgrind-out-file="$RAW/cg_$name.out" --toggle-collect="$toggle" "$@" \
      >/dev/null 2>"$RAW/cg_$name.log"
    callgrind_annotate --threshold=100 "$RAW/cg_$name.out" >"$RAW/cg_$name.txt" 2>/dev/null
  }
  P="$BUILD_DIR/bench/bioquad_bench_profile"
  cg cascade_double_bb-bsmc '*profiled_region*' "$P" cascade bb-bsmc double 4096
  cg cascade_float_bb-bsmc '*profiled_region*' "$P" cascade bb-bsmc float 4096
  cg cascade_double_cb-smc '*profiled_region*' "$P" cascade cb-smc double 4096
  cg derivative_double '*profiled_region*' "$P" derivative double 4096
  cg sim_1khz '*Simulator::run*' "$BUILD_DIR/apps/bioquad_sim" --scenario disturbed --rate 1000 \
    --controller bb-fbsmc --duration "$PROFILE_S" --quiet
  cg sim_1khz_csv '*Simulator::run*' "$BUILD_DIR/apps/bioquad_sim" --scenario disturbed --rate 1000 \
    --log-rate 1000 --controller bb-fbsmc --duration "$PROFILE_S" --quiet --out /dev/null
  cg sim_1khz_rk4 '*Simulator::run*' "$BUILD_DIR/apps/bioquad_sim" --scenario disturbed --rate 1000 \
    --controller bb-fbsmc --integrator rk4 --duration "$PROFILE_S" --quiet
else
  log "valgrind not available: the instruction profiles are left out of the report"
fi

log "writing $OUT_DIR/benchmarks.md and $OUT_DIR/benchmarks.json"
python3 "$ROOT/bench/report.py" report --raw "$RAW" --build "$BUILD_DIR" --root "$ROOT" \
  --elapsed-s $(($(date +%s) - start_s)) --quick "$QUICK" --md "$OUT_DIR/benchmarks.md" --json "$OUT_DIR/benchmarks.json"
log "done in $(($(date +%s) - start_s)) s"
