#!/usr/bin/env bash
# SIGKILL a training run after its first checkpoint, resume it, and require
# the final weights to equal those of an uninterrupted run.
# usage: kill_resume.sh MNAV CONFIG
set -eu
MNAV=$1 CFG=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$MNAV" train "$CFG" --out "$T/full" --quiet --threads 1
"$MNAV" train "$CFG" --out "$T/killed" --quiet --threads 1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$T/killed/checkpoints/latest" ] && break
  sleep 0.1
done
kill -9 $pid 2>/dev/null || true  # it may have exited already (checked below: no model.pt)
wait $pid 2>/dev/null || true  # wait reports the kill's status 137, which is the point
if [ -f "$T/killed/model.pt" ]; then echo "the run finished before it could be killed; the test proves nothing"; exit 1; fi
[ -f "$T/killed/checkpoints/latest" ] || { echo "no checkpoint written"; exit 1; }
echo "killed after $(cat "$T/killed/checkpoints/latest")"
"$MNAV" train "$CFG" --out "$T/killed" --resume --quiet --threads 1
a=$(grep model_fnv1a64 "$T/full/model.json")
b=$(grep model_fnv1a64 "$T/killed/model.json")
[ "$a" = "$b" ] || { echo "resumed weights differ: $a vs $b"; exit 1; }
rows=$(wc -l <"$T/killed/log.csv")
[ "$rows" -eq "$(wc -l <"$T/full/log.csv")" ] || { echo "log.csv has $rows lines"; exit 1; }
echo "1 passed, 0 failed"
