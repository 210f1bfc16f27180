#!/usr/bin/env bash
# Regenerates everything under results/ from the shipped weights:
#   results/paper-tables/  the paper's Tables II and III (five policies, five
#                          families, the paper's agent counts, 5 seeds), with
#                          the paper's own numbers beside ours
#   results/paper-tables-noguard/  the same for the learned networks alone
#                          (guard=0, guide=none, goal_approach=0)
#   results/timing/        wall time per step against agents, one episode at a time
#   results/figures/       trajectories, DeepMNavigate beside local-drl
#   results/deepmnavigate-paper/  DeepMNavigate at the paper's global map
#                          (models/deepmnavigate-paper/), the same tables, and
#                          compare.md beside the shipped local-drl and deepmnavigate
# Usage (from the repository root, after ./dev setup):
#   results/reproduce.sh [path/to/mnav]   # default build/bin/mnav
set -euo pipefail
MNAV=${1:-build/bin/mnav}
POLICIES=straight,orca,nh-orca,local-drl,deepmnavigate

"$MNAV" bench --policies "$POLICIES" --seeds 5 --reference results/paper/paper.csv \
  --out results/paper-tables >/dev/null

# The learned policies' networks alone (the laser guard and the guide off).
"$MNAV" bench --policies local-drl,deepmnavigate --param guard=0 --param guide=none --param goal_approach=0 --seeds 5 --reference results/paper/paper.csv \
  --out results/paper-tables-noguard >/dev/null

# The paper-preset model: the global map of Section IV-E.
"$MNAV" bench --policies deepmnavigate:weights=models/deepmnavigate-paper/model.pt --seeds 5 \
  --reference results/paper/paper.csv --out results/deepmnavigate-paper >/dev/null
python3 results/compare_tables.py =results/paper-tables/summary.csv:local-drl \
  =results/paper-tables/summary.csv:deepmnavigate deepmnavigate-paper=results/deepmnavigate-paper/summary.csv \
  >results/deepmnavigate-paper/compare.md

# One episode at a time so the clock measures the policy, not its neighbours.
"$MNAV" bench --policies "$POLICIES" --families circle,random --seeds 1 --threads 1 \
  --out results/timing >/dev/null

mkdir -p results/figures
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for spec in circle:30 corridor:12 room:10 random:30 evacuation:6; do
  fam=${spec%%:*} n=${spec##*:}
  "$MNAV" scenario "$fam" --agents "$n" --seed 0 >"$tmp/$fam.yaml"
  for p in deepmnavigate local-drl; do
    "$MNAV" run "$tmp/$fam.yaml" --policy "$p" --out "$tmp/$fam-$p" >/dev/null
    cp "$tmp/$fam-$p/trajectories.png" "results/figures/$fam-$n-$p.png"
    cp "$tmp/$fam-$p/metrics.json" "results/figures/$fam-$n-$p.json"
  done
done
