#!/usr/bin/env bash
# The command-line contract (DESIGN.md, "Files and command line"):
#   bad input  -> exit 2, exactly one line on stderr naming file and field,
#                 no output left behind;
#   good input -> the metrics, and with --out the three files.
# usage: cli_contract.sh MNAV FIXTURE_DIR GOOD_PLUGIN_DIR SOURCE_DIR
set -u
MNAV=$1 FIX=$2 GOOD=$3 SRC=$4
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
unset MNAV_PLUGIN_PATH
. "$HERE/contract_lib.sh"

A='agents:
  - {start: [0, 0, 0], goal: [2, 0]}
  - {start: [0, 1, 0], goal: [2, 1]}'
printf '%s\n' "$A" >good.yaml
printf 'agents: [\n  - {start: [0, 0' >syntax.yaml
printf 'name: x\n' >noagents.yaml
printf '%s\ntme_limit: 5\n' "$A" >typo.yaml
printf '%s\ndt: .nan\n' "$A" >nan.yaml
printf '%s\ntime_limit: .inf\n' "$A" >inf.yaml
printf '%s\nrobot: {radius: -0.1}\n' "$A" >negradius.yaml
printf 'agents:\n  - {start: [0, 0, 0], goal: [2, 0]}\n  - {start: [0.1, 0, 0], goal: [2, 1]}\n' >overlap.yaml
printf '%s\nobstacles: [[[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]]\n' "$A" >startin.yaml
printf '%s\nobstacles: [[[1.5, -0.5], [2.5, -0.5], [2.5, 0.5], [1.5, 0.5]]]\n' "$A" >goalin.yaml
printf '%s\nobstacles: [[[5, 5], [6, 6], [6, 5], [5, 6]]]\n' "$A" >bowtie.yaml
printf '%s\nobstacles: [[[5, 5], [6, 6], [7, 7]]]\n' "$A" >degenerate.yaml
printf '%s\nobstacles: [[[5, 5], [6, 5]]]\n' "$A" >twovertices.yaml
printf 'agents:\n  - {start: [0, 0, 0], goal: [2, 0], radius: 0}\n' >zeroradius.yaml
printf 'agents:\n  - {start: [0, 0, 0], goal: [2, "x"]}\n' >mistyped.yaml
printf 'agents: 7\n' >notseq.yaml
printf '%s\npolicy: {type: straight, params: {speed: 3}}\n' "$A" >paramrange.yaml
python3 -c "print('agents: ' + '['*50000 + ']'*50000)" >deep.yaml
truncate -s 70M huge.yaml
printf 'agents:\n' >many.yaml
python3 -c "
for i in range(1000001): print('  - {start: [%d, 0, 0], goal: [%d, 5]}' % (i, i))" >>many.yaml
echo 'not a plugin' >fake.so
mkdir -p plugdir && cp "$FIX/fixture_wrong_abi.so" plugdir/
touch afile

