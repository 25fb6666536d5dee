#!/bin/bash
# One vcz stress campaign as a Slurm job array: task K of N runs `--shard K/N`, then one job
# merges the shards (`tests/cluster.rs` runs this script per task and checks the merge).
#
#   jid=$(sbatch --parsable deploy/slurm.sbatch)
#   sbatch --dependency=afterany:$jid --wrap 'vcz merge out/campaign/shard-* --out out/campaign/merged'
#
# afterany, not afterok: a shard with a failing episode exits 1 (that is a result, not a
# crash), and `vcz merge` refuses a set that misses episodes.
#SBATCH --job-name=vcz-stress
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --output=vcz-stress-%a.log
set -euo pipefail
WORLD=${WORLD:-worlds/gusts.toml}
RUNS=${RUNS:-200}
SEED=${SEED:-1}
OUT=${OUT:-out/campaign}
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array (sbatch deploy/slurm.sbatch)}
K=${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch deploy/slurm.sbatch)}
exec vcz stress "$WORLD" --runs "$RUNS" --seed "$SEED" --shard "$K/$N" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet --out "$OUT/shard-$K"
