#!/usr/bin/env bash
# What a stopped or failed run leaves behind (docs/reliability.md, "Signals
# and failed outputs"): SIGTERM or SIGINT during `run --video --out` leaves
# no temporary file, no output under a final name and no encoder running;
# an encoder that exits 0 on a broken file (a full disk) is caught by its
# error log and by the container check; a directory that cannot be written
# is named.
# usage: interrupt.sh MNAV
set -u
MNAV=$1
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
. "$HERE/contract_lib.sh"

"$MNAV" scenario circle --agents 40 >c.yaml
printf 'agents:\n  - {start: [0, 0, 0], goal: [1, 0]}\n' >short.yaml

leftovers() { find . -name '*.tmp-*' | sort; }

# ---- signals ----------------------------------------------------------------
for sig in TERM INT; do
  rm -rf v.mp4 o
  "$MNAV" run c.yaml --policy orca --video v.mp4 --out o >/dev/null 2>sig.err &
  pid=$!
  # Wait for the encode: the video's temporary exists once frames are piped.
  for _ in $(seq 1 600); do
    [ -n "$(ls v.mp4.tmp-* 2>/dev/null)" ] && break
    sleep 0.05
  done
  [ -n "$(ls v.mp4.tmp-* 2>/dev/null)" ] || { bad "SIG$sig: the encode never started"; kill -9 $pid; wait $pid; continue; }
  enc=$(pgrep -f "v.mp4.tmp-$pid" | head -1)
  kill -$sig $pid
  wait $pid
  rc=$?
  want=$([ $sig = TERM ] && echo 143 || echo 130)
  [ $rc -eq $want ] && ok || bad "SIG$sig: exit $rc, want $want ($(cat sig.err))"
  grep -q "stopped by SIG$sig; its temporary files were removed" sig.err && ok || bad "SIG$sig: stderr: $(cat sig.err)"
  [ -z "$(leftovers)" ] && ok || bad "SIG$sig: temporaries left: $(leftovers)"
  [ ! -e v.mp4 ] && [ ! -e o ] && ok || bad "SIG$sig: an output was left under its final name"
  sleep 0.2
  if [ -n "$enc" ] && kill -0 "$enc" 2>/dev/null; then bad "SIG$sig: the encoder ($enc) is still running"; else ok; fi
done

# A run that writes nothing: nothing was half-written, and the line says so
# rather than that temporaries were removed.
"$MNAV" bench --policies orca --families circle --seeds 200 --threads 1 --no-progress >/dev/null 2>sig.err &
pid=$!
sleep 1
kill -TERM $pid
wait $pid
rc=$?
[ $rc -eq 143 ] && ok || bad "bench SIGTERM: exit $rc, want 143 ($(cat sig.err))"
grep -q "stopped by SIGTERM; no output was left half-written" sig.err && ok || bad "bench SIGTERM: stderr: $(cat sig.err)"

# ---- encoders that exit 0 on a broken file ----------------------------------
mkdir -p fake
# $1: what the fake ffmpeg does; it reads every frame first, as ffmpeg does.
fake_ffmpeg() {
  cat >fake/ffmpeg <<EOF
#!/usr/bin/env bash
cat >/dev/null
out="\${@: -1}"
python3 - "\$out" <<'PY'
import struct, sys
def box(t, body=b""): return struct.pack(">I", 8 + len(body)) + t + body
mode = "$1"
data = box(b"ftyp", b"isom\0\0\2\0")
if mode == "complete": data += box(b"mdat", b"\0" * 64) + box(b"moov", b"\0" * 16)
if mode == "truncated": data += struct.pack(">I", 4096) + b"mdat" + b"\0" * 64
if mode == "nomoov": data += box(b"mdat", b"\0" * 64)
open(sys.argv[1], "wb").write(data)
PY
[ "$1" = trailer ] && echo "[out#0/mp4] Error writing trailer: No space left on device" >&2
exit 0
EOF
  chmod +x fake/ffmpeg
}
for mode in trailer truncated nomoov; do
  fake_ffmpeg $mode
  case $mode in
    trailer) want="v.mp4: --video: ffmpeg reported an error: [out#0/mp4] Error writing trailer: No space left on device" ;;
    truncated) want="v.mp4: --video: the encoded video is truncated (box 'mdat' runs past the end of the file)" ;;
    nomoov) want="v.mp4: --video: the encoded video is incomplete: no 'moov' index" ;;
  esac
  expect_bad "fake-$mode" "$want" -- env PATH="$T/fake:$PATH" "$MNAV" run short.yaml --policy straight --video v.mp4
  [ -z "$(leftovers)" ] && [ ! -e v.mp4 ] && ok || bad "fake-$mode: left $(leftovers) $(ls v.mp4 2>/dev/null)"
done
fake_ffmpeg complete
env PATH="$T/fake:$PATH" "$MNAV" run short.yaml --policy straight --video v.mp4 --out good >/dev/null 2>good.err \
  && [ -s v.mp4 ] && [ -f good/metrics.json ] && [ -z "$(leftovers)" ] && ok || bad "fake-complete: $(cat good.err)"

# ---- a directory the video cannot be written to ------------------------------
expect_bad procdir "--video: cannot create the video's temporary file" -- "$MNAV" run short.yaml --policy straight --video /proc/v.mp4

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
