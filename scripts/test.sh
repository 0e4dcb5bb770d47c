#!/usr/bin/env bash
# Build bioquad (release preset) and run the full test suite, then build and run it again under
# AddressSanitizer and UndefinedBehaviorSanitizer (asan preset). The asan run skips (CMakePresets.json)
# fuzz_scenario, which is built with both sanitizers already, and firmware_build, firmware_qemu_run,
# firmware_compare and firmware_cost, which cross-compile the ARM image and run it under QEMU: no host
# code of theirs to sanitize (firmware_record, their host side, does run). Extra arguments go to both
# ctest runs. Exits with the first failing status.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/setup.sh
cmake --preset release
cmake --build --preset release
ctest --preset release "$@"

cmake --preset asan
cmake --build --preset asan
exec ctest --preset asan "$@"
