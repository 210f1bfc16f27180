#!/usr/bin/env bash
# The replay page's size and load time (BENCHMARKS.md, "Replay page"):
# a 90-robot, 1000-step episode (circle-90, robot 0 too slow to arrive, so
# the run lasts the 100 s time limit), written by `mnav run --out` with and
# without --record-observations, loaded ROUNDS times each in headless
# Chromium. Prints the file sizes and the medians of the page's own marks:
# ready = performance.now() when the data is decoded and the first frame
# drawn, load = the navigation's loadEventEnd.
# usage: benchmarks/replay_load.sh MNAV [POLICY] [ROUNDS]
set -eu
MNAV=$1 POLICY=${2:-deepmnavigate} ROUNDS=${3:-7}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$MNAV" scenario circle --agents 90 >"$T/c90.yaml"
sed -i -E 's/^time_limit: .*/time_limit: 100/; 0,/^  - \{start:/s//  - {max_speed: 0.01, start:/' "$T/c90.yaml"
"$MNAV" run "$T/c90.yaml" --policy "$POLICY" --out "$T/plain" | head -1
"$MNAV" run "$T/c90.yaml" --policy "$POLICY" --out "$T/obs" --record-observations >/dev/null
median() { sort -n | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
for run in plain obs; do
  page="$T/$run/replay.html"
  : >"$T/ready" ; : >"$T/load"
  for _ in $(seq "$ROUNDS"); do
    body=$(chromium --headless --disable-gpu --no-sandbox --window-size=1280,900 --dump-dom "file://$page" 2>/dev/null |
           grep -o '<body[^>]*>')
    echo "$body" | sed -n 's/.*data-ready-ms="\([0-9.]*\)".*/\1/p' >>"$T/ready"
    echo "$body" | sed -n 's/.*data-load-ms="\([0-9.]*\)".*/\1/p' >>"$T/load"
  done
  printf '%-6s %10d bytes  ready %6s ms  load %6s ms  (medians of %d)\n' "$run" "$(stat -c %s "$page")" \
    "$(median <"$T/ready")" "$(median <"$T/load")" "$ROUNDS"
done