expect_bad syntax "syntax.yaml: YAML syntax error at line" -- "$MNAV" run syntax.yaml
expect_bad noagents "noagents.yaml: agents: missing" -- "$MNAV" run noagents.yaml
expect_bad typo "typo.yaml: tme_limit: unknown field" -- "$MNAV" run typo.yaml
expect_bad nan "nan.yaml: dt:" -- "$MNAV" run nan.yaml
expect_bad inf "inf.yaml: time_limit:" -- "$MNAV" run inf.yaml
expect_bad negradius "negradius.yaml: robot.radius: must be > 0" -- "$MNAV" run negradius.yaml
expect_bad zeroradius "zeroradius.yaml: agents[0].radius" -- "$MNAV" run zeroradius.yaml
expect_bad mistyped "mistyped.yaml: agents[0].goal[1]" -- "$MNAV" run mistyped.yaml
expect_bad notseq "notseq.yaml: agents: expected a sequence" -- "$MNAV" run notseq.yaml
expect_bad overlap "overlap.yaml: agents[1].start: overlaps" -- "$MNAV" run overlap.yaml
expect_bad startin "startin.yaml: agents[0].start: the disc at the start meets obstacles[0]" -- "$MNAV" run startin.yaml
expect_bad goalin "goalin.yaml: agents[0].goal: the disc at the goal meets obstacles[0]" -- "$MNAV" run goalin.yaml
expect_bad bowtie "bowtie.yaml: obstacles[0]: polygon is not simple" -- "$MNAV" run bowtie.yaml
expect_bad degenerate "degenerate.yaml: obstacles[0]: degenerate" -- "$MNAV" run degenerate.yaml
expect_bad twovertices "twovertices.yaml: obstacles[0]: degenerate" -- "$MNAV" run twovertices.yaml
expect_bad paramrange "paramrange.yaml: policy.params.speed" -- "$MNAV" run paramrange.yaml
expect_bad deep "deep.yaml:" -- "$MNAV" run deep.yaml
expect_bad huge "huge.yaml: file is absurdly large" -- "$MNAV" run huge.yaml
expect_bad many "many.yaml: agents: more than 1000000 agents is absurd (line 1000002)" -- "$MNAV" run many.yaml
# Large files are refused before yaml-cpp builds its nodes (about 470 bytes
# each): an unknown field holding 4 M items, a known one holding them on
# one line, or over many lines where one value belongs.
{ printf '%s\n' "$A"; python3 -c "print('junk: [' + ',\\n'.join(['0'] * 4000000) + ']')"; } >junk.yaml
{ printf '%s\n' "$A"; python3 -c "print('name: [' + ','.join(['0'] * 4000000) + ']')"; } >longline.yaml
{ printf '%s\n' "$A"; python3 -c "print('name: [' + ',\\n'.join(['0'] * 4000000) + ']')"; } >manylines.yaml
expect_bad junkfield "junk.yaml: junk: unknown field (line 4)" -- "$MNAV" run junk.yaml
expect_bad longline "longline.yaml: line 4 holds more than 20000 flow items" -- "$MNAV" run longline.yaml
expect_bad manylines "manylines.yaml: name: expected a single value, got a large collection" -- "$MNAV" run manylines.yaml
expect_bad missing "nosuch.yaml: cannot open" -- "$MNAV" run nosuch.yaml
expect_bad directory "plugdir: cannot read" -- "$MNAV" run plugdir
expect_bad policy "unknown policy 'warp' (available:" -- "$MNAV" run good.yaml --policy warp
# Errors in command-line parameters name the flag, not the scenario file.
expect_bad param "mnav: error: --param: 'sped' is not a parameter of any of the policies given (straight)" -- "$MNAV" run good.yaml --param sped=1
expect_bad paramnan "mnav: error: --param speed: expected a finite decimal number" -- "$MNAV" run good.yaml --param speed=nan
expect_bad paramplus "mnav: error: --param speed: expected a finite decimal number, got '+1'" -- "$MNAV" run good.yaml --param speed=+1
expect_bad variantparam "mnav: error: --policy[straight:speed=fast].speed: expected a finite decimal number" -- "$MNAV" run good.yaml --policy straight:speed=fast
expect_bad variantunknown "mnav: error: --policies: 'orca:sped=1': policy 'orca' has no parameter 'sped'" -- "$MNAV" compare good.yaml --policies straight,orca:sped=1
expect_bad variantform "--policies: expected NAME:PARAM=VALUE, got 'orca:5'" -- "$MNAV" compare good.yaml --policies orca:5
expect_bad varianttwice "--policies: 'orca' given twice" -- "$MNAV" compare good.yaml --policies orca,straight,orca
expect_bad benchparam "mnav: error: --param: 'gain' is not a parameter of any of the policies given (orca, straight)" -- "$MNAV" bench --policies orca,straight --families circle --agents 3 --param gain=1
expect_bad benchscen "nosuch.yaml: cannot open" -- "$MNAV" bench --scenarios nosuch.yaml
expect_bad seedplus "--seed: expected an integer, got '+5'" -- "$MNAV" run good.yaml --seed +5
expect_bad paramform "--param: expected NAME=VALUE" -- "$MNAV" run good.yaml --param speed
expect_bad paramtwice "--param: 'speed' given twice" -- "$MNAV" run good.yaml --param speed=1 --param speed=0.5
# A pipe or a FIFO (which would block with no writer) is not a scenario
# file: refused at once, by name. Text that is not UTF-8, by line.
mkfifo fifo.yaml
expect_bad fifo "fifo.yaml: not a regular file" -- timeout 20 "$MNAV" run fifo.yaml
expect_bad stdin "/dev/stdin: not a regular file" -- "$MNAV" run /dev/stdin
printf 'name: \xff\n%s\n' "$A" >latin1.yaml
expect_bad latin1 "latin1.yaml: not UTF-8 text: an invalid byte sequence at line 1" -- "$MNAV" run latin1.yaml
# A run directory that cannot be made (its name too long): the levels made
# before it are removed too.
z=$(printf '0%.0s' $(seq 300))
expect_bad longlabel "cannot create directory: File name too long" -- "$MNAV" bench --policies "straight:speed=0.5$z" --families circle --agents 4 --seeds 1 --threads 1 --no-progress
# A bad policy among good ones: refused before any runs, nothing written.
expect_bad comparewarp "--policies: unknown" -- "$MNAV" compare good.yaml --policies straight,warp
expect_bad seed "--seed: expected an integer" -- "$MNAV" run good.yaml --seed x
expect_bad option "--polcy: unknown option" -- "$MNAV" run good.yaml --polcy straight
expect_bad wrongabi "fixture_wrong_abi.so: plugin ABI version 999" -- "$MNAV" --plugin "$FIX/fixture_wrong_abi.so" run good.yaml
expect_bad fakeso "fake.so: not a loadable plugin" -- "$MNAV" --plugin fake.so run good.yaml
# A plugin cut short: its segments would be mapped past the end of the file
# (SIGBUS on first touch), so the headers are checked against its size; cut
# within the headers or within the segments alike.
# The cut points from the file's own program headers: within the ELF
# header, within the header table, and one byte short of each segment.
cuts=$(python3 - "$FIX/fixture_wrong_abi.so" <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
phoff, = struct.unpack_from("<Q", b, 32)
phentsize, phnum = struct.unpack_from("<HH", b, 54)
cuts = {32, phoff + phentsize * phnum - 1}
for k in range(phnum):
    _, _, off, _, _, filesz = struct.unpack_from("<IIQQQQ", b, phoff + k * phentsize)
    if filesz:
        cuts.add(off + filesz - 1)
print(" ".join(str(c) for c in sorted(cuts)))
PY
)
for n in $cuts; do
  head -c $n "$FIX/fixture_wrong_abi.so" >cut$n.so
  expect_bad cut$n "cut$n.so: not a loadable plugin" -- "$MNAV" --plugin cut$n.so run good.yaml
