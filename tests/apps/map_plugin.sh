#!/usr/bin/env bash
# A map-encoder plugin used by everything that takes a map: listed,
# observed with `mnav observe --map` (checked against a map computed by hand), trained into a deepmnavigate model for a few
# iterations, named by that model's sidecar and found again through the
# registry when the model runs; swapped in for the shipped model's map; and
# every misuse one line, exit 2.
# Usage: map_plugin.sh MNAV PLUGIN_DIR (holding the template-occupancy module)
set -u
MNAV=$1 PLUGDIR=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
unset MNAV_PLUGIN_PATH
. "$(dirname "$0")/contract_lib.sh"
P="env MNAV_PLUGIN_PATH=$PLUGDIR"

# Listed as a map encoder, with its parameters and its file.
$P "$MNAV" plugins >pl.txt 2>&1 && grep -q "template-occupancy" pl.txt && grep -q "template_occupancy" pl.txt \
  && ok || bad "plugins listing: $(head -c 400 pl.txt)"

# Observed. One agent at the origin heading +x, its goal 2 m to its left,
# a 1 m x 1 m obstacle 1-2 m ahead. 8 cells over 8 m (1 m cells): column c
# covers x in [c-4, c-3], row r covers y in [3-r, 4-r] (agent frame, y up =
# left). Samples at +-0.25 m around cell centres: the obstacle (x in [1, 2],
# y in [-0.5, 0.5]) takes the two x-samples of column 5 and one y-sample of
# rows 3 and 4 each: 0.5 there. The goal (0, 2) is in row 2, column 4: 2.
cat >one.yaml <<'Y'
name: one
dt: 0.1
time_limit: 10
robot: {radius: 0.2, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
agents:
  - {start: [0.0, 0.0, 0.0], goal: [0.0, 2.0]}
obstacles:
  - [[1.0, -0.5], [2.0, -0.5], [2.0, 0.5], [1.0, 0.5]]
Y
python3 - >want.csv <<'PY'
m = [[0] * 8 for _ in range(8)]
m[3][5] = m[4][5] = 0.5
m[2][4] = 2
print("\n".join(",".join("%g" % v for v in row) for row in m))
PY
if $P "$MNAV" observe one.yaml --agent 0 --map template-occupancy:cells=8,extent=8 --out obs >obs.txt 2>obs.err; then
  cmp -s obs/map.csv want.csv && ok || bad "observe map.csv differs from the hand-computed map: $(diff obs/map.csv want.csv | head -5)"
  [ -s obs/observe.png ] && [ -s obs/scan.csv ] && ok || bad "observe: missing outputs $(ls obs)"
else
  bad "observe --map template-occupancy: $(cat obs.err)"
fi
expect_bad obsunknown "unknown map encoder 'no-such-map'" -- "$MNAV" observe one.yaml --agent 0 --map no-such-map
expect_bad obscells "--cells: is for global-map and local-map" -- $P "$MNAV" observe one.yaml --agent 0 --map template-occupancy --cells 8
expect_bad obsparam "--map.params.cells" -- $P "$MNAV" observe one.yaml --agent 0 --map template-occupancy:cells=3

# Trained: deepmnavigate reading template-occupancy, a few iterations.
cat >tr.yaml <<'Y'
network: deepmnavigate
seed: 5
threads: 1
checkpoint_every: 1
envs: 1
horizon: 16
laser: {beams: 64}
map: {encoder: template-occupancy, params: {cells: 12, extent: 6}}
ppo: {epochs: 1, minibatch: 16}
stages: [{iterations: 3, scenes: [{family: free, agents: 3}]}]
Y
if $P "$MNAV" train tr.yaml --out tr --quiet >tr.txt 2>tr.err; then
  python3 - tr/model.json <<'PY' && ok || bad "sidecar does not name the plugin encoder: $(head -c 600 tr/model.json)"
import json, sys
j = json.load(open(sys.argv[1]))
m = j["obs"]["map"]
assert m["encoder"] == "template-occupancy", m
assert m["cells"] == 12 and m["channels"] == 1, m
assert m["params"] == {"cells": "12", "extent": "6"}, m
assert j["net"]["map_cells"] == 12 and j["net"]["map_channels"] == 1, j["net"]
PY
  # Runs, the encoder found through the registry again.
  $P "$MNAV" run one.yaml --policy deepmnavigate:weights=tr/model.pt --out run >run.txt 2>run.err \
    && grep -q '"success_rate"' run/metrics.json && ok || bad "run with the trained model: $(cat run.err)"
  # Without the plugin: the sidecar's field, named.
  expect_bad noplugin "model.json: obs.map.encoder: unknown map encoder 'template-occupancy'" -- \
    "$MNAV" run one.yaml --policy deepmnavigate:weights=tr/model.pt
else
  bad "training with template-occupancy: $(cat tr.err)"
fi
expect_bad trcells "map.cells: is a parameter of global-map and local-map" -- $P "$MNAV" train \
  <(sed 's/params: {cells: 12, extent: 6}/cells: 12/' tr.yaml)
sed 's/template-occupancy/no-such-map/' tr.yaml >trbad.yaml
expect_bad trunknown "trbad.yaml: map.encoder: unknown map encoder 'no-such-map'" -- "$MNAV" train trbad.yaml
sed 's/cells: 12/cells: 4/' tr.yaml >trsmall.yaml
expect_bad trrange "trsmall.yaml: map.params.cells" -- $P "$MNAV" train trsmall.yaml

# The shipped model's map swapped for the plugin's (it gets the model's
# cells and extent, so the shape matches), and misuses.
$P "$MNAV" run one.yaml --policy deepmnavigate:map=template-occupancy >swap.txt 2>swap.err \
  && ok || bad "deepmnavigate:map=template-occupancy: $(cat swap.err)"
expect_bad swapunknown "params.map: unknown map encoder 'no-such-map'" -- "$MNAV" run one.yaml --policy deepmnavigate:map=no-such-map
expect_bad swapnomap "params.map: local-drl has no map" -- "$MNAV" run one.yaml --policy local-drl:map=global-map
expect_bad swaplaser "params.laser.sensor: unknown sensor 'no-such-laser'" -- "$MNAV" run one.yaml --policy local-drl:laser=no-such-laser

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
