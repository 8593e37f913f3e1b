#!/bin/bash
#SBATCH --array=0-15
#SBATCH --cpus-per-task=2
# Shard i of N: i is the array index, N the array's size (--array=0-15 for 16 shards).
"${STOWSIM:-build/apps/stowsim}" generate --config "${STOWSIM_CONFIG:-scenes/default.yaml}" \
    --episodes "${STOWSIM_EPISODES:-16000}" --seed "${STOWSIM_SEED:-0}" \
    --out "${STOWSIM_OUT:-/shared/data/train}" \
    --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --threads "$SLURM_CPUS_PER_TASK" --quiet
