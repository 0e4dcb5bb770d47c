#!/usr/bin/env bash
# What building double on bioquad's own elementary functions (-DBIOQUAD_ELEMENTARY_DOUBLE=ON,
# include/bioquad/elementary.hpp, docs/paper-notes.md C19) buys in speed and moves in docs/results.md, for the
# decision whether to make it the default: writes docs/elementary-double.md.
#
# Builds the simulator and the benchmarks twice (BUILD_ROOT/default without the option, BUILD_ROOT/own with
# it), counts instructions with callgrind (cascade step of every pair, the 100 s rk4 flight, the campaign's
# robustness slice), measures the same wall-clock figures interleaved (medians), then runs scripts/reproduce.py
# with each build's bioquad_sim into BUILD_ROOT/reproduce (never docs/) and compares each results.md with the
# committed docs/results.md figure by figure. About 25 minutes on the shared 2-core machine, most of it the two
# reproductions.
#
#   scripts/elementary_study.sh           the document
#   QUICK=1 scripts/elementary_study.sh   short measurements (checks the script; writes BUILD_ROOT/elementary-double.md)
#
# Environment: BUILD_ROOT (default build/elementary), REUSE_REPRODUCE=1 (keep BUILD_ROOT/reproduce.json from an
# earlier run of the same builds instead of reproducing again). Needs valgrind and scripts/setup.sh's .venv.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
BUILD_ROOT=${BUILD_ROOT:-$ROOT/build/elementary}
QUICK=${QUICK:-0}
log() { printf 'elementary_study: %s\n' "$*" >&2; }
start_s=$(date +%s)
python=python3
if [ -x .venv/bin/python ]; then python=$ROOT/.venv/bin/python; fi
command -v valgrind >/dev/null || { echo "elementary_study: valgrind is needed" >&2; exit 1; }

for build in default own; do
  option=OFF
  if [ "$build" = own ]; then option=ON; fi
  log "configure + build ($build: BIOQUAD_ELEMENTARY_DOUBLE=$option) in $BUILD_ROOT/$build"
  cmake -S "$ROOT" -B "$BUILD_ROOT/$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBIOQUAD_BUILD_TESTS=OFF \
    -DBIOQUAD_BUILD_EXAMPLES=OFF -DBIOQUAD_BUILD_FIRMWARE_TESTS=OFF -DBIOQUAD_BUILD_PYTHON=OFF \
    -DBIOQUAD_BUILD_BENCHMARKS=ON -DBIOQUAD_ELEMENTARY_DOUBLE=$option >"$BUILD_ROOT/cmake_$build.txt"
  cmake --build "$BUILD_ROOT/$build" --target bioquad_sim bioquad_campaign bioquad_bench_micro bioquad_bench_profile \
    bioquad_bench_rss >"$BUILD_ROOT/build_$build.txt"
done

quick=()
out=$ROOT/docs/elementary-double.md
if [ "$QUICK" = 1 ]; then
  quick=(--quick)
  out=$BUILD_ROOT/elementary-double.md
fi
log "instructions and wall time of both builds"
"$python" scripts/elementary_study.py measure --default "$BUILD_ROOT/default" --own "$BUILD_ROOT/own" \
  --out "$BUILD_ROOT/measure.json" "${quick[@]}"
whole=1
if [ "${REUSE_REPRODUCE:-0}" = 1 ] && [ -f "$BUILD_ROOT/reproduce.json" ]; then
  log "reusing $BUILD_ROOT/reproduce.json"
  whole=0
else
  log "scripts/reproduce.py with both builds (into $BUILD_ROOT/reproduce, not docs/)"
  "$python" scripts/elementary_study.py reproduce --default "$BUILD_ROOT/default" --own "$BUILD_ROOT/own" \
    --work "$BUILD_ROOT/reproduce" --out "$BUILD_ROOT/reproduce.json"
fi
"$python" scripts/elementary_study.py report --measure "$BUILD_ROOT/measure.json" --reproduce "$BUILD_ROOT/reproduce.json" \
  --md "$out" --elapsed-s $((whole * ($(date +%s) - start_s)))
log "wrote $out in $(($(date +%s) - start_s)) s"
