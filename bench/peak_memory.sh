#!/usr/bin/env bash
# Peak resident memory of whole frames of the original's kind of command line, ours
# (`lightgraph render` in legacy mode) against the original LightGraph in the same run
# (issue 15: ours <= the original's). The lines are ../shared/data/original's two, and the plume's
# with a third sun at 480x270. Also the CLI doing nothing (`lightgraph params`): the libraries'
# own share. Peak RSS is %M of GNU time; wall seconds beside it (one run each).
# usage: bench/peak_memory.sh [BUILD_DIR] [ORIGINAL_MAIN]
#   ORIGINAL_MAIN: the original's binary (bench/legacy/build_original.sh builds it); without it
#   only our figures are printed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(realpath "${1:-build}")
original=${2:-}
data=$(realpath "$root/../shared/data")
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

peak() {  # COMMAND...: "<peak MB> <seconds>"
  /usr/bin/time -f "%M %e" -o "$out/time" "$@" >/dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
  awk '{printf "%.1f %.2f", $1 / 1024, $2}' "$out/time"
}

line_of() {  # NAME: the original's line with absolute paths and the EXR in $out
  case "$1" in
    plume) sed "s#\.\./shared/data#$data#" "$data/original/plume_f050.line" ;;
    fire) sed "s#\.\./shared/data#$data#" "$data/original/fire_f040.line" ;;
    plume_three_suns)
      sed -e "s#\.\./shared/data#$data#" -e 's/-resWidth 320 -resHeight 240/-resWidth 480 -resHeight 270/' \
          -e 's#-ptsPerKernel#-light dir:0:0.3,0.3,0.35:0.35:-30,150,0 -ptsPerKernel#' "$data/original/plume_f050.line" ;;
  esac | sed -e "s#-exrOut [^ ]*##" -e "s#\$# -exrOut $out/frame.exr#"
}

read -r idle _ <<< "$(peak "$build/examples/lightgraph" params)"
printf 'lightgraph params (libraries loaded, nothing done): %s MB\n' "$idle"
printf '| line | ours MB | ours s |%s\n' "${original:+ original MB | original s | ours / original |}"
for name in plume fire plume_three_suns; do
  # shellcheck disable=SC2046  # the line is the original's whole argument list
  read -r mb s <<< "$(peak "$build/examples/lightgraph" render $(line_of "$name"))"
  if [ -n "$original" ]; then
    read -r omb os <<< "$(cd "$out" && peak "$original" $(line_of "$name"))"
    printf '| %s | %s | %s | %s | %s | %.2f |\n' "$name" "$mb" "$s" "$omb" "$os" "$(awk -v a="$mb" -v b="$omb" 'BEGIN{print a / b}')"
  else
    printf '| %s | %s | %s |\n' "$name" "$mb" "$s"
  fi
done
