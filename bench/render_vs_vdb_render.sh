#!/usr/bin/env bash
# Single-scattering render time of the demo cloud (128^3, 480x270, 1 spp, one directional
# light, steps 1 and 3 voxels), ours against OpenVDB's vdb_render in the same run. Prints both
# (best of RUNS) and the ratio ours / vdb_render; the target is <= 1.0.
# Usage: bench/render_vs_vdb_render.sh [BUILD_DIR] [RUNS]
set -euo pipefail
build=${1:-build}
runs=${2:-5}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
command -v vdb_render >/dev/null || { echo "vdb_render not found (Debian package libopenvdb-tools)"; exit 1; }

ours=$("$build/bench/bench_render" "$out/cloud.vdb" 480 270 "$runs")
theirs=1e30
for _ in $(seq "$runs"); do
  t=$(vdb_render "$out/cloud.vdb" "$out/vdb_render.exr" -res 480x270 -translate 0,0.35,4.6 -lookat 0,0,0 \
        -fov 40 -step 1 -shadowstep 3 -absorb 0.1,0.1,0.1 -scatter 1.5,1.5,1.5 -light 0.3,0.3,0,0.7,0.7,0.7 \
        -samples 1 -cpus 0 -v 2>&1 | awk '/ray-tracing/{getline; print $4}')
  theirs=$(awk -v a="$t" -v b="$theirs" 'BEGIN{print (a < b) ? a : b}')
done
printf 'lightgraph single scattering: %.3f s\nvdb_render:                   %.3f s\nratio lightgraph / vdb_render: %.2f\n' \
  "$ours" "$theirs" "$(awk -v a="$ours" -v b="$theirs" 'BEGIN{print a / b}')"
