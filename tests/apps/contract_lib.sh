# Shared by the command-line contract scripts (sourced after T is set and
# the script has cd'ed into it): the tally and the bad-input checks.
pass=0 fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect_bad NAME EXPECTED_SUBSTRING -- COMMAND...  (adds --out DIR): exit
# 2, one line on stderr containing the substring, no output left behind.
expect_bad() {
  local name=$1 want=$2; shift 3
  local out="$T/out-$name"
  "$@" --out "$out" >"$T/stdout" 2>"$T/stderr" </dev/null
  local rc=$? lines
  lines=$(wc -l <"$T/stderr")
  if [ $rc -ne 2 ]; then bad "$name: exit $rc, want 2 ($(head -c 300 "$T/stderr"))"; return; fi
  if [ "$lines" -ne 1 ]; then bad "$name: $lines lines on stderr, want 1"; cat "$T/stderr"; return; fi
  if ! grep -qF -- "$want" "$T/stderr"; then bad "$name: stderr lacks '$want': $(cat "$T/stderr")"; return; fi
  if [ -e "$out" ]; then bad "$name: output $out left behind"; return; fi
  ok
}
# Same without --out (for commands that take none).
expect_bad_noout() {
  local name=$1 want=$2; shift 3
  "$@" >"$T/stdout" 2>"$T/stderr" </dev/null
  local rc=$? lines
  lines=$(wc -l <"$T/stderr")
  if [ $rc -ne 2 ]; then bad "$name: exit $rc, want 2 ($(head -c 300 "$T/stderr"))"; return; fi
  if [ "$lines" -ne 1 ]; then bad "$name: $lines lines on stderr, want 1"; cat "$T/stderr"; return; fi
  if ! grep -qF -- "$want" "$T/stderr"; then bad "$name: stderr lacks '$want': $(cat "$T/stderr")"; return; fi
  ok
}
