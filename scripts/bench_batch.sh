#!/usr/bin/env bash
# The batched engine's benchmark (bench/batch_bench.py): bioquad's scalar campaign, the batched engine,
# the robustness slice on both engines, the Gymnasium vector env at 1024 drones and crazyflow 0.4's vector
# env and batched Sim, side by side in one run, medians; with valgrind, instructions per drone-step by
# part. Writes docs/benchmarks.md's "Batched engine" section and docs/batch_bench.json. Not in CI: a few
# minutes on the 2-core machine.
#
#   scripts/bench_batch.sh            the figures of the docs
#   QUICK=1 scripts/bench_batch.sh    a fast pass (checks the script; prints, writes nothing to docs/)
#
# Environment: BUILD_DIR (default build/lanes: the release preset with -DBIOQUAD_LANE_AVX2=ON, configured
# when missing, as docs/benchmarks.md's figures are measured); CRAZYFLOW_VENV (default build/crazyflow-venv:
# created with `pip install crazyflow==0.4.0` when missing; set it to an empty string to skip crazyflow).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BUILD_DIR=${BUILD_DIR:-build/lanes}
CRAZYFLOW_VENV=${CRAZYFLOW_VENV-build/crazyflow-venv}
if [ ! -f "$BUILD_DIR/build.ninja" ]; then cmake --preset release -B "$BUILD_DIR" -DBIOQUAD_LANE_AVX2=ON >/dev/null; fi
cmake --build "$BUILD_DIR" -j2 --target bioquad_campaign bioquad_batch_bench _core >/dev/null
python=python3
if [ -x .venv/bin/python ]; then python=.venv/bin/python; fi
cf_args=()
if [ -n "$CRAZYFLOW_VENV" ]; then
  if [ ! -x "$CRAZYFLOW_VENV/bin/python" ]; then
    python3 -m venv "$CRAZYFLOW_VENV"
    "$CRAZYFLOW_VENV/bin/pip" install -q crazyflow==0.4.0
  fi
  cf_args=(--crazyflow-python "$CRAZYFLOW_VENV/bin/python")
fi
if [ "${QUICK:-0}" = 1 ]; then
  exec nice -n 10 "$python" bench/batch_bench.py --build "$BUILD_DIR" "${cf_args[@]}" --flights 16 --duration 1 \
    --robustness examples/campaigns/robustness.toml --reps 1 --env-steps 20 --commit "$(git rev-parse --short HEAD)"
fi
exec nice -n 10 "$python" bench/batch_bench.py --build "$BUILD_DIR" "${cf_args[@]}" --flights 200 --duration 10 \
  --robustness examples/campaigns/robustness.toml --reps 5 --env-steps 200 --callgrind --doc docs/benchmarks.md \
  --json docs/batch_bench.json --commit "$(git rev-parse --short HEAD)"
