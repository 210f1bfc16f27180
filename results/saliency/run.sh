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
