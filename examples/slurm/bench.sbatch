#!/bin/bash
# A benchmark table over a Slurm allocation: the episodes are split over the
# MPI ranks (one per task) and rank 0 writes the outputs, the same files as
# one process would (docs/distributed.md).
#
#   sbatch examples/slurm/bench.sbatch                 # the defaults below
#   MNAV=/path/to/mnav OUT=results/run1 sbatch --ntasks 64 examples/slurm/bench.sbatch
#   POLICIES=orca,nh-orca FAMILIES=circle AGENTS=10,20 SEEDS=2 sbatch examples/slurm/bench.sbatch
#
#SBATCH --job-name=mnav-bench
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=mnav-bench-%j.out
set -euo pipefail
MNAV=${MNAV:-build/bin/mnav}
OUT=${OUT:-out/slurm-bench-$SLURM_JOB_ID}
POLICIES=${POLICIES:-orca,nh-orca,local-drl,deepmnavigate}
FAMILIES=${FAMILIES:-circle,corridor,room}
SEEDS=${SEEDS:-5}
AGENTS=${AGENTS:-}   # empty: the paper's counts of each family
# Open MPI's mpirun reads the allocation from Slurm and starts one rank per
# task; --threads is each rank's episodes at a time (its CPUs).
# --allow-run-as-root only matters where jobs run as root (a CI machine).
exec mpirun --allow-run-as-root --bind-to none "$MNAV" bench --policies "$POLICIES" --families "$FAMILIES" \
  ${AGENTS:+--agents "$AGENTS"} --seeds "$SEEDS" --threads "${SLURM_CPUS_PER_TASK:-1}" --no-progress --out "$OUT"