done
mkdir -p loopdir && ln -s b.so loopdir/a.so && ln -s a.so loopdir/b.so
expect_bad pluginloop "loopdir/a.so: MNAV_PLUGIN_PATH: cannot be read: Too many levels of symbolic links" -- env MNAV_PLUGIN_PATH="$T/loopdir" "$MNAV" run good.yaml
expect_bad_noout pluginnofile "--plugin: needs a FILE" -- "$MNAV" --plugin
mkdir -p cutdir && cp "cut${cuts##* }.so" cutdir/
last=${cuts##* }
expect_bad cutpath "cut$last.so: not a loadable plugin" -- env MNAV_PLUGIN_PATH="$T/cutdir" "$MNAV" run good.yaml
expect_bad wrongbuild "fixture_wrong_build.so: built with another C++ ABI or compiler: cxx11_abi 0 (this mnav: 1)" -- "$MNAV" --plugin "$FIX/fixture_wrong_build.so" run good.yaml
expect_bad noentry "fixture_no_entry.so: not an mnav plugin" -- "$MNAV" --plugin "$FIX/fixture_no_entry.so" run good.yaml
expect_bad throwing "fixture_throwing.so: plugin registration failed: deliberate failure" -- "$MNAV" --plugin "$FIX/fixture_throwing.so" run good.yaml
expect_bad duplicate "policy 'straight' registered twice" -- "$MNAV" --plugin "$FIX/fixture_duplicate.so" run good.yaml
expect_bad pluginpath "fixture_wrong_abi.so: plugin ABI version 999" -- env MNAV_PLUGIN_PATH="$T/plugdir" "$MNAV" run good.yaml
expect_bad nosuchplugin "nosuch.so: plugin file not found" -- "$MNAV" --plugin nosuch.so run good.yaml
# Faults at run time: whatever a policy throws, from its
# factory, reset() or act(), is one line naming the policy; a message with
# line breaks (also U+2028) stays on one line.
FP="--plugin $FIX/fixture_faulty.so"
expect_bad staticthrow "fixture_static_throw.so: plugin's static initialisation threw: deliberate failure" -- "$MNAV" --plugin "$FIX/fixture_static_throw.so" run good.yaml
expect_bad throwint "policy 'fault-int': act() failed at step 4: threw an exception of a non-standard type" -- "$MNAV" $FP run good.yaml --policy fault-int
expect_bad thrownewline "policy 'fault-newline': act() failed at step 1: first line second line third" -- "$MNAV" $FP run good.yaml --policy fault-newline
expect_bad throwcreate "policy 'fault-create' could not be created: no way" -- "$MNAV" $FP run good.yaml --policy fault-create
expect_bad throwreset "policy 'fault-reset': reset() failed: deliberate reset failure" -- "$MNAV" $FP run good.yaml --policy fault-reset
expect_bad throwoom "policy 'fault-oom': act() failed at step 2: out of memory (std::bad_alloc)" -- "$MNAV" $FP run good.yaml --policy fault-oom
# A policy that never returns: --step-timeout ends the run with one line
# naming the policy and the step (without it the run would hang).
expect_bad hang "policy 'fault-hang': act() did not return within 0.5 s at step 3" -- timeout 60 "$MNAV" $FP run good.yaml --policy fault-hang --step-timeout 0.5
expect_bad hangcompare "policy 'fault-hang': act() did not return within 0.5 s at step 3" -- timeout 60 "$MNAV" $FP compare good.yaml --policies fault-hang --step-timeout 0.5
expect_bad steptimeout "--step-timeout: expected seconds in (0, 1e6], got 'nan'" -- "$MNAV" run good.yaml --step-timeout nan
expect_bad plugpathmissing "MNAV_PLUGIN_PATH: '$T/no-such-dir' is not a directory" -- env MNAV_PLUGIN_PATH="$T/no-such-dir" "$MNAV" run good.yaml
# A recording streams to disk, so the bound is the disk's: 30 robots for
# 1e8 steps would need 3e9 samples, about 170 GB of trajectories.csv.
printf 'time_limit: 1e7\ngenerate: {family: circle, agents: 30}\n' >longrec.yaml
expect_bad longrec "longrec.yaml: time_limit: recording 100000001 steps x 30 agents" -- "$MNAV" run longrec.yaml
expect_bad_noout nocommand "no command given (see mnav --help)" -- "$MNAV"
printf 'agents:\n  - {start: [0, 0, 0], goal: [2, 0]}\n"t\\u2028m\\x85e\\x1b": 1\n' >unicode.yaml
expect_bad unicodeecho "t m e\\x1b: unknown field" -- "$MNAV" run unicode.yaml
LC_ALL=C grep -q "$(printf '\342\200\250')\|$(printf '\302\205')\|$(printf '\033')" "$T/stderr" \
  && bad "unicodeecho: line separators or escapes echoed raw" || ok
# A NaN command is absorbed (the scene treats it as 0) and reported once.
"$MNAV" $FP run good.yaml --policy fault-nan >nan.txt 2>nan.err && [ "$(wc -l <nan.err)" -eq 1 ] \
  && grep -q "mnav: warning: policy 'fault-nan' gave agent 0 the non-finite command (nan, 0) at t = 0 s" nan.err \
  && ok || bad "nan command warning: $(cat nan.err)"
echo 'garbage' >w.pt
echo '{"format": "mnav-weights"' >w.json
echo 'x' >w2.pt
echo '{"format": "mnav-weights", "version": 1, "network": "deepmnavigate"}' >w2.json
printf 'network: local-drl\nstages: [{iterations: 0, scenes: [{family: free}]}]\n' >badtrain.yaml
expect_bad noweights "nosuch.pt: weights file not found" -- "$MNAV" run good.yaml --policy local-drl --param weights=nosuch.pt
expect_bad badsidecar "w.json: not valid JSON" -- "$MNAV" run good.yaml --policy local-drl --param weights=w.pt
expect_bad wrongnet "w2.json: network: these are deepmnavigate weights, not local-drl" -- "$MNAV" run good.yaml --policy local-drl --param weights=w2.pt
expect_bad badtrain "badtrain.yaml: stages[0].iterations: must be in" -- "$MNAV" train badtrain.yaml
expect_bad obsagent "--agent: no agent 5 (the scenario's agents are 0 to 1)" -- "$MNAV" observe good.yaml --agent 5
expect_bad obsagentneg "--agent: no agent -1 (the scenario's agents are 0 to 1)" -- "$MNAV" observe good.yaml --agent -1
expect_bad obscells "--cells: must be in [1, 4096]" -- "$MNAV" observe good.yaml --agent 0 --cells 0
expect_bad obsextent "--extent" -- "$MNAV" observe good.yaml --agent 0 --extent nan
expect_bad obsmap "--map: unknown map encoder 'street-map'" -- "$MNAV" observe good.yaml --agent 0 --map street-map
expect_bad obsextra "--extra: unknown extra channels" -- "$MNAV" observe good.yaml --agent 0 --extra colour
expect_bad_noout outisfile "afile: --out: exists and is not a directory" -- "$MNAV" run good.yaml --out afile
expect_bad_noout command "frobnicate: unknown command" -- "$MNAV" frobnicate
# mnav scenario writes only what a run takes: its --param are the policy's.
expect_bad_noout scenparam "--param.time_horizon: expected a finite decimal number" -- "$MNAV" scenario circle --agents 3 --policy orca --param time_horizon=nan
expect_bad_noout scenbogus "--param.bogus: unknown parameter" -- "$MNAV" scenario circle --agents 3 --policy orca --param bogus=1
expect_bad_noout scennopolicy "--param: needs --policy" -- "$MNAV" scenario circle --agents 3 --param time_horizon=3
# A policy from the command line that fails to build names the flag, not the file.
expect_bad clipolicy "mnav: error: policy.params.laser.sensor: unknown sensor 'nosuch'" -- "$MNAV" run good.yaml --policy local-drl:laser=nosuch
# An empty list or a stray comma is a typo, not the default.
expect_bad emptyfamilies "--families: an empty list" -- "$MNAV" bench --families '' --seeds 1
expect_bad straycomma "--policy: an empty item in 'orca,'" -- "$MNAV" run good.yaml --policy 'orca,'
# check refuses what run refuses: the file's policies are built as a run builds them.
printf 'policy: nosuch\n%s\n' "$A" >unknownpolicy.yaml
printf 'policy: {type: orca, params: {time_horizon: .nan}}\n%s\n' "$A" >nanparam.yaml
printf 'agents:\n  - {start: [0, 0, 0], goal: [2, 0], policy: {type: orca, params: {bogus: 1}}}\n' >agentparam.yaml
expect_bad_noout checkpolicy "unknownpolicy.yaml: policy: unknown policy 'nosuch'" -- "$MNAV" check unknownpolicy.yaml
expect_bad_noout checknan "nanparam.yaml: policy.params.time_horizon: expected a finite decimal number" -- "$MNAV" check nanparam.yaml
expect_bad_noout checkagent "agentparam.yaml: agents[0].policy.params.bogus: unknown parameter" -- "$MNAV" check agentparam.yaml
expect_bad_noout family "unknown scenario family 'maze'" -- "$MNAV" scenario maze --agents 3
expect_bad_noout agents0 "--agents: must be in" -- "$MNAV" scenario circle --agents 0
expect_bad_noout corridorbig "--agents: corridor supports" -- "$MNAV" scenario corridor --agents 500
expect_bad_noout benchpolicy "unknown policy 'warp'" -- "$MNAV" bench --policies warp --families circle --agents 30
printf 'method,family\n' >refhead.csv
expect_bad_noout refhead "refhead.csv: line 1: expected the header" -- "$MNAV" bench --families circle --agents 3 --reference refhead.csv
printf 'method,family,agents,success_rate,stuck_rate,collision_rate,extra_time,average_speed\nm,circle,30,x,0,0,1,1\n' >refnum.csv
expect_bad_noout refnum "refnum.csv: line 2.success_rate: not a number: 'x'" -- "$MNAV" bench --families circle --agents 3 --reference refnum.csv
expect_bad_noout refmissing "nothere.csv: --reference: cannot open" -- "$MNAV" bench --families circle --agents 3 --reference nothere.csv
RH='method,family,agents,success_rate,stuck_rate,collision_rate,extra_time,average_speed'
printf '%s\nm,circle,30,5,0,0,1,1\n' "$RH" >refrate.csv
expect_bad_noout refrate "refrate.csv: line 2.success_rate: a rate in [0, 1], got 5" -- "$MNAV" bench --families circle --agents 3 --reference refrate.csv
printf '%s\nm,moon,30,1,0,0,1,1\n' "$RH" >reffamily.csv
expect_bad_noout reffamily "reffamily.csv: line 2.family: unknown scenario family 'moon'" -- "$MNAV" bench --families circle --agents 3 --reference reffamily.csv
printf '%s\n"m,circle,30,1,0,0,1,1\n' "$RH" >refquote.csv
expect_bad_noout refquote "refquote.csv: line 2: a quote" -- "$MNAV" bench --families circle --agents 3 --reference refquote.csv
expect_bad_noout refdir ": --reference: is a directory" -- "$MNAV" bench --families circle --agents 3 --reference plugdir

# ---- good input -----------------------------------------------------------
for fam in circle corridor room random evacuation; do
  n=$( [ $fam = evacuation ] && echo 6 || echo 8 )
  if ! "$MNAV" scenario $fam --agents $n --seed 3 >$fam.yaml; then bad "scenario $fam"; continue; fi
  "$MNAV" scenario $fam --agents $n --seed 3 >$fam.again.yaml
  cmp -s $fam.yaml $fam.again.yaml && ok || bad "scenario $fam not reproducible"
  if "$MNAV" run $fam.yaml >run.txt 2>run.err; then
    for m in "success rate" "collision rate" "stuck rate" "extra time" "average speed"; do
      grep -q "$m" run.txt && ok || bad "run $fam: no '$m'"
    done
  else
    bad "run $fam failed: $(cat run.err)"
  fi
done

# Faults while writing: a file-size limit (as a full
# disk) or a directory in the way of an output is one line, exit 2, and
# nothing of the run is left: not the directory it made, not a temporary.
( ulimit -f 16; exec "$MNAV" run circle.yaml --out fsz/run ) >/dev/null 2>fsz.err
rc=$?
[ $rc -eq 2 ] && [ "$(wc -l <fsz.err)" -eq 1 ] && grep -q "write failed (disk full or file-size limit?)" fsz.err \
  && [ ! -e fsz ] && ok || bad "run under ulimit -f: exit $rc, $(cat fsz.err), left: $(ls -R fsz 2>/dev/null)"
mkdir -p inway/trajectories.png
"$MNAV" run circle.yaml --out inway >/dev/null 2>inway.err
rc=$?
[ $rc -eq 2 ] && [ "$(wc -l <inway.err)" -eq 1 ] && grep -q "a directory of this name is in the way" inway.err \
  && [ "$(ls -A inway)" = "trajectories.png" ] && ok || bad "directory in the way: exit $rc, $(cat inway.err), left: $(ls -A inway)"
# Training: a checkpoint that does not fit is one line; the previous one
# still resumes; a second trainer on the same directory is refused.
printf 'network: local-drl\nseed: 3\nthreads: 1\ncheckpoint_every: 1\nenvs: 1\nhorizon: 16\nlaser: {beams: 64}\nppo: {epochs: 1, minibatch: 16}\nstages: [{iterations: 2, scenes: [{family: free, agents: 2}]}]\n' >tiny2.yaml
sed 's/iterations: 2/iterations: 3/' tiny2.yaml >tiny3.yaml
sed 's/iterations: 2/iterations: 400/' tiny2.yaml >tiny400.yaml
if "$MNAV" train tiny2.yaml --out tr --quiet >/dev/null 2>tr.err; then
  ( ulimit -f 64; exec "$MNAV" train tiny3.yaml --out tr --resume --quiet ) >/dev/null 2>trfull.err
  rc=$?
  [ $rc -eq 2 ] && [ "$(wc -l <trfull.err)" -eq 1 ] && grep -q "write failed" trfull.err && ok \
    || bad "train under ulimit -f: exit $rc, $(head -c 400 trfull.err)"
  ls tr/checkpoints | grep -q tmp && bad "train under ulimit -f left $(ls tr/checkpoints)" || ok
  "$MNAV" train tiny3.yaml --out tr --resume --quiet >/dev/null 2>tr.err && [ -s tr/model.pt ] && ok \
    || bad "resume after a failed checkpoint: $(cat tr.err)"
else
  bad "tiny training failed: $(cat tr.err)"
fi
"$MNAV" train tiny400.yaml --out lk --quiet >/dev/null 2>&1 &
first=$!
for _ in $(seq 100); do [ -s lk/log.csv ] && break; sleep 0.1; done
expect_bad_noout lock "another mnav train is using this directory" -- "$MNAV" train tiny400.yaml --out lk --resume --quiet
kill $first 2>/dev/null; wait $first 2>/dev/null

# Without --out nothing is written; with it, three files.
mkdir -p quiet && (cd quiet && "$MNAV" run ../circle.yaml >/dev/null) && [ -z "$(ls -A quiet)" ] && ok || bad "run without --out wrote files"
if "$MNAV" run circle.yaml --out res >/dev/null; then
  for f in metrics.json trajectories.csv trajectories.png trajectories.svg; do [ -s res/$f ] && ok || bad "missing res/$f"; done
  # The SVG is a whole document with one disc pair (start, end) per robot at least.
  tail -c 200 res/trajectories.svg | grep -q "</svg>" && ok || bad "trajectories.svg is not a complete SVG"
  head -1 res/trajectories.csv | grep -qx 't,agent,x,y,theta,v,w,status' && ok || bad "trajectories.csv header"
  python3 - res <<'PY' && ok || bad "metrics.json / trajectories.csv content"
import json, sys, csv
d = sys.argv[1]
m = json.load(open(d + "/metrics.json"))
for k in ("success_rate", "collision_rate", "stuck_rate", "extra_time", "average_speed", "makespan", "agents", "steps"):
    assert k in m, k
rows = list(csv.DictReader(open(d + "/trajectories.csv")))
assert len(rows) == m["agents"] * (m["steps"] + 1), (len(rows), m)
assert abs(m["success_rate"] + m["collision_rate"] + m["stuck_rate"] - 1) < 1e-9
last = [r for r in rows if float(r["t"]) == max(float(x["t"]) for x in rows)]
arrived = sum(r["status"] == "arrived" for r in last)
assert abs(arrived / m["agents"] - m["success_rate"]) < 1e-9
# The episode loop's wall time, consistent with its per-step figure.
assert m["wall_seconds"] > 0 and abs(m["ms_per_step"] * m["steps"] / 1e3 - m["wall_seconds"]) < 1e-9 * max(1, m["wall_seconds"])
assert list(m)[-2:] == ["wall_seconds", "ms_per_step"], list(m)
PY
  ls res | grep -q tmp && bad "temporary files left in res/" || ok
else
  bad "run --out failed"
fi

# Observe: scan.csv with 512 beams, map.csv of cells x cells, the extra channels.
if "$MNAV" observe room.yaml --agent 2 --map local-map --cells 40 --extent 10 --extra motion --steps 3 --out obs >/dev/null; then
  [ "$(wc -l <obs/scan.csv)" -eq 513 ] && head -1 obs/scan.csv | grep -qx 'beam,angle,range' && ok || bad "observe scan.csv"
  [ "$(wc -l <obs/map.csv)" -eq 40 ] && [ "$(head -1 obs/map.csv | tr ',' '\n' | wc -l)" -eq 40 ] && ok || bad "observe map.csv shape"
  grep -q 1 obs/map.csv && ok || bad "observe: own disc (1) missing from the local map"
  for f in map_heading_cos.csv map_heading_sin.csv map_speed.csv observe.png; do [ -s obs/$f ] && ok || bad "observe: no $f"; done
else
  bad "observe failed"
fi

# Plugins: --plugin, MNAV_PLUGIN_PATH, listing.
"$MNAV" --plugin "$GOOD/mnav_template_seek.so" run circle.yaml --policy template-seek --param clearance=0.3 >p.txt 2>&1 \
  && grep -q "policy template-seek" p.txt && ok || bad "template plugin via --plugin: $(cat p.txt)"
MNAV_PLUGIN_PATH="$GOOD" "$MNAV" plugins >pl.txt 2>&1 && grep -q "template-seek" pl.txt && grep -q "clearance" pl.txt \
  && ok || bad "plugins listing via MNAV_PLUGIN_PATH"
"$MNAV" plugins | grep -q "straight" && ok || bad "plugins lists built-ins"

# Built-in modules: listing and a baseline run never load
# libtorch (the dynamic loader's own record of what it opened); the learned
# policies are listed with their module file and their parameters, and a
# learned run opens that module.
LD_DEBUG=libs "$MNAV" plugins >bl.txt 2>bl.libs && ! grep -q "libtorch" bl.libs && ok || bad "mnav plugins loaded libtorch"
grep -q "deepmnavigate .*mnav/plugins/learned.so\]" bl.txt && grep -q "stochastic" bl.txt && ok \
  || bad "plugins: deepmnavigate with its module file and parameters: $(grep deepmnav bl.txt)"
LD_DEBUG=libs "$MNAV" run circle.yaml --policy orca >/dev/null 2>bo.libs && ! grep -q "libtorch" bo.libs && ok \
  || bad "an orca run loaded libtorch"
LD_DEBUG=libs "$MNAV" run circle.yaml --policy local-drl >/dev/null 2>bd.libs && grep -q "libtorch" bd.libs && ok \
  || bad "a local-drl run did not open the learned module"
# The renderer (mnav::render: cairo and its X11/font stack) is opened only
# by a command that draws: not by listing, not by a run without --out.
! grep -q "libcairo" bl.libs && ! grep -q "libmnav_render" bl.libs && ok || bad "mnav plugins loaded the renderer (cairo)"
! grep -q "libcairo" bo.libs && ! grep -q "libmnav_render" bo.libs && ok || bad "an orca run without --out loaded cairo"
LD_DEBUG=libs "$MNAV" run circle.yaml --policy orca --out rend >/dev/null 2>br.libs && grep -q "libmnav_render" br.libs \
  && grep -q "libcairo" br.libs && [ -s rend/trajectories.png ] && [ -s rend/trajectories.svg ] && ok \
  || bad "a run with --out did not open the renderer"
# A missing or broken renderer: one line naming the file, exit 2, nothing written, before the run.
MNAV_RENDER_LIBRARY=$T/norender.so expect_bad norender "norender.so: cannot open the renderer" -- "$MNAV" run circle.yaml
echo "not a library" >brokenrender.so
MNAV_RENDER_LIBRARY=$T/brokenrender.so expect_bad brokenrender "brokenrender.so: cannot open the renderer" -- "$MNAV" observe circle.yaml --agent 0
MNAV_RENDER_LIBRARY=$T/norender.so "$MNAV" run circle.yaml >/dev/null 2>&1 && ok || bad "a run without --out needs the renderer"
# A bad value of a declared entry is refused from the manifest, nothing opened.
LD_DEBUG=libs "$MNAV" run circle.yaml --policy deepmnavigate:noise=9 >/dev/null 2>bn.libs; [ $? -eq 2 ] && ! grep -q "libtorch" bn.libs \
  && ok || bad "deepmnavigate:noise=9 should be refused before libtorch: $(grep -v "^ *[0-9]*:" bn.libs)"
# A broken manifest among the built-ins: one line naming it and the field.
BI=$(dirname "$MNAV")/../lib/mnav/plugins
rm -rf bimods && mkdir bimods && cp "$BI"/* bimods/
sed -i 's/"abi": [0-9]*/"abi": 1/' bimods/baselines.manifest.json
MNAV_BUILTIN_PLUGIN_DIR=$PWD/bimods expect_bad_noout badmanifest "bimods/baselines.manifest.json: abi: plugin ABI version 1" -- "$MNAV" plugins
echo '{"mnav_plugin_manifest": 1, "abi": ' >bimods/baselines.manifest.json
MNAV_BUILTIN_PLUGIN_DIR=$PWD/bimods expect_bad_noout badjson "bimods/baselines.manifest.json: not valid JSON" -- "$MNAV" run circle.yaml
# `mnav plugins --write-manifest` writes what the module registers.
cp "$GOOD/mnav_template_seek.so" bimods/ && "$MNAV" plugins --write-manifest bimods/mnav_template_seek.so \
  && grep -q '"template-seek"' bimods/mnav_template_seek.manifest.json && ok || bad "plugins --write-manifest"
expect_bad_noout writemanifest "not found" -- "$MNAV" plugins --write-manifest bimods/nothing.so

# Bench: the paper-shaped table and the CSV files.
if "$MNAV" bench --policies straight --families circle,corridor --agents 8 --seeds 2 --threads 2 --out b >bench.txt 2>bench.err; then
  grep -q "Success Rate" bench.txt && grep -q "Stuck/Collision Rate" bench.txt && ok || bad "bench table"
  [ "$(wc -l <b/episodes.csv)" -eq 5 ] && ok || bad "bench episodes.csv rows"
  "$MNAV" bench --policies straight --families circle,corridor --agents 8 --seeds 2 --threads 1 >bench1.txt
  cmp -s bench.txt bench1.txt && ok || bad "bench tables depend on --threads"
  [ -s b/time_per_step.png ] && ok || bad "bench time_per_step.png"
else
  bad "bench failed: $(cat bench.err)"
fi

# Videos: one frame per recorded step, the size asked for,
# written whole or not at all; bad requests refused before the run.
if command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null; then
  "$MNAV" run good.yaml --policy straight --out vid --video vid.mp4 --video-size 96 >/dev/null 2>vid.err \
    && [ -s vid.mp4 ] && ok || bad "run --video: $(cat vid.err)"
  frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width,height \
           -of csv=p=0 vid.mp4 2>/dev/null)
  samples=$(tail -n +2 vid/trajectories.csv | cut -d, -f1 | sort -u | wc -l)
  [ "$frames" = "96,96,$samples" ] && ok || bad "video frames '$frames', want 96,96,$samples"
  ls vid.mp4.tmp-* >/dev/null 2>&1 && bad "video temporary left behind" || ok
  expect_bad_noout vidext "--video: 'v.avi': the file name must end in .mp4 or .webm" -- "$MNAV" run good.yaml --video v.avi
  expect_bad_noout vidfps "--fps: must be in [1, 240], got 0" -- "$MNAV" run good.yaml --video v.mp4 --fps 0
  expect_bad_noout vidodd "--video-size: must be an even number" -- "$MNAV" run good.yaml --video v.mp4 --video-size 97
  expect_bad_noout fpsalone "--fps: only with --video FILE" -- "$MNAV" run good.yaml --fps 10
  expect_bad_noout noffmpeg "--video: needs ffmpeg on PATH" -- env PATH=/nonexistent "$MNAV" run good.yaml --video v.mp4
  [ -e v.mp4 ] || [ -e v.avi ] && bad "a refused video left a file" || ok
