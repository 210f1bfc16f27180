#!/usr/bin/env bash
# A build without the learned policies (-DMNAV_SKIP_MODULES=policies; issue
# 11 item 3): the tool builds, lists and runs the baselines, and refuses
# what needs the policies with one line and exit 2.
# Usage: skip_modules.sh BUILD_DIR (configured and built by `./dev test --skip-policies`)
set -uo pipefail
cd "$(dirname "$0")/../.."
mnav=$1/bin/mnav
fail=0
check() {  # NAME EXPECTED_RC PATTERN -- CMD...
  local name=$1 rc=$2 pat=$3
  shift 4
  local out
  out=$("$@" 2>&1)
  local got=$?
  if [ "$got" -ne "$rc" ] || ! grep -qE "$pat" <<<"$out"; then
    echo "FAIL $name: exit $got (want $rc), output:"
    echo "$out" | head -5
    fail=1
  else
    echo "ok   $name"
  fi
}
[ -x "$mnav" ] || { echo "no $mnav"; exit 1; }
list=$("$mnav" plugins 2>&1) || { echo "FAIL plugins: $list"; exit 1; }
for p in straight orca nh-orca; do
  grep -qE "^  $p " <<<"$list" || { echo "FAIL plugins: no $p"; fail=1; }
done
if grep -qE "^  (local-drl|deepmnavigate) " <<<"$list"; then
  echo "FAIL plugins: lists a learned policy"
  fail=1
fi
[ -e "$1/lib/mnav/plugins/learned.so" ] && { echo "FAIL: learned.so was built"; fail=1; }
check "run orca" 0 "success rate" -- "$mnav" run scenarios/default.yaml --policy orca
check "run local-drl refused" 2 "^mnav: error: .*local-drl" -- "$mnav" run scenarios/default.yaml --policy local-drl
check "train refused" 2 "without the policies module" -- "$mnav" train /dev/null --out /tmp/mnav-skip-train
n=$("$mnav" run scenarios/default.yaml --policy local-drl 2>&1 | wc -l)
[ "$n" -eq 1 ] || { echo "FAIL: the refusal is $n lines"; fail=1; }
exit $fail
