#!/usr/bin/env bash
# mpirun -np N mnav train (docs/distributed.md): data-parallel PPO on the
# smoke recipe. Every rank ends with the same weights (the trainer checks
# their SHA-256 and says so); a run is bit-identical to itself at a fixed N;
# 2 and 3 ranks give the weights of one process up to the order of the
# floating-point sums (relative difference below 1e-5 after the whole run,
# read with Debian's torch); a job whose rank is killed resumes from its last
# checkpoint to the same weights as an uninterrupted run; a rank that meets
# bad input ends the job with one line naming it.
# usage: mpi_train.sh MNAV SOURCE_DIR
set -u
MNAV=$1
SRC=$2
CFG=$SRC/configs/train/smoke.yaml
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
MPIRUN=(mpirun --allow-run-as-root --oversubscribe --bind-to none)

"$MNAV" train "$CFG" --out one --quiet || bad "one process: exit $?"
"${MPIRUN[@]}" -np 2 "$MNAV" train "$CFG" --out two >two.txt 2>two.err || bad "-np 2: exit $? ($(tail -2 two.err))"
grep -q "^all 2 ranks hold the same weights (sha256 [0-9a-f]\{64\})$" two.txt || bad "-np 2: no weights check line"
"${MPIRUN[@]}" -np 2 "$MNAV" train "$CFG" --out two-again --quiet 2>/dev/null || bad "-np 2 again: exit $?"
cmp -s two/model.pt two-again/model.pt || bad "-np 2 twice: the weights differ"
cmp -s two/log.csv two-again/log.csv && bad "-np 2 twice: log.csv identical including its wall times (suspicious)"
diff <(cut -d, -f1-3,5-12 two/log.csv) <(cut -d, -f1-3,5-12 two-again/log.csv) >/dev/null \
  || bad "-np 2 twice: the logged losses differ"
"${MPIRUN[@]}" -np 3 "$MNAV" train "$CFG" --out three --quiet 2>/dev/null || bad "-np 3: exit $?"
"${PYTHON:-/usr/bin/python3}" - one two three <<'PY' || bad "the weights of 1, 2 and 3 ranks are not the same computation"
import sys
import torch
ref = torch.jit.load(sys.argv[1] + "/model.pt").state_dict()
for d in sys.argv[2:]:
    w = torch.jit.load(d + "/model.pt").state_dict()
    assert set(w) == set(ref)
    worst = max(float((ref[k] - w[k]).norm() / (ref[k].norm() + 1e-12)) for k in ref)
    assert worst < 1e-5, (d, worst)
PY
# The first iteration is one process's, to the log's precision.
for d in two three; do
  [ "$(sed -n 2p one/log.csv | cut -d, -f1-3,5-12)" = "$(sed -n 2p $d/log.csv | cut -d, -f1-3,5-12)" ] \
    || bad "$d: the first iteration's logged losses differ from one process's"
done
# Rank 0 alone writes: one log, one set of checkpoints.
[ "$(ls two/checkpoints | grep -c '^ckpt-')" -ge 1 ] || bad "-np 2: no checkpoint"
[ "$(wc -l <two/log.csv)" = "$(wc -l <one/log.csv)" ] || bad "-np 2: log.csv rows differ from one process's"

# A rank killed after a checkpoint; the job stops, then resumes to the same weights.
"${MPIRUN[@]}" -np 2 "$MNAV" train "$CFG" --out killed --quiet >/dev/null 2>kill.err &
job=$!
for _ in $(seq 1 400); do
  [ -e killed/checkpoints/ckpt-0000004 ] && break
  sleep 0.05
done
victim=$(pgrep -f "train $CFG --out killed" | while read -r p; do
  tr '\0' '\n' </proc/$p/environ 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=1 && echo $p; done | head -1)
if [ -n "$victim" ] && [ ! -e killed/model.pt ]; then
  kill -9 "$victim"
  wait $job && bad "a killed rank: the job exited 0"
  [ ! -e killed/model.pt ] || bad "a killed rank: the final model.pt was written"
  "${MPIRUN[@]}" -np 2 "$MNAV" train "$CFG" --out killed --resume --quiet 2>resume.err || bad "resume: $(tail -2 resume.err)"
  cmp -s killed/model.pt two/model.pt || bad "resumed after a killed rank: the weights differ from an uninterrupted run"
else
  wait $job
  bad "the rank to kill was not found before the run ended"
fi

# A rank with a bad configuration: one line naming it, non-zero, no directory.
printf 'network: local-drl\nstages: [\n' >bad.yaml
"${MPIRUN[@]}" -np 2 sh -c 'if [ "$OMPI_COMM_WORLD_RANK" = 1 ]; then c=bad.yaml; else c="$1"; fi
  exec "$0" train "$c" --out badrun --quiet' "$MNAV" "$CFG" >/dev/null 2>bad.err && bad "a rank with a bad config: exit 0"
grep -q "^mnav: error: rank 1 of 2: bad.yaml" bad.err || bad "a rank with a bad config: $(grep -m2 'mnav' bad.err)"
[ ! -e badrun ] || bad "a rank with a bad config: the training directory was made"

[ $fails -eq 0 ] && echo "mpi train: all checks passed" || { echo "$fails failed"; exit 1; }
