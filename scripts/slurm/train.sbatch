#!/bin/bash
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=16
# One rank per task: RANK is the task's SLURM_PROCID, WORLD_SIZE the job's SLURM_NTASKS;
# rank 0 runs on the first of the job's nodes and serves the TCPStore there.
MASTER_ADDR=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)
export MASTER_ADDR MASTER_PORT=${MASTER_PORT:-29500} WORLD_SIZE=$SLURM_NTASKS
srun bash -c 'RANK=$SLURM_PROCID exec "${STOWSIM:-build/apps/stowsim}" train --method vulcanvoxel \
    --data "${STOWSIM_DATA:-/shared/data/train}" --out "${STOWSIM_RUN:-/shared/runs/vv}" \
    --epochs "${STOWSIM_EPOCHS:-10}" --batch "${STOWSIM_BATCH:-64}" \
    --val-fraction "${STOWSIM_VAL_FRACTION:-0.1}" --threads "$SLURM_CPUS_PER_TASK" --quiet'