else
  bad "ffmpeg/ffprobe not installed (./dev setup installs ffmpeg)"
fi

# Every command's --help lists every option the command takes (the list
# comes from the parser itself: an unknown option's error names them all),
# and the top-level help lists them too.
for c in run compare bench scenario observe train; do
  "$MNAV" $c --help >help.txt 2>help.err && [ ! -s help.err ] || { bad "$c --help: $(cat help.err)"; continue; }
  "$MNAV" --help >top.txt
  "$MNAV" $c x --no-such-option >/dev/null 2>opts.err
  opts=$(sed -n 's/.*this command takes: \([^)]*\)).*/\1/p' opts.err)
  [ -n "$opts" ] || { bad "$c: no option list in '$(cat opts.err)'"; continue; }
  for o in $opts; do
    grep -qe "$o" help.txt && ok || bad "$c --help does not list $o"
    grep -qe "$o" top.txt && ok || bad "mnav --help does not list $c's $o"
  done
done
# Variants: one row each, labelled as written; a --param reaches the
# policies that declare it; a variant's own value wins.
if "$MNAV" bench --policies 'straight,straight:speed=0.5' --scenarios good.yaml --seeds 1 --no-progress \
    --out var >var.txt 2>var.err; then
  python3 - var/summary.csv <<'PY' && ok || bad "bench variants: $(cat var/summary.csv)"
