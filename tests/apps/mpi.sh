#!/usr/bin/env bash
# mpirun -np N mnav bench / compare (docs/distributed.md): the outputs are
# those of one process, byte for byte, less the wall-clock fields (the
# wall_s and ms_per_step columns, metrics.json's wall_seconds and
# ms_per_step, and time_per_step.png, which plots wall time), at 2 and 3
# ranks and any --threads; a rank that meets bad input stops the job with
# one line naming it and leaves no output; a rank killed mid-run stops the
# job with no output left under its final name.
# usage: mpi.sh MNAV
set -u
MNAV=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
MPIRUN=(mpirun --allow-run-as-root --oversubscribe --bind-to none)

# The same files with the same bytes, less the wall-clock fields.
same_outputs() {
  python3 - "$1" "$2" <<'PY'
import csv, io, json, os, sys
a, b = sys.argv[1], sys.argv[2]
WALL = {"wall_s", "ms_per_step", "wall_seconds"}
def files(root):
    out = set()
    for d, _, fs in os.walk(root):
        out |= {os.path.relpath(os.path.join(d, f), root) for f in fs}
    return out
fa, fb = files(a), files(b)
assert fa == fb, f"different files: {sorted(fa ^ fb)[:5]}"
for f in sorted(fa):
    x, y = open(os.path.join(a, f), "rb").read(), open(os.path.join(b, f), "rb").read()
    if f.endswith("time_per_step.png"):
        continue  # a plot of wall time
    if f.endswith(".csv") and b"wall_s" in x[:400] or f.endswith("summary.csv"):
        def strip(t):
            r = list(csv.reader(io.StringIO(t.decode())))
            keep = [i for i, h in enumerate(r[0]) if h not in WALL]
            return [[row[i] for i in keep] for row in r]
        assert strip(x) == strip(y), f
    elif f.endswith("metrics.json"):
        def strip(t):
            j = json.loads(t)
            for k in WALL:
                j.pop(k, None)
            return j
        assert strip(x) == strip(y), f
        # and byte for byte once the wall lines are gone
        dropw = lambda t: b"".join(l for l in t.splitlines(True) if b'"wall_seconds"' not in l and b'"ms_per_step"' not in l)
        assert dropw(x).rstrip(b",\n") == dropw(y).rstrip(b",\n"), f
    else:
        assert x == y, f
print(len(fa), "files")
PY
}

ARGS=(bench --policies orca,nh-orca,straight --families circle,room --agents 5,8 --seeds 3 --no-progress)
"$MNAV" "${ARGS[@]}" --threads 1 --out one >one.txt 2>one.err || bad "one process: $(cat one.err)"
for np in 2 3; do
  for th in 1 2; do
    "${MPIRUN[@]}" -np $np "$MNAV" "${ARGS[@]}" --threads $th --out np$np-t$th >np.txt 2>np.err \
      || bad "bench -np $np --threads $th: exit $? ($(tail -3 np.err))"
    cmp -s one.txt np.txt || bad "bench -np $np --threads $th: the printed tables differ"
    same_outputs one np$np-t$th >/dev/null 2>cmp.err || bad "bench -np $np --threads $th: $(tail -1 cmp.err)"
  done
done

# compare: every policy's metrics.json, trajectories.csv/.png/.svg and replay.html.
CARGS=(compare --policies orca,nh-orca,straight --seeds 3)
"$MNAV" "${CARGS[@]}" --out c1 >c1.txt 2>c1.err || bad "compare, one process: $(cat c1.err)"
"${MPIRUN[@]}" -np 3 "$MNAV" "${CARGS[@]}" --out c3 >c3.txt 2>c3.err || bad "compare -np 3: $(tail -3 c3.err)"
[ "$(sed 's/c3/DIR/' c3.txt)" = "$(sed 's/c1/DIR/' c1.txt)" ] || bad "compare -np 3: the printed table differs"
same_outputs c1 c3 >/dev/null 2>cmp.err || bad "compare -np 3: $(tail -1 cmp.err)"

