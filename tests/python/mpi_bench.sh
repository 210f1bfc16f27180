#!/usr/bin/env bash
# mnav.bench(comm=...) under mpirun -np 2 (examples/python/mpi_bench.py):
# the rows are those of one process, in the same order, less wall_s.
# usage: mpi_bench.sh PYTHON SOURCE_DIR   (PYTHONPATH: the package)
set -eu
PY=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
"$PY" "$SRC/examples/python/mpi_bench.py" --seeds 3 --out one.csv >one.txt
mpirun --allow-run-as-root --oversubscribe --bind-to none -x PYTHONPATH -np 2 \
  "$PY" "$SRC/examples/python/mpi_bench.py" --seeds 3 --out two.csv >two.txt
grep -q "on 2 rank(s)" two.txt || { echo "FAIL: not run on 2 ranks: $(cat two.txt)"; exit 1; }
[ "$(grep -v 'rank(s)' one.txt)" = "$(grep -v 'rank(s)' two.txt)" ] || { echo "FAIL: the summaries differ"; exit 1; }
"$PY" - <<'PY'
import csv
rows = lambda p: [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(open(p))]
a, b = rows("one.csv"), rows("two.csv")
assert a == b and len(a) == 12, (len(a), len(b))
PY
echo "mpi bench from Python: the same rows"
