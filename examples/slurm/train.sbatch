#!/bin/bash
# Training under Slurm: one rank per task, data-parallel over the tasks
# (each simulates its share of the recipe's environments; the ranks share
# every update), with the task's CPUs as libtorch threads. The recipe's
# `envs` caps the useful number of tasks (docs/distributed.md).
# A job that ends (its time limit, a preemption, a node failure) is resumed
# from its last checkpoint by the next submission, or by Slurm itself with
# --requeue; the run goes on exactly where it stopped (docs/learning.md).
# A second job on the same directory is refused while the first holds it.
#
#   sbatch examples/slurm/train.sbatch
#   CONFIG=configs/train/deepmnavigate.yaml OUT=out/mine sbatch --ntasks 4 --time=24:00:00 examples/slurm/train.sbatch
#
#SBATCH --job-name=mnav-train
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --signal=TERM@120
#SBATCH --output=mnav-train-%j.out
set -euo pipefail
MNAV=${MNAV:-build/bin/mnav}
CONFIG=${CONFIG:-configs/train/local-drl.yaml}
OUT=${OUT:-out/slurm-train}
# --signal=TERM@120: Slurm sends SIGTERM two minutes before the time limit;
# mnav train stops at once and keeps its last checkpoint. srun starts the
# ranks itself (PMIx); `mpirun` inside the allocation works as well.
srun "$MNAV" train "$CONFIG" --out "$OUT" --resume --threads "${SLURM_CPUS_PER_TASK:-1}"
