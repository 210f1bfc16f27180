#!/bin/bash
# Training under Slurm: one process with the task's CPUs as libtorch threads.
# A job that ends (its time limit, a preemption, a node failure) is resumed
# from its last checkpoint by the next submission, or by Slurm itself with
# --requeue; the run goes on exactly where it stopped (docs/learning.md).
# A second job on the same directory is refused while the first holds it.
#
#   sbatch examples/slurm/train.sbatch
#   CONFIG=configs/train/deepmnavigate.yaml OUT=out/mine sbatch --time=24:00:00 examples/slurm/train.sbatch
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
# mnav train stops at once and keeps its last checkpoint.
srun "$MNAV" train "$CONFIG" --out "$OUT" --resume --threads "${SLURM_CPUS_PER_TASK:-1}"
