#!/usr/bin/env bash
# The evaluation behind docs/learning.md's table of training changes: one
# learned policy (any weights, any parameters) on the five benchmark
# families at the paper's agent counts and on the tight-space test scenes
# (scenarios/tight/), over seeds. Prints one markdown row per scene.
# Usage (from the repository root):
#   results/evaluate.sh POLICY SEEDS OUT [--param K=V ...]
# e.g. results/evaluate.sh deepmnavigate 3 /tmp/eval --param weights=runs/dmn/model.pt
set -euo pipefail
POLICY=$1 SEEDS=$2 OUT=$3
shift 3
MNAV=${MNAV:-build/bin/mnav}
mkdir -p "$OUT"
"$MNAV" bench --policies "$POLICY" --seeds "$SEEDS" --no-progress "$@" --out "$OUT/bench" >/dev/null
for f in scenarios/tight/*.yaml; do
  name=$(basename "$f" .yaml)
  for ((s = 0; s < SEEDS; s++)); do
    "$MNAV" run "$f" --policy "$POLICY" --seed "$s" "$@" --out "$OUT/tight/$name-$s" >/dev/null
  done
done
python3 - "$OUT" "$SEEDS" <<'PY'
import csv, glob, json, os, sys
out, seeds = sys.argv[1], int(sys.argv[2])
rows = {}
for r in csv.DictReader(open(os.path.join(out, "bench", "episodes.csv"))):
    k = (r["family"], int(r["agents"]))
    rows.setdefault(k, []).append((float(r["success_rate"]), float(r["collision_rate"])))
for d in sorted(glob.glob(os.path.join(out, "tight", "*"))):
    m = json.load(open(os.path.join(d, "metrics.json")))
    name = os.path.basename(d).rsplit("-", 1)[0]
    rows.setdefault(("tight", name), []).append((m["success_rate"], m["collision_rate"]))
print("| scene | N | success | collision |\n|---|---|---|---|")
lines = []
for (fam, n), v in rows.items():
    s = sum(x for x, _ in v) / len(v)
    c = sum(y for _, y in v) / len(v)
    lines.append((fam, str(n), s, c))
for fam, n, s, c in sorted(lines, key=lambda t: (t[0] == "tight", t[0], t[1].zfill(4))):
    print(f"| {fam} | {n} | {s:.3f} | {c:.3f} |")
PY
