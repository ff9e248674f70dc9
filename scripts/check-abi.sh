#!/usr/bin/env bash
# The ABI guard of liblightgraph: fails when the built library is not what the public API
# promises. Checks that
#   - only lg_* functions are exported, under the version node LIGHTGRAPH_0,
#   - the SONAME is liblightgraph.so.<LG_VERSION_MAJOR>,
#   - abidiff finds no incompatible change against the committed baseline abi/<SONAME>.abi.
# An intended break bumps LG_VERSION_MAJOR (and so the SONAME) and the baseline together:
#   scripts/check-abi.sh BUILD_DIR --update   rewrites the baseline from the built library.
# Usage: scripts/check-abi.sh BUILD_DIR [--update]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
lib="$1/liblightgraph.so"
[ -f "$lib" ] || { echo "check-abi: $lib not found"; exit 1; }

major=$(sed -n 's/^#define LG_VERSION_MAJOR \([0-9]*\).*/\1/p' "$root/include/lightgraph.h")
soname=$(objdump -p "$lib" | awk '/SONAME/ {print $2}')
if [ "$soname" != "liblightgraph.so.$major" ]; then
  echo "check-abi: SONAME is '$soname', expected liblightgraph.so.$major"; exit 1
fi

exported=$(nm -D --defined-only "$lib" | awk '$2 ~ /^[TDBRVW]$/ {print $3}')
stray=$(echo "$exported" | grep -v '^lg_' | grep -v '^LIGHTGRAPH_' || true)
if [ -n "$stray" ]; then
  echo "check-abi: symbols outside lg_* are exported:"; echo "$stray" | head -20; exit 1
fi
echo "check-abi: $(echo "$exported" | grep -c '^lg_') lg_* symbols exported, SONAME $soname"

baseline="$root/abi/$soname.abi"
dump() { abidw --headers-dir "$root/include" --drop-private-types --no-corpus-path --no-comp-dir-path --short-locs "$lib"; }
if [ "${2:-}" = "--update" ]; then
  dump > "$baseline"; echo "check-abi: wrote $baseline"; exit 0
fi
[ -f "$baseline" ] || { echo "check-abi: no baseline $baseline (run with --update for a new major version)"; exit 1; }
set +e
report=$(abidiff "$baseline" "$lib" --headers-dir2 "$root/include" --drop-private-types --no-added-syms 2>&1)
status=$?
set -e
# abidiff's exit status is a bit field: 1/2 = errors, 4 = ABI change, 8 = incompatible change.
# Added functions are not reported (--no-added-syms); any change to what existed — a removed
# function, a changed signature, a struct that grew — breaks callers built against it.
if [ $((status & 3)) -ne 0 ]; then echo "check-abi: abidiff failed:"; echo "$report"; exit 1; fi
if [ $((status & 12)) -ne 0 ]; then
  echo "check-abi: the ABI changed against $baseline:"; echo "$report"; exit 1
fi
echo "check-abi: compatible with $baseline"