# A rank given bad input: one line naming the rank and the file, exit 2, no output.
"$MNAV" scenario room --agents 4 >good.yaml
printf 'agents: [\n' >bad.yaml
"${MPIRUN[@]}" -np 2 sh -c 'if [ "$OMPI_COMM_WORLD_RANK" = 1 ]; then f=bad.yaml; else f=good.yaml; fi
  exec "$0" bench --scenarios $f --policies orca --seeds 4 --no-progress --out badrun' "$MNAV" >/dev/null 2>bad.err
rc=$?
[ $rc -ne 0 ] || bad "a rank with a bad scenario: exit 0"
[ "$(grep -c '^mnav: error:' bad.err)" = 1 ] || bad "a rank with a bad scenario: want one error line: $(cat bad.err)"
grep -q '^mnav: error: rank 1 of 2: bad.yaml: YAML syntax error' bad.err || bad "the error line: $(grep mnav: bad.err)"
[ ! -e badrun ] || bad "a rank with a bad scenario: the output directory was made"

# A rank killed while the episodes run: the job stops, non-zero, nothing under a final name.
"${MPIRUN[@]}" -np 2 "$MNAV" bench --policies nh-orca --families circle --agents 20 --seeds 80 --threads 1 \
  --no-progress --out killed >/dev/null 2>kill.err &
job=$!
victim=""
for _ in $(seq 1 200); do
  victim=$(pgrep -f "mnav bench --policies nh-orca --families circle --agents 20" | while read -r p; do
    tr '\0' '\n' </proc/$p/environ 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=1 && echo $p; done | head -1)
  [ -n "$victim" ] && break
  sleep 0.05
done
if [ -z "$victim" ]; then
  bad "the rank to kill never started"
else
  sleep 0.5
  kill -9 "$victim"
fi
wait $job
rc=$?
[ $rc -ne 0 ] || bad "a killed rank: the job exited 0"
grep -qi "rank 1" kill.err || bad "a killed rank: the launcher's message does not name rank 1: $(head -5 kill.err)"
for f in episodes.csv summary.csv tables.md index.html; do
  [ ! -e killed/$f ] || bad "a killed rank: killed/$f was written"
done

# Rank 0 failing to write after the other ranks have sent their results
# (a directory in the way of episodes.csv): one line, exit 2, no hang.
mkdir -p blocked/episodes.csv
timeout 120 "${MPIRUN[@]}" -np 2 "$MNAV" bench --policies orca --families circle --agents 4 --seeds 4 --no-progress \
  --out blocked >/dev/null 2>blocked.err
rc=$?
[ $rc -ne 124 ] || bad "rank 0 failing at the end: the job hung"
[ $rc -ne 0 ] || bad "rank 0 failing at the end: exit 0"
grep -q "^mnav: error: rank 0 of 2: blocked/episodes.csv: a directory of this name is in the way" blocked.err \
  || bad "rank 0 failing at the end: $(grep mnav: blocked.err)"
[ -z "$(ls blocked | grep -v '^episodes.csv$')" ] || bad "rank 0 failing at the end left: $(ls blocked)"

# Commands that do not split over ranks refuse to run as several.
"${MPIRUN[@]}" -np 2 "$MNAV" run good.yaml --policy orca --out runout >/dev/null 2>run.err && bad "run under -np 2: exit 0"
grep -q "mnav run runs as one process" run.err || bad "run under -np 2: $(head -2 run.err)"
[ ! -e runout ] || bad "run under -np 2 wrote its output"

# Built without MPI and started as several processes: refused, one line.
if [ -n "${MNAV_NO_MPI:-}" ]; then
  "${MPIRUN[@]}" -np 2 "$MNAV_NO_MPI" bench --policies straight --families circle --agents 4 --seeds 1 \
    >/dev/null 2>nompi.err && bad "an mnav without MPI under mpirun -np 2: exit 0"
  grep -q "built without MPI" nompi.err || bad "an mnav without MPI: $(head -2 nompi.err)"
fi

[ $fails -eq 0 ] && echo "mpi: all checks passed" || { echo "$fails failed"; exit 1; }
