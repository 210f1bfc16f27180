#!/usr/bin/env bash
# Provenance in every result (docs/results.md, "Provenance"): metrics.json,
# episodes.csv and summary.csv name the version, the commit, the policy's
# parameters as written and as resolved, the plugin module, the weights and
# the scenario with their SHA-256 (checked against sha256sum), and each
# robot's outcome; and an experiment is rerun from metrics.json alone, with
# the same numbers.
# usage: provenance.sh MNAV
set -eu
MNAV=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fails=0
ok() { :; }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

"$MNAV" scenario room --agents 6 --seed 2 >room.yaml
"$MNAV" run room.yaml --policy orca:time_horizon=3 --seed 4 --out r >/dev/null
python3 - r/metrics.json room.yaml "$MNAV" <<'PY' && ok || bad "run metrics.json provenance"
import hashlib, json, sys
m = json.load(open(sys.argv[1]))
p = m["provenance"]
assert p["mnav_version"].count(".") == 2, p["mnav_version"]
assert p["git_commit"], p
assert p["scenario"]["file"] == sys.argv[2], p["scenario"]
assert p["scenario"]["sha256"] == hashlib.sha256(open(sys.argv[2], "rb").read()).hexdigest()
(pol,) = p["policies"]
assert pol["spec"] == "orca:time_horizon=3" and pol["given"] == {"time_horizon": "3"}, pol
assert pol["resolved"]["time_horizon"] == "3" and "max_neighbors" in pol["resolved"], pol["resolved"]
assert pol["plugin"].endswith("baselines.so"), pol["plugin"]
assert pol["plugin_id"].startswith("build-id:"), pol["plugin_id"]
assert len(m["robots"]) == m["agents"] == 6
for r in m["robots"]:
    assert r["outcome"] in ("arrived", "collided", "stuck"), r
    assert (r["hit"] is not None) == (r["outcome"] == "collided"), r
PY

# Rerun from metrics.json alone: the recorded command, elsewhere.
rerun_and_compare() {  # METRICS_JSON TAG
  local cmd
  cmd=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["provenance"]["rerun"])' "$1")
  # The run's scenario file beside the rerun (a bench rerun names a family
  # and needs none).
  mkdir -p "re-$2" && cp room.yaml "re-$2/" 2>/dev/null || true  # a failed copy fails the rerun below, which reports it
  (cd "re-$2" && PATH="$(dirname "$MNAV"):$PATH" eval "$cmd --out out" >/dev/null) || { bad "rerun $2: $cmd"; return; }
  python3 - "$1" "re-$2/out/metrics.json" <<'PY' && ok || bad "rerun $2 gives other numbers"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
keys = ["agents", "steps", "sim_time", "success_rate", "collision_rate", "stuck_rate", "extra_time", "average_speed",
        "makespan", "seed", "robots"]
for k in keys:
    assert a[k] == b[k], (k, a[k], b[k])
assert a["provenance"]["scenario"]["sha256"] == b["provenance"]["scenario"]["sha256"]
PY
}
rerun_and_compare r/metrics.json run

# bench: a learned policy (weights and their hash) and a family scene.
"$MNAV" bench --policies deepmnavigate:assist=none,straight --families circle --agents 5 --seeds 2 --threads 2 \
  --no-progress --out b >/dev/null
python3 - b "$MNAV" <<'PY' && ok || bad "bench provenance columns"
import csv, glob, hashlib, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/episodes.csv")))
assert len(rows) == 4
for r in rows:
    for col in ("policy_spec", "policy_params", "plugin", "scenario", "scenario_sha256", "mnav_version", "git_commit"):
        assert r[col], (col, r)
dm = [r for r in rows if r["policy"].startswith("deepmnavigate")]
assert dm and all(r["weights"].endswith("model.pt") for r in dm), dm
for r in dm:
    assert r["weights_sha256"] == hashlib.sha256(open(r["weights"], "rb").read()).hexdigest()
    assert "assist=none" in r["policy_params"] and "stochastic=" in r["policy_params"], r["policy_params"]
su = list(csv.DictReader(open(sys.argv[1] + "/summary.csv")))
assert len(su) == 2 and all(s["policy_spec"] and s["scenario_sha256"] for s in su), su
runs = glob.glob(sys.argv[1] + "/runs/*/circle-5/seed-1/metrics.json")
assert len(runs) == 2, runs
for f in runs:
    p = json.load(open(f))["provenance"]
    assert p["scenario"] == {"family": "circle", "agents": 5, "sha256": p["scenario"]["sha256"]}, p["scenario"]
    assert p["rerun"].startswith("mnav scenario circle --agents 5 --seed 1 > "), p["rerun"]
PY
rerun_and_compare "$(ls b/runs/deepmnavigate*/circle-5/seed-1/metrics.json)" bench

if [ $fails -ne 0 ]; then
  echo "$fails failed"
  exit 1
fi
echo "provenance: all checks passed"
