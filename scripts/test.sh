#!/usr/bin/env bash
# Build bioquad (release preset) and run the full test suite.
# Extra arguments are passed to ctest. Exits with ctest's status.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/setup.sh
cmake --preset release
cmake --build --preset release
exec ctest --preset release "$@"
