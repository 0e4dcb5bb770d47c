#!/usr/bin/env bash
# Campaign throughput (drone-steps per second with --threads 2) and peak memory for 100 and 10,000 flights,
# written into docs/campaign.md ("Throughput and memory", between the campaign-bench markers) and
# docs/campaign_bench.json; with where the time goes (perf, when installed) and the instructions per
# drone-step by part (callgrind, when valgrind is installed). About 4 minutes on
# the 2-core machine. bench/campaign_bench.py documents what is measured.
#
#   scripts/campaign_bench.sh            the figures of the docs
#   QUICK=1 scripts/campaign_bench.sh    a fast pass (checks the script; writes to BUILD_DIR, not docs/)
#
# Environment: BUILD_DIR (default build/release).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BUILD_DIR=${BUILD_DIR:-build/release}
if [ ! -f "$BUILD_DIR/build.ninja" ]; then cmake --preset release >/dev/null; fi
cmake --build "$BUILD_DIR" --target bioquad_campaign >/dev/null
python=python3
if [ -x .venv/bin/python ]; then python=.venv/bin/python; fi
if [ "${QUICK:-0}" = 1 ]; then
  exec "$python" bench/campaign_bench.py --campaign "$BUILD_DIR/apps/bioquad_campaign" \
    --robustness examples/campaigns/robustness.toml --shard 1/1000 --flights 20 --duration 1 --reps 1 \
    --json "$BUILD_DIR/campaign_bench.json" --commit "$(git rev-parse --short HEAD)"
fi
exec "$python" bench/campaign_bench.py --campaign "$BUILD_DIR/apps/bioquad_campaign" \
  --robustness examples/campaigns/robustness.toml --shard 1/500 --flights 200 --duration 10 --reps 3 --perf --callgrind \
  --json docs/campaign_bench.json --doc docs/campaign.md --commit "$(git rev-parse --short HEAD)"
