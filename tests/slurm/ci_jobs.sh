#!/usr/bin/env bash
# CI's Slurm step (docs/distributed.md): a one-node cluster from Debian's
# packages (cluster.sh), then both example batch scripts submitted with
# sbatch --wait: examples/slurm/bench.sbatch on two tasks, whose tables and
# files must be those of one process (less wall time), and
# examples/slurm/train.sbatch on the smoke recipe, which must leave its
# weights and log. The daemons are stopped at the end, whatever happened.
# usage: tests/slurm/ci_jobs.sh BUILD_DIR     (from the repository root)
set -euo pipefail
BUILD=$(cd "$1" && pwd)
MNAV=$BUILD/bin/mnav
dir=$(mktemp -d /tmp/mnav-slurm.XXXXXX)
eval "$(tests/slurm/cluster.sh start "$dir" || echo exit 1)"
trap 'tests/slurm/cluster.sh stop "$dir"; rm -rf "$dir"' EXIT
fail() { echo "ci_jobs: FAIL: $*"; for f in "$dir"/*.out; do [ -f "$f" ] && tail -20 "$f"; done; exit 1; }

POLICIES=orca,nh-orca FAMILIES=circle,room AGENTS=6,10 SEEDS=2
# The job inherits this environment (sbatch's --export splits at commas).
MNAV=$MNAV OUT=$dir/bench POLICIES=$POLICIES FAMILIES=$FAMILIES AGENTS=$AGENTS SEEDS=$SEEDS \
  timeout 900 sbatch --wait --quiet --ntasks 2 --chdir "$PWD" --output "$dir/bench.out" examples/slurm/bench.sbatch \
  || fail "bench.sbatch: exit $?"
"$MNAV" bench --policies $POLICIES --families $FAMILIES --agents $AGENTS --seeds $SEEDS --threads 1 --no-progress \
  --out "$dir/one" >/dev/null
cmp -s "$dir/one/tables.md" "$dir/bench/tables.md" || fail "bench.sbatch: tables.md differs from one process's"
python3 - "$dir/one/episodes.csv" "$dir/bench/episodes.csv" <<'PY' || fail "bench.sbatch: episodes.csv differs from one process's"
import csv, sys
rows = lambda p: [{k: v for k, v in r.items() if k not in ("wall_s", "ms_per_step")} for r in csv.DictReader(open(p))]
assert rows(sys.argv[1]) == rows(sys.argv[2])
PY
echo "ci_jobs: bench.sbatch on 2 tasks: the same tables and episodes as one process"

# srun starts the ranks itself (PMIx): one table, the same as one process's.
timeout 600 srun --ntasks 2 "$MNAV" bench --policies $POLICIES --families $FAMILIES --agents $AGENTS --seeds $SEEDS \
  --threads 1 --no-progress --out "$dir/srun" >"$dir/srun.txt" 2>"$dir/srun.out" || fail "srun -n 2 mnav bench: exit $?"
cmp -s "$dir/one/tables.md" "$dir/srun.txt" || fail "srun -n 2 mnav bench printed other tables (or two)"
cmp -s "$dir/one/tables.md" "$dir/srun/tables.md" || fail "srun -n 2 mnav bench: tables.md differs"
echo "ci_jobs: srun -n 2 mnav bench: the same tables as one process"

MNAV=$MNAV CONFIG=configs/train/smoke.yaml OUT=$dir/train \
  timeout 900 sbatch --wait --quiet --cpus-per-task 1 --chdir "$PWD" --output "$dir/train.out" examples/slurm/train.sbatch \
  || fail "train.sbatch: exit $?"
[ -s "$dir/train/model.pt" ] && [ -s "$dir/train/log.csv" ] || fail "train.sbatch left no model.pt or log.csv"
echo "ci_jobs: train.sbatch: the smoke recipe trained to its end"