import csv, sys
rows = {r["policy"]: r for r in csv.DictReader(open(sys.argv[1]))}
assert set(rows) == {"straight", "straight:speed=0.5"}, rows.keys()
slow = float(rows["straight:speed=0.5"]["average_speed"])
assert 0 < slow <= 0.5 + 1e-9 < float(rows["straight"]["average_speed"]), rows
PY
else
  bad "bench variants failed: $(cat var.err)"
fi
"$MNAV" bench --policies 'orca:time_horizon=1,max_neighbors=3,straight' --param speed=0.5 --param time_horizon=9 \
  --families circle --agents 4 --seeds 1 --no-progress >var2.txt 2>var2.err \
  && grep -q "| orca:time_horizon=1,max_neighbors=3 |" var2.txt && grep -q "| straight |" var2.txt && ok \
  || bad "variant with two parameters and --param: $(cat var2.err)"
"$MNAV" run good.yaml --policy 'straight:speed=0.4' --out slow >slow.txt 2>&1 && python3 - slow/metrics.json <<'PY' && ok || bad "run --policy NAME:K=V: $(cat slow.txt)"
import json, sys
m = json.load(open(sys.argv[1]))
assert 0 < m["average_speed"] <= 0.4 + 1e-9, m
PY
# Your own scenario files in bench: a table each, with its agent count.
if "$MNAV" bench --scenarios good.yaml,room.yaml --policies straight --seeds 2 --no-progress --out bs >bs.txt 2>bs.err; then
  grep -q "^### good$" bs.txt && grep -q "^### room$" bs.txt && ! grep -q "^### circle$" bs.txt && ok || bad "bench --scenarios tables: $(cat bs.txt)"
  python3 - bs/episodes.csv <<'PY' && ok || bad "bench --scenarios episodes: $(cat bs/episodes.csv)"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert sorted((r["family"], r["agents"], r["seed"]) for r in rows) == [("good", "2", "0"), ("good", "2", "1"), ("room", "8", "0"), ("room", "8", "1")], rows
