#!/usr/bin/env bash
# Build bioquad (release preset) and run the full test suite, then build and run it again under
# AddressSanitizer and UndefinedBehaviorSanitizer (asan preset). The asan build leaves out (CMakePresets.json,
# docs/testing.md) what runs no host code of its own: the fuzzer (built with both sanitizers already), the
# Cortex-M4F image under QEMU with its host-side recorder, the install test, the plots, the example, the
# measurement apps, and the Python module (an ASan-instrumented extension cannot load into an uninstrumented
# interpreter). Before the suite, the Python package is installed into .venv and built as a wheel
# (scripts/install_python.sh). Extra arguments go to both ctest runs. Exits with the first failing status.
# The sanitizer build keeps line tables only (-g1: about 40 % less compile time than -g), drops
# [[gnu::flatten]] (src/sim/flight/plant_model.hpp) and builds the typed tests in double only (tests/scalars.hpp).
# It leaves out three of UBSan's checks that cost more compile time than all the others (a test file: 31.6 s
# with them, 18.0 s without; ASan alone 17.4 s) and that the run has otherwise: null (ASan reports the
# dereference), alignment (Eigen's own assertions, on in this Debug build) and vptr (the dynamic type
# behind a pointer or a cast: bioquad's two interfaces, Reference and ExternalController, are never cast).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

# Each phase's wall time, printed as it ends and again at the end: CI's budget is 30 minutes on 2 cores.
start=$SECONDS phase_start=$SECONDS timings=()
phase() {
  local took=$((SECONDS - phase_start))
  timings+=("$(printf '%-22s %4d s' "$1" "$took")")
  printf 'test.sh: %s took %d s (%d s so far)\n' "$1" "$took" "$((SECONDS - start))"
  phase_start=$SECONDS
}
report() { printf 'test.sh: phase times\n'; printf '  %s\n' "${timings[@]}"; }
trap report EXIT

bash scripts/setup.sh --test
phase setup
# The Crazyflie firmware's sources beside the clone, when there: its targets and tests (cmake/crazyflie.cmake).
cf=../shared/vendor/crazyflie-firmware; cf_args=(); [ -d "$cf" ] && cf_args=(-DFETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE="$(cd "$cf" && pwd)")
# The Python module is built once, by pip (scripts/install_python.sh), and its tests run on that install;
# the benchmarks build in their own tree (scripts/bench.sh).
cmake --preset release "${cf_args[@]}" -DBIOQUAD_BUILD_PYTHON=OFF -DBIOQUAD_PYTHON_TESTS_INSTALLED=ON \
  -DBIOQUAD_BUILD_BENCHMARKS=OFF
cmake --build --preset release
phase "release build"
bash scripts/install_python.sh --wheel
phase "python wheel"
status=0
ctest --preset release "$@" || status=$?
phase "release ctest"
# pytest's own summary line (ctest keeps the output of a passing test only in its log).
log=build/release/Testing/Temporary/LastTest.log
if [ -f "$log" ]; then
  grep -E '^[0-9]+ (passed|failed)|^(FAILED|ERROR) |[0-9]+ (passed|failed).* in [0-9.]+s' "$log" | sed 's/^/pytest: /' || true
fi
[ "$status" -eq 0 ] || exit "$status"

cmake --preset asan
cmake --build --preset asan
phase "asan build"
ctest --preset asan "$@" | tee build/asan/ctest-output.txt
phase "asan ctest"
trap - EXIT
report
# The run's closing line stays the suite's, after the phase table: "N passed, N failed" of the asan run.
sed -nE 's/^[0-9]+% tests passed, ([0-9]+) tests failed out of ([0-9]+)$/\2 \1/p' build/asan/ctest-output.txt |
  tail -1 | { read -r total failed && echo "asan: $((total - failed)) passed, $failed failed"; } || true
