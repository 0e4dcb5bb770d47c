#!/usr/bin/env bash
# A campaign as a Slurm job array (docs/campaign.md, "Beyond one machine"): each array task flies one shard.
#
#   sbatch --array=1-8 --cpus-per-task=4 scripts/campaign_slurm.sh CAMPAIGN.toml OUTDIR
#   ... when all tasks are done:
#   bioquad_campaign merge --out runs.csv OUTDIR/shard*.csv
#
# Task K of N (SLURM_ARRAY_TASK_ID = K with --array=1-N) writes OUTDIR/shardK.csv with
# --shard K/N; --resume makes a requeued or restarted task finish its shard instead of failing.
# N is SLURM_ARRAY_TASK_COUNT, the number of tasks of this array: to fly again only some shards of an
# earlier array (sbatch --array=3,7 ...), set SHARDS to that array's N (SHARDS=8 sbatch --export=ALL ...).
# BIOQUAD_CAMPAIGN names the executable (default: bioquad_campaign on PATH).
#SBATCH --job-name=bioquad-campaign
#SBATCH --output=bioquad-campaign-%A_%a.log
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: sbatch --array=1-N $0 CAMPAIGN.toml OUTDIR" >&2
  exit 2
fi
: "${SLURM_ARRAY_TASK_ID:?not a Slurm array task (sbatch --array=1-N)}"
: "${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task (sbatch --array=1-N)}"
shards=${SHARDS:-$SLURM_ARRAY_TASK_COUNT}
if ! [[ $SLURM_ARRAY_TASK_ID =~ ^[0-9]+$ && $shards =~ ^[0-9]+$ ]] || [ "$SLURM_ARRAY_TASK_ID" -lt 1 ] ||
  [ "$SLURM_ARRAY_TASK_ID" -gt "$shards" ]; then
  echo "campaign_slurm.sh: error: array task $SLURM_ARRAY_TASK_ID is not a shard of $shards: the array must be" \
    "--array=1-N, or SHARDS=N name the shards of a partial array (--array=3,7)" >&2
  exit 2
fi
mkdir -p "$2"
exec "${BIOQUAD_CAMPAIGN:-bioquad_campaign}" "$1" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$SLURM_ARRAY_TASK_ID/$shards" --out "$2/shard$SLURM_ARRAY_TASK_ID.csv" --resume --quiet
