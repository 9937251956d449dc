#!/usr/bin/env bash
# Merge the shards written by examples/slurm-ensemble.sh into one result, equal to what a single
# machine would have written. Submit it after the array:
#   jid=$(sbatch --parsable examples/slurm-ensemble.sh)
#   sbatch --dependency=afterok:$jid examples/slurm-merge.sh
#
#SBATCH --job-name=gearwear-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=gearwear-merge-%j.log
set -euo pipefail

GEARWEAR=${GEARWEAR:-gearwear}
RUN_DIR=${RUN_DIR:-$PWD/gearwear-run}

# merge checks that every shard 0..N-1 is there exactly once, finished, and of the same run.
"$GEARWEAR" merge "$RUN_DIR"/shard-* --out "$RUN_DIR/merged" --force
echo "merged result in $RUN_DIR/merged (trajectories.csv, summary.json, plots)"