PY
else
  bad "bench --scenarios failed: $(cat bs.err)"
fi
# compare over seeds, with parameters: per policy a directory per seed.
if "$MNAV" compare good.yaml --policies 'straight,straight:speed=0.5' --param speed=0.8 --seeds 2 --seed 4 --out cs >cs.txt 2>cs.err; then
  for d in straight/seed-4 straight/seed-5 straight:speed=0.5/seed-4 straight:speed=0.5/seed-5; do
    [ -s "cs/$d/metrics.json" ] && ok || bad "compare --seeds: no cs/$d/metrics.json"
  done
  grep -q "means over seeds 4..5" cs.txt && ok || bad "compare --seeds header: $(head -1 cs.txt)"
  python3 - cs <<'PY' && ok || bad "compare --param/variant speeds"
import json, sys
fast = json.load(open(sys.argv[1] + "/straight/seed-4/metrics.json"))["average_speed"]
slow = json.load(open(sys.argv[1] + "/straight:speed=0.5/seed-4/metrics.json"))["average_speed"]
assert 0.5 < fast <= 0.8 + 1e-9 and 0 < slow <= 0.5 + 1e-9, (fast, slow)
PY
else
  bad "compare --seeds failed: $(cat cs.err)"
fi
# observe's default map covers the scene: the room's walls fill many cells
# (the old default, 500 m, drew the 12 m room as a dot).
if "$MNAV" observe room.yaml --agent 0 --cells 64 --out obsd >/dev/null 2>obsd.err; then
  python3 - obsd/map.csv <<'PY' && ok || bad "observe default extent: the room does not fill the map"
