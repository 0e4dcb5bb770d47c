#!/usr/bin/env bash
# The robustness campaign of docs/campaign.md in one command: flies examples/campaigns/robustness.toml (every
# controller pair, 1000 flights each), renders its table and figures (scripts/campaign_report.py) and writes
# them into docs/campaign.md (between the campaign markers) and docs/figures/campaign_*.png.
#
#   scripts/campaign.sh                 the whole campaign (its run time is in docs/campaign.md)
#   SHARD=1/50 scripts/campaign.sh      a slice: rows, figures and table in OUT_DIR only (checks the script,
#                                       estimates the run time)
#   LIMITS_ONLY=1 scripts/campaign.sh   only the both-ways block of docs/campaign.md ("Both sets of limits"):
#                                       the pairs whose own limits differ from the common set, the campaign's
#                                       flights at their own and at the common limits, and px4 at PX4's own
#                                       loop rates (scripts/campaign_doc.py limits), spliced into docs/campaign.md
#                                       (LIMITS_SHARD, default 1/1, flies a part of the flights; the block says
#                                       which)
#   LOSSES_ONLY=1 LOSSES_SHARD=1/50 scripts/campaign.sh
#                                       only the losses block ("Which limit binds in the flights that fail"):
#                                       that shard of the campaign into OUT_DIR/losses.csv, spliced into
#                                       docs/campaign.md (the block says which shard)
#
# The whole campaign also writes both blocks, after the table, the losses from its own rows (the limits
# block's rows files in OUT_DIR/limits are flown afresh each time: a few minutes).
#
# Environment: BUILD_DIR (default build/release), THREADS (default: the machine's cores), OUT_DIR (rows
# file and scratch, default BUILD_DIR/campaign), SHARD (default 1/1), RESUME=1 (finish an interrupted run's
# rows file instead of starting again), FRESH=1 (delete an earlier run's rows file and start again). An
# earlier rows file with neither is refused (exit 2): it may be an interrupted run of many minutes.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BUILD_DIR=${BUILD_DIR:-build/release}
THREADS=${THREADS:-$(nproc)}
OUT_DIR=${OUT_DIR:-$BUILD_DIR/campaign}
SHARD=${SHARD:-1/1}
rows=$OUT_DIR/robustness.csv
python=python3
if [ -x .venv/bin/python ]; then python=.venv/bin/python; fi
fly_limits() {  # the both-ways block; $1: the shard of the flights
  "$python" scripts/campaign_doc.py limits --campaign "$BUILD_DIR/apps/bioquad_campaign" \
    --spec examples/campaigns/robustness.toml --out-dir "$OUT_DIR/limits" --threads "$THREADS" --shard "$1" \
    --doc docs/campaign.md --commit "$(git rev-parse --short HEAD)"
}
losses() {  # the losses block from rows file $1 of shard $2
  "$python" scripts/campaign_doc.py losses --rows "$1" --spec examples/campaigns/robustness.toml --shard "$2" \
    --doc docs/campaign.md --commit "$(git rev-parse --short HEAD)"
}
if [ "${LOSSES_ONLY:-0}" = 1 ]; then
  if [ ! -f "$BUILD_DIR/build.ninja" ]; then cmake --preset release >/dev/null; fi
  cmake --build "$BUILD_DIR" --target bioquad_campaign >/dev/null
  mkdir -p "$OUT_DIR"
  rm -f "$OUT_DIR/losses.csv"
  "$BUILD_DIR/apps/bioquad_campaign" examples/campaigns/robustness.toml --threads "$THREADS" \
    --shard "${LOSSES_SHARD:-1/1}" --out "$OUT_DIR/losses.csv" --quiet
  losses "$OUT_DIR/losses.csv" "${LOSSES_SHARD:-1/1}"
  exit 0
fi
if [ "${LIMITS_ONLY:-0}" = 1 ]; then
  if [ ! -f "$BUILD_DIR/build.ninja" ]; then cmake --preset release >/dev/null; fi
  cmake --build "$BUILD_DIR" --target bioquad_campaign >/dev/null
  mkdir -p "$OUT_DIR"
  fly_limits "${LIMITS_SHARD:-1/1}"
  exit 0
fi
if [ -e "$rows" ] && [ "${RESUME:-0}" != 1 ] && [ "${FRESH:-0}" != 1 ]; then
  echo "campaign.sh: error: $rows exists (an earlier run): RESUME=1 finishes it, FRESH=1 deletes it and starts again" >&2
  exit 2
fi
if [ ! -f "$BUILD_DIR/build.ninja" ]; then cmake --preset release >/dev/null; fi
cmake --build "$BUILD_DIR" --target bioquad_campaign >/dev/null
mkdir -p "$OUT_DIR"
resume=()
if [ "${RESUME:-0}" = 1 ]; then resume=(--resume); else rm -f "$rows"; fi
"$python" scripts/campaign_doc.py run --campaign "$BUILD_DIR/apps/bioquad_campaign" --spec examples/campaigns/robustness.toml \
  --threads "$THREADS" --shard "$SHARD" --rows "$rows" --stats "$OUT_DIR/stats.json" "${resume[@]}"
if [ "$SHARD" != 1/1 ]; then  # a slice: its figures and table stay in OUT_DIR
  "$python" scripts/campaign_report.py "$rows" --out "$OUT_DIR/figures" --prefix campaign_ --param vehicle.mass_kg \
    --param motor.time_constant_s --param noise.rate_radps --markdown -
  exit 0
fi
"$python" scripts/campaign_report.py "$rows" --out docs/figures --prefix campaign_ --param vehicle.mass_kg \
  --param motor.time_constant_s --param noise.rate_radps --markdown "$OUT_DIR/table.md"
"$python" scripts/campaign_doc.py splice --doc docs/campaign.md --table "$OUT_DIR/table.md" --stats "$OUT_DIR/stats.json" \
  --commit "$(git rev-parse --short HEAD)"
losses "$rows" 1/1
fly_limits 1/1
