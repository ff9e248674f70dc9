#!/usr/bin/env bash
# Per-stage timings of multiple scattering (markdown table) and Dijkstra against Floyd-Warshall
# on a real graph of the demo cloud, in the same run.
# Usage: bench/multiple_scattering.sh [BUILD_DIR] [DATA_DIR]
set -euo pipefail
build=${1:-build}
data=${2:-$(cd "$(dirname "$0")/../.." && pwd)/shared/data}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$build/bench/bench_multiple" "$data" "$out"
echo
"$build/bench/bench_paths" "$out/cloud_graph.ply"
