#!/usr/bin/env bash
# Renders the example scenes (physical defaults, multiple scattering on, 120x90, 1 sample) with two
# builds and says, per scene, whether every EXR layer is bit for bit the same: how a change that
# must not move physical mode (a new opt-in parameter, a refactor) shows it did not.
# Usage: bench/bit_identity.sh BASE_BUILD_DIR NEW_BUILD_DIR   (e.g. a worktree's build, and build)
set -euo pipefail
cd "$(dirname "$0")/.."
base=$(cd "$1" && pwd) new=$(cd "$2" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for scene in cloud plume fire cloud_backlit; do
  for side in base new; do
    dir=$base; [ "$side" = new ] && dir=$new
    LD_LIBRARY_PATH=$dir OCIO= "$dir/examples/lightgraph" render "examples/scenes/$scene.json" \
      --set render.width=120 --set render.height=90 --set render.samples=1 -o "$out/${scene}_$side.exr" -q
  done
done
.venv/bin/python - "$out" <<'PY'
import sys
import numpy as np
import OpenEXR
out = sys.argv[1]
for scene in ["cloud", "plume", "fire", "cloud_backlit"]:
    a = OpenEXR.File(f"{out}/{scene}_base.exr").channels()
    b = OpenEXR.File(f"{out}/{scene}_new.exr").channels()
    same = sorted(a) == sorted(b) and all(np.array_equal(a[k].pixels, b[k].pixels) for k in a)
    print(f"{scene}: {'bit-identical' if same else 'DIFFERENT'} ({', '.join(sorted(a))})")
PY
