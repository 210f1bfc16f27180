#!/usr/bin/env bash
# The replay page as a file: self-contained (nothing it
# would fetch), at most 5 MB for a 90-robot, 1000-step episode, the same
# bytes for the same run, written by run, compare and bench --out (bench's
# index.html linking every run), and --record-observations refused without
# --out. The browser's view of the page: replay_browser.py.
# usage: replay_page.sh MNAV
set -u
MNAV=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
pass=0 fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# Nothing the page could load from elsewhere.
self_contained() {
  local f=$1 hits
  hits=$(grep -oE 'https?://|src=|@import|<link|url\(' "$f" | sort | uniq -c)
  if [ -n "$hits" ]; then bad "$f is not self-contained: $hits"; else ok; fi
}

# 90 robots, exactly 1000 steps: robot 0 is too slow to arrive, so the
# episode runs to the 100 s time limit.
"$MNAV" scenario circle --agents 90 >c90.yaml || bad "mnav scenario circle"
sed -i -E 's/^time_limit: .*/time_limit: 100/; 0,/^  - \{start:/s//  - {max_speed: 0.01, start:/' c90.yaml
"$MNAV" run c90.yaml --policy orca --out big >big.txt 2>&1 || bad "run c90: $(cat big.txt)"
grep -q "steps 1000 " big.txt && ok || bad "c90 did not run 1000 steps: $(head -1 big.txt)"
size=$(stat -c %s big/replay.html)
[ "$size" -le 5000000 ] && ok || bad "90 robots x 1000 steps: replay.html is $size bytes > 5 MB"
echo "replay.html, 90 robots x 1000 steps: $size bytes"
self_contained big/replay.html
for f in metrics.json trajectories.csv trajectories.png trajectories.svg; do
  [ -s "big/$f" ] && ok || bad "run --out lacks $f"
done

# Deterministic: the same run, the same bytes (with observations too).
"$MNAV" scenario circle --agents 6 >c6.yaml
"$MNAV" run c6.yaml --policy orca --out a >/dev/null && "$MNAV" run c6.yaml --policy orca --out b >/dev/null \
  || bad "run c6"
cmp -s a/replay.html b/replay.html && ok || bad "replay.html differs between two identical runs"
"$MNAV" run c6.yaml --policy orca --record-observations --out oa >/dev/null \
  && "$MNAV" run c6.yaml --policy orca --record-observations --out ob >/dev/null || bad "run --record-observations"
cmp -s oa/replay.html ob/replay.html && ok || bad "replay.html with observations differs between identical runs"
grep -q '"observations":{"beams":512' oa/replay.html && ok || bad "--record-observations: no laser in the page"
grep -q '"observations":null' a/replay.html && ok || bad "without --record-observations the page has observations"
cmp -s a/trajectories.csv oa/trajectories.csv && ok || bad "--record-observations changed the trajectory"
self_contained oa/replay.html

# Bad use: one line naming the flag, exit 2, nothing written.
"$MNAV" run c6.yaml --record-observations >out.txt 2>err.txt
rc=$?
{ [ $rc -eq 2 ] && [ "$(wc -l <err.txt)" -eq 1 ] && grep -q -- "--record-observations" err.txt; } && ok \
  || bad "--record-observations without --out: exit $rc, $(cat err.txt)"
"$MNAV" run c6.yaml --record-observations=1 --out x >out.txt 2>err.txt
rc=$?
{ [ $rc -eq 2 ] && [ ! -e x ]; } && ok || bad "--record-observations=1: exit $rc, $(cat err.txt)"

# compare --out: a page per policy.
"$MNAV" compare c6.yaml --policies orca,straight --out cmp >/dev/null || bad "compare --out"
for p in orca straight; do
  [ -s "cmp/$p/replay.html" ] && ok || bad "compare --out lacks $p/replay.html"
done

# bench --out: every run's page and metrics, linked from index.html.
"$MNAV" bench --policies orca,straight --families circle --agents 4,6 --seeds 2 --threads 2 --no-progress \
  --out bench >/dev/null || bad "bench --out"
[ -s bench/index.html ] && ok || bad "bench --out lacks index.html"
self_contained bench/index.html
links=$(grep -oE 'href="[^"]+"' bench/index.html | sed -E 's/href="(.*)"/\1/')
n=$(echo "$links" | grep -c 'replay.html$')
[ "$n" -eq 8 ] && ok || bad "index.html links $n replays, want 8 (2 policies x 2 counts x 2 seeds)"
for l in $links; do
  [ -s "bench/$l" ] && ok || bad "index.html links $l, which bench did not write"
done
for f in bench/runs/*/*/*/replay.html; do self_contained "$f"; done
# A run's metrics are the run's: bench's episodes.csv row for orca circle-4 seed 0.
grep -q '"success_rate":' bench/runs/orca/circle-4/seed-0/replay.html && ok || bad "no metrics in a bench replay"
j=$(sed -n 's/.*"extra_time": *\([0-9.e+-]*\).*/\1/p' bench/runs/orca/circle-4/seed-0/metrics.json)
e=$(awk -F, '$1=="orca" && $3==4 && $4==0 {print $8}' bench/episodes.csv)
awk -v a="$j" -v b="$e" 'BEGIN { exit !(a != "" && b != "" && (a - b < 1e-5) && (b - a < 1e-5)) }' && ok \
  || bad "bench run metrics.json (extra_time $j) disagrees with episodes.csv ($e)"

echo "replay_page: $pass passed, $fail failed"
[ $fail -eq 0 ]