import sys
rows = [l.strip().split(",") for l in open(sys.argv[1])]
cells = [c for r in rows for c in r]
walls = sum(c == "4" for c in cells)
assert walls > 0.05 * len(cells), walls
# The room's walls ring the scene, 1 m inside the map's edges (64 cells over 14.2 m).
assert any(c == "4" for r in rows[:8] for c in r) and any(c == "4" for r in rows[-8:] for c in r), "walls near the edges"
PY
else
  bad "observe default: $(cat obsd.err)"
fi

# Determinism where it can break: every built-in policy,
# learned ones included, at 1 and 2 threads and repeated, byte for byte
# (episodes.csv without its two wall-time columns; compare's files whole but
# for metrics.json's two wall-time lines, a measurement).
ALL=straight,orca,nh-orca,local-drl,deepmnavigate
for r in 1 2 3; do
  th=$(( r == 1 ? 1 : 2 ))
  "$MNAV" bench --policies $ALL --families circle,room --agents 6 --seeds 2 --threads $th --no-progress \
    --out det$r >/dev/null 2>det.err || bad "determinism bench $r: $(cat det.err)"
  cut -d, -f1-11 det$r/episodes.csv >det$r.csv
  "$MNAV" compare room.yaml --policies $ALL --threads $th --out detc$r >/dev/null 2>det.err || bad "determinism compare $r: $(cat det.err)"
done
cmp -s det1.csv det2.csv && cmp -s det2.csv det3.csv && ok || bad "bench episodes differ between runs or thread counts"
WALL='"wall_seconds"\|"ms_per_step"'
diff -r -I "$WALL" detc1 detc2 >/dev/null && diff -r -I "$WALL" detc2 detc3 >/dev/null && ok || bad "compare outputs differ: $(diff -rq detc1 detc2; diff -rq detc2 detc3)"

# The embedded default comparison.
"$MNAV" compare >cmp.txt 2>&1 && grep -q "| straight |" cmp.txt && ok || bad "compare: $(cat cmp.txt)"

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
