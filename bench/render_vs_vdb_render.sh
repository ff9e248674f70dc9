#!/usr/bin/env bash
# Render time of the demo cloud (one directional light, steps 1 and 3 voxels, 1 spp) against
# OpenVDB's vdb_render in the same run, best of RUNS each:
#   1. single scattering as vdb_render computes it (exact shadow rays, fixed steps), 480x270;
#   2. a whole frame with our defaults (create-graph + bake-MSG + render with light caches and
#      adaptive steps) at 960x540, against vdb_render's single scattering alone (issue 15: <= 0.4);
#   3. our render (defaults, caches built) of the cloud at 512^3 against 128^3, 960x540 (<= 3).
# Usage: bench/render_vs_vdb_render.sh [BUILD_DIR] [RUNS]
set -euo pipefail
build=${1:-build}
runs=${2:-5}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
command -v vdb_render >/dev/null || { echo "vdb_render not found (Debian package libopenvdb-tools)"; exit 1; }

vdb_render_time() {  # WIDTH HEIGHT: best of RUNS
  local best=1e30 t
  for _ in $(seq "$runs"); do
    t=$(vdb_render "$out/cloud.vdb" "$out/vdb_render.exr" -res "$1x$2" -translate 0,0.35,4.6 -lookat 0,0,0 \
          -fov 40 -step 1 -shadowstep 3 -absorb 0.1,0.1,0.1 -scatter 1.5,1.5,1.5 -light 0.3,0.3,0,0.7,0.7,0.7 \
          -samples 1 -cpus 0 -v 2>&1 | awk '/ray-tracing/{getline; print $4}')
    best=$(awk -v a="$t" -v b="$best" 'BEGIN{print (a < b) ? a : b}')
  done
  echo "$best"
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.2f", a / b}'; }

ours=$("$build/bench/bench_render" "$out/cloud.vdb" 480 270 "$runs" exact)
theirs=$(vdb_render_time 480 270)
printf 'single scattering, 480x270: lightgraph (exact) %.3f s, vdb_render %.3f s: ratio %s\n' \
  "$ours" "$theirs" "$(ratio "$ours" "$theirs")"

frame=$("$build/bench/bench_render" "$out/cloud.vdb" 960 540 "$runs" frame)
theirs=$(vdb_render_time 960 540)
printf 'whole frame, 960x540: lightgraph (graph + bake + render) %.3f s, vdb_render (single scattering) %.3f s: ratio %s\n' \
  "$frame" "$theirs" "$(ratio "$frame" "$theirs")"
exact=$("$build/bench/bench_render" "$out/cloud.vdb" 960 540 "$runs" exact)
cached=$("$build/bench/bench_render" "$out/cloud.vdb" 960 540 "$runs" cached)
printf 'single scattering, 960x540: exact %.3f s, cached %.3f s: %sx faster\n' "$exact" "$cached" "$(ratio "$exact" "$cached")"

big=$("$build/bench/bench_render" "$out/cloud512.vdb" 960 540 "$runs" cached 512)
printf 'render at 512^3 / at 128^3, 960x540 (defaults): %.3f s / %.3f s = %s\n' "$big" "$cached" "$(ratio "$big" "$cached")"
