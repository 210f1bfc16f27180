#!/usr/bin/env bash
# The paper's saliency figure (Fig. "Perturbation saliency", narrow
# corridor) with the shipped DeepMNavigate: corridor-12 (seed 0, the
# benchmark family at reproduce.sh's count), one robot inside a corridor
# and one entering one, then what they attend to (attention.md).
# Usage (from the repository root): results/saliency/run.sh
set -euo pipefail
MNAV=${MNAV:-build/bin/mnav}
D=results/saliency
"$MNAV" scenario corridor --agents 12 --seed 0 --policy deepmnavigate >"$D/corridor-12.yaml"
# Robot 7 at t = 12 s: inside the lower corridor, robots 1 and 8 ahead at
# the far mouth, robot 11 behind it at the near mouth.
"$MNAV" saliency "$D/corridor-12.yaml" --agent 7 --time 12 --seed 0 --out "$D/inside-agent7-t12"
# Robot 6 at t = 4 s: entering the lower corridor at full speed.
"$MNAV" saliency "$D/corridor-12.yaml" --agent 6 --time 4 --seed 0 --out "$D/entering-agent6-t4"
python3 "$D/attention.py" "$D/inside-agent7-t12" "$D/entering-agent6-t4" >"$D/attention.md"

# More moments of the same episode, every robot that is in or at a
# corridor then (from its trajectories): the summary table (sweep.md) only,
# the outputs themselves are not kept.
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
dirs=()
for at in 0:4 4:4 6:4 10:4 6:5 10:5 1:9 8:9 8:10 9:10 7:12 9:12 11:16 3:19 2:22 0:29; do
  a=${at%:*} t=${at#*:}
  "$MNAV" saliency "$D/corridor-12.yaml" --agent "$a" --time "$t" --seed 0 --out "$TMP/a$a-t$t" >/dev/null
  dirs+=("$TMP/a$a-t$t")
done
python3 "$D/attention.py" --summary "${dirs[@]}" >"$D/sweep.md"
