#!/usr/bin/env bash
# mnav saliency's contract: bad input -> exit 2, one line
# naming the flag, nothing written; good input -> saliency.png,
# map_saliency.csv, laser_saliency.csv and saliency.json of the right
# shapes, the reported mean action is the command the policy executes
# (checked against mnav run's trajectories.csv), the same run twice gives
# the same bytes, and --stride keeps the stride-1 values of its centres.
# usage: saliency_cli.sh MNAV
set -u
MNAV=$1
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
unset MNAV_PLUGIN_PATH
. "$HERE/contract_lib.sh"

"$MNAV" scenario corridor --agents 8 --seed 1 --policy deepmnavigate >c8.yaml || bad "scenario corridor"
printf 'time_limit: 20\nagents:\n  - {start: [0, 0, 0], goal: [0.5, 0]}\n  - {start: [0, 1, 0], goal: [6, 1]}\npolicy: {type: local-drl}\n' >short.yaml
printf 'agents:\n  - {start: [0, 0, 0], goal: [2, 0]}\npolicy: {type: orca}\n' >orca.yaml
S="$MNAV saliency c8.yaml"

expect_bad noagent "--agent: required" -- $S --time 1
expect_bad notime "--time: required" -- $S --agent 0
expect_bad agentrange "--agent: no agent 8 (the scenario's agents are 0 to 7)" -- $S --agent 8 --time 1
expect_bad negtime "--time: must be a finite number of seconds >= 0" -- $S --agent 0 --time -1
expect_bad nantime "--time: must be a finite number" -- $S --agent 0 --time nan
expect_bad offgrid "--time: must be a multiple of the time step dt = 0.1 s" -- $S --agent 0 --time 0.05
expect_bad pastlimit "--time: 1000 s is beyond the episode (time_limit" -- $S --agent 0 --time 1000
expect_bad arrived "--time: 15 s is beyond agent 0's episode: it ended at t =" -- \
  "$MNAV" saliency short.yaml --agent 0 --time 15
expect_bad orcaflag "--policy: saliency needs a learned policy (local-drl or deepmnavigate); agent 0 runs 'nh-orca'" -- \
  $S --agent 0 --time 0 --policy nh-orca
# Without --policy, a scene whose policy is not learned is explained with
# deepmnavigate driving every agent (said so, and recorded).
"$MNAV" saliency orca.yaml --agent 0 --time 0.5 --out orca >orca.txt 2>orca.err \
  && grep -q "the scenario's policy 'orca' is not learned: deepmnavigate drives every agent" orca.txt \
  && python3 -c "
import json, sys; p = json.load(open('orca/saliency.json'))['policy']
assert p['type'] == 'deepmnavigate' and p['replaces'] == 'orca', p" && ok || bad "orca scene: $(cat orca.txt orca.err)"
expect_bad orcaparam "--param: 'time_horizon' is not a parameter of any of the policies given (deepmnavigate)" -- \
  "$MNAV" saliency orca.yaml --agent 0 --time 0 --param time_horizon=3
expect_bad nopolicy "--policy: unknown policy" -- $S --agent 0 --time 0 --policy nosuch
expect_bad badparam "--param" -- $S --agent 0 --time 0 --param guard=7
expect_bad sigma0 "--sigma: must be a finite number > 0, got '0'" -- $S --agent 0 --time 0 --sigma 0
expect_bad sigmaneg "--sigma: must be a finite number > 0, got '-2'" -- $S --agent 0 --time 0 --sigma -2
expect_bad blur0 "--blur: must be a finite number > 0" -- $S --agent 0 --time 0 --blur 0
expect_bad lsigma "--laser-sigma: must be a finite number > 0" -- $S --agent 0 --time 0 --laser-sigma nan
expect_bad lblur "--laser-blur: must be a finite number > 0" -- $S --agent 0 --time 0 --laser-blur -1
expect_bad stride0 "--stride: must be in [1, 4096]" -- $S --agent 0 --time 0 --stride 0
expect_bad twoscen "SCENARIO: mnav saliency needs exactly one scenario file" -- "$MNAV" saliency c8.yaml c8.yaml --agent 0 --time 0
"$MNAV" saliency c8.yaml --agent 0 --time 0 >/dev/null 2>noout.err; [ $? -eq 2 ] && grep -q -- "--out: required" noout.err && ok \
  || bad "no --out: $(cat noout.err)"

# The mean action the command reports is what the network commands: with
# the plugin's additions off (no sampling, guard, goal approach, recovery)
# it is the (v, w) mnav run's agent has after the step from T.
P='deepmnavigate:stochastic=false:guard=0:goal_approach=0:recovery_after=0'
if "$MNAV" saliency c8.yaml --policy "$P" --agent 3 --time 2.5 --out s1 >s1.txt 2>s1.err \
   && sed 's/^time_limit: .*/time_limit: 3/' c8.yaml >c8short.yaml \
   && "$MNAV" run c8short.yaml --policy "$P" --out run >/dev/null 2>run.err; then
  python3 - s1 run/trajectories.csv <<'PY' && ok || bad "saliency outputs"
