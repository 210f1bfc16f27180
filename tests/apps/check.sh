#!/usr/bin/env bash
# mnav check: a scenario's warnings, found without running it, against a
# hand-made scene whose problems are known. A box room with a wall gap of
# 0.2 m (narrower than a 0.24 m robot), a robot whose goal lies outside the
# room (no path reaches it), two robots with the same goal, one whose goal
# is 0.1 m from another's, and a block inside a wall (one solid, no
# passage: no warning); and the benchmark families, which have none.
# usage: check.sh MNAV
set -eu
MNAV=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

cat >bad.yaml <<'Y'
name: "checked"
robot: {radius: 0.12, max_speed: 1, max_angular: 1, kinematics: differential}
agents:
  - {start: [-3, -2, 0], goal: [3, -2]}
  - {start: [-3, 0, 0], goal: [6, 0]}
  - {start: [-3, 1, 0], goal: [3, 1]}
  - {start: [-3, 2, 0], goal: [3, 1]}
  - {start: [-2, 2, 0], goal: [3.1, 2]}
  - {start: [-2, 3, 0], goal: [3, 2]}
obstacles:
  - [[-5, -5], [5, -5], [5, -4.8], [-5, -4.8]]
  - [[-5, 4.8], [5, 4.8], [5, 5], [-5, 5]]
  - [[-5, -4.8], [-4.8, -4.8], [-4.8, 4.8], [-5, 4.8]]
  - [[4.8, -4.8], [5, -4.8], [5, 4.8], [4.8, 4.8]]
  - [[0, -4.8], [0.2, -4.8], [0.2, -3.1], [0, -3.1]]
  - [[0, -2.9], [0.2, -2.9], [0.2, -2.5], [0, -2.5]]
  - [[-4, -4.95], [-3.9, -4.95], [-3.9, -4.85], [-4, -4.85]]
Y
set +e
"$MNAV" check bad.yaml --out bad.png >out.txt 2>err.txt
rc=$?
"$MNAV" check bad.yaml --strict >/dev/null 2>&1
strict=$?
set -e
[ $rc -eq 0 ] || bad "check exit $rc: $(cat err.txt)"
[ $strict -eq 1 ] || bad "--strict with warnings: exit $strict, want 1"
grep -q "warning: bad.yaml: agents\[1\].goal: no path" out.txt || bad "unreachable goal: $(cat out.txt)"
grep -q "warning: bad.yaml: agents\[3\].goal: the same goal as agents\[2\]" out.txt || bad "shared goal: $(cat out.txt)"
grep -q "warning: bad.yaml: agents\[5\].goal: goal 0.1 m from agents\[4\]" out.txt || bad "close goals: $(cat out.txt)"
grep -q "warning: bad.yaml: obstacles\[5\]: a gap of 0.2 m to obstacles\[4\]" out.txt || bad "narrow passage: $(cat out.txt)"
[ "$(grep -c '^warning:' out.txt)" -eq 4 ] || bad "want exactly 4 warnings: $(cat out.txt)"
grep -q "^4 warnings$" out.txt || bad "count line: $(cat out.txt)"
[ -s bad.png ] && [ "$(head -c 4 bad.png | tail -c 3)" = "PNG" ] || bad "no PNG drawing"
"$MNAV" check bad.yaml --out bad.svg >/dev/null && grep -q "<svg" bad.svg || bad "no SVG drawing"

# The benchmark families draw no warning, and --strict passes on them.
for f in circle corridor room random evacuation; do
  "$MNAV" scenario $f --agents 8 --seed 1 >$f.yaml
  "$MNAV" check $f.yaml --strict >$f.txt || bad "$f: $(cat $f.txt)"
done

# Errors stay errors: exit 2, one line naming the file, the field and the
# line; nothing drawn.
printf 'agents:\n  - {start: [0, 0, 0], goal: [1, 1]}\nobstacles:\n  - [[0, 0], [1, 0]]\n' >broken.yaml
set +e
"$MNAV" check broken.yaml --out broken.png >/dev/null 2>err.txt
rc=$?
set -e
[ $rc -eq 2 ] || bad "broken scenario: exit $rc, want 2"
[ "$(wc -l <err.txt)" -eq 1 ] && grep -q "broken.yaml" err.txt && grep -q "obstacles\[0\]" err.txt && grep -q "(line 4)" err.txt \
  || bad "broken scenario message: $(cat err.txt)"
[ ! -e broken.png ] || bad "a drawing was left for a broken scenario"
set +e
"$MNAV" check bad.yaml --out bad.gif >/dev/null 2>err.txt
rc=$?
set -e
[ $rc -eq 2 ] && grep -q -- "--out" err.txt || bad "--out bad.gif: exit $rc: $(cat err.txt)"

if [ $fails -ne 0 ]; then
  echo "$fails failed"
  exit 1
fi
echo "check: all passed"
