#!/usr/bin/env bash
# The build tree is linked with the install RPATH: every library,
# module and program it builds has a RUNPATH of $ORIGIN-relative entries
# only, none empty (the loader reads an empty entry as the current
# directory, so a padded RUNPATH made it search there for every library).
# Usage: runpath.sh BUILD_DIR
set -euo pipefail
build=$1
checked=0 bad=0
while IFS= read -r -d '' f; do
  head -c 4 "$f" | grep -q $'\x7fELF' || continue
  rp=$(readelf -d "$f" 2>/dev/null | sed -n 's/.*(\(RUNPATH\|RPATH\)).*\[\(.*\)\]/\2/p')
  [ -n "$rp" ] || continue
  checked=$((checked + 1))
  IFS=: read -r -a entries <<<"$rp:"
  if [[ "$rp" == :* || "$rp" == *: || "$rp" == *::* ]]; then
    echo "$f: RUNPATH [$rp] has an empty entry"
    bad=$((bad + 1))
    continue
  fi
  for e in "${entries[@]}"; do
    if [[ "$e" != '$ORIGIN'* ]]; then
      echo "$f: RUNPATH entry '$e' is not relative to \$ORIGIN"
      bad=$((bad + 1))
    fi
  done
done < <(find "$build/bin" "$build/lib" "$build/libexec" "$build/python" -type f \( -name '*.so*' -o -perm -u+x \) -print0 2>/dev/null)
[ "$checked" -gt 5 ] || { echo "only $checked files with a RUNPATH under $build: wrong directory?"; exit 1; }
[ "$bad" -eq 0 ] || exit 1
echo "runpath: $checked files, all \$ORIGIN-relative, no empty entry"