import csv, json, sys
d, traj = sys.argv[1], sys.argv[2]
j = json.load(open(d + "/saliency.json"))
assert j["agent"] == 3 and abs(j["time"] - 2.5) < 1e-9 and j["step"] == 25, j
assert j["policy"]["type"] == "deepmnavigate", j["policy"]
others = {o["agent"]: o for o in j["others"]}
assert sorted(others) == [0, 1, 2, 4, 5, 6, 7], sorted(others)
m, l = j["map"], j["laser"]
assert m["cells"] == 32 and m["encoder"] == "local-map" and abs(m["sigma"] - 5 * 32 / 84) < 1e-12, m
assert l["beams"] == 512 and abs(l["sigma"] - 5 * 512 / 84) < 1e-9 and abs(l["blur"] - 3 * 512 / 84) < 1e-9, l
row = [r for r in csv.DictReader(open(traj)) if r["agent"] == "3" and abs(float(r["t"]) - 2.6) < 1e-6][0]
v, w = float(row["v"]), float(row["w"])
mv, mw = j["outputs"]["mean_v"], j["outputs"]["mean_w"]
assert abs(v - min(max(mv, 0), 1)) < 2e-5 and abs(w - min(max(mw, -1), 1)) < 2e-5, (v, w, mv, mw)
st = j["state"]
assert abs(st["x"] - float([r for r in csv.DictReader(open(traj)) if r["agent"] == "3" and abs(float(r["t"]) - 2.5) < 1e-6][0]["x"])) < 1e-4
rows = list(csv.DictReader(open(d + "/map_saliency.csv")))
assert len(rows) == 32 * 32, len(rows)
assert list(rows[0]) == "row,col,x,y,world_x,world_y,code,v,w,action,value".split(","), list(rows[0])
for r in rows:
    a, sv, sw, val = float(r["action"]), float(r["v"]), float(r["w"]), float(r["value"])
    assert a >= 0 and val >= 0 and abs(a - sv - sw) <= 1e-8 * max(a, 1e-30) + 1e-300, r
# The agent's own disc (code 1) lies at the local map's centre.
own = [(int(r["row"]), int(r["col"])) for r in rows if r["code"] == "1"]
assert own and all(14 <= a <= 17 and 14 <= b <= 17 for a, b in own), own
# world coordinates of the centre cells are within a cell of the agent
for r in rows:
    if (int(r["row"]), int(r["col"])) in own:
        assert abs(float(r["world_x"]) - st["x"]) < 0.75 and abs(float(r["world_y"]) - st["y"]) < 0.75, r
assert abs(sum(float(r["action"]) for r in rows) - m["total_action"]) < 1e-6 * m["total_action"] + 1e-12
lrows = list(csv.DictReader(open(d + "/laser_saliency.csv")))
assert len(lrows) == 512 and "action_all" in lrows[0] and "value_2" in lrows[0], lrows[0].keys()
# 180 degrees centred on the heading, beam 0 the rightmost
assert abs(float(lrows[0]["angle"]) + 1.5707963) < 1e-6 and abs(float(lrows[511]["angle"]) - 1.5707963) < 1e-6
assert all(0 <= float(r["range_2"]) <= 4.0 for r in lrows)
assert max(float(r["action_all"]) for r in lrows) > 0
png = open(d + "/saliency.png", "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 1000
PY
else
  bad "saliency / run failed: $(cat s1.err run.err)"
fi

# Deterministic: the same command twice gives the same bytes (sampling on:
# the episode seeded by --seed).
if "$MNAV" saliency c8.yaml --agent 5 --time 3 --seed 4 --out d1 >/dev/null 2>d.err \
   && "$MNAV" saliency c8.yaml --agent 5 --time 3 --seed 4 --out d2 >/dev/null 2>>d.err; then
  for f in saliency.png map_saliency.csv laser_saliency.csv saliency.json; do
    cmp -s d1/$f d2/$f && ok || bad "saliency not deterministic: $f"
  done
  # --stride 2: the stride-1 numbers at every other cell.
  if "$MNAV" saliency c8.yaml --agent 5 --time 3 --seed 4 --stride 2 --out d3 >/dev/null 2>d3.err; then
    python3 - d1/map_saliency.csv d3/map_saliency.csv <<'PY' && ok || bad "--stride 2"
import csv, sys
full = {(r["row"], r["col"]): r for r in csv.DictReader(open(sys.argv[1]))}
half = list(csv.DictReader(open(sys.argv[2])))
assert len(half) == 16 * 16, len(half)
for r in half:
    assert int(r["row"]) % 2 == 0 and int(r["col"]) % 2 == 0, r
    f = full[(r["row"], r["col"])]
    # S = 1/2 d^2: compare |d|, allowing the network's rounding, which
    # depends on the batch (the calls hold other maps with stride 2).
    for k in ("v", "w", "value"):
        a, b = (2 * float(r[k])) ** 0.5, (2 * float(f[k])) ** 0.5
        assert abs(a - b) <= 2e-5 + 1e-3 * b, (k, r, f)
PY
  else
    bad "--stride 2 failed: $(cat d3.err)"
  fi
else
  bad "determinism runs failed: $(cat d.err)"
fi

# local-drl has no map: the laser's saliency only.
if "$MNAV" saliency short.yaml --agent 1 --time 1 --out ld >/dev/null 2>ld.err; then
  [ ! -e ld/map_saliency.csv ] && [ -s ld/laser_saliency.csv ] && [ -s ld/saliency.png ] \
    && ! grep -q '"map"' ld/saliency.json && ok || bad "local-drl saliency outputs"
else
  bad "local-drl saliency failed: $(cat ld.err)"
fi

# --help lists every option the parser takes, and so does mnav --help.
"$MNAV" saliency --help >help.txt 2>help.err && [ ! -s help.err ] || bad "saliency --help: $(cat help.err)"
"$MNAV" --help >top.txt
"$MNAV" saliency x --no-such-option >/dev/null 2>opts.err
opts=$(sed -n 's/.*this command takes: \([^)]*\)).*/\1/p' opts.err)
[ -n "$opts" ] && ok || bad "no option list in '$(cat opts.err)'"
for o in $opts; do
  grep -qe "$o" help.txt && ok || bad "saliency --help does not list $o"
  grep -qe "$o" top.txt && ok || bad "mnav --help does not list saliency's $o"
done

echo "saliency cli: $pass passed, $fail failed"
[ $fail -eq 0 ]
