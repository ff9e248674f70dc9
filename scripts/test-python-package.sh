#!/usr/bin/env bash
# The Python package as a new user gets it: a clean copy of the tree (its tracked and unignored
# files, no build), `pip install ./bindings/python[test]` into a fresh venv, which builds
# liblightgraph through CMake and ships it inside the package; then a small render through it
# from outside the tree with no library path set, and the binding's own test suite there.
# Called by ctest (test_python_package) with the build directory; pip's cache and ccache (paths
# relative to the tree, see CMakeLists.txt) keep the rebuild short after the first run.
set -euo pipefail
TREE=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=$(cd "${1:-$TREE/build}" && pwd)
WORK="$BUILD_DIR/packaging"
rm -rf "$WORK"
mkdir -p "$WORK/tree" "$WORK/run"

"$TREE/scripts/copy-tree.sh" "$WORK/tree"

# The interpreter the project's venv was made from, so wheels from pip's cache fit.
PYTHON=$("$TREE/.venv/bin/python" -c "import sys; print(sys._base_executable)")
"$PYTHON" -m venv "$WORK/venv"
VENV_PY="$WORK/venv/bin/python"
unset LIGHTGRAPH_DIR LIGHTGRAPH_PKG_CONFIG LD_LIBRARY_PATH PYTHONPATH
# The CMake build directory one level below the copy's top, as build/ is below the tree's: the
# compiler sees the same relative paths, so ccache serves the objects `make build` compiled.
export SKBUILD_BUILD_DIR="$WORK/tree/build-wheel"
# ... and the same compilers (scikit-build-core would take Python's own, another ccache key).
cached() { sed -n "s/^$1:[A-Z]*=//p" "$BUILD_DIR/CMakeCache.txt"; }
CC=$(cached CMAKE_C_COMPILER) CXX=$(cached CMAKE_CXX_COMPILER)
export CC CXX
PIP=("$VENV_PY" -m pip --disable-pip-version-check)
# The wheel (kept for the Blender extension's test), then the install exactly as the README says
# it; the second build reuses the first's build directory.
"${PIP[@]}" wheel -q --no-deps -w "$WORK/wheels" "$WORK/tree/bindings/python"
"${PIP[@]}" install -q "$WORK/tree/bindings/python[test]"

cd "$WORK/run"
"$VENV_PY" - <<'EOF'
import os
from pathlib import Path
import subprocess

import numpy as np
import lightgraph as lg

package = Path(lg.__file__).parent
assert "site-packages" in package.parts, f"lightgraph imported from {package}, not the venv"
bundled = package / "liblightgraph.so.0"
assert bundled.is_file(), f"{bundled} is missing: the wheel must ship the library"
extension = next(package.glob("_ffi.*.so"))
dynamic = subprocess.run(["readelf", "-d", str(extension)], check=True, capture_output=True, text=True).stdout
assert "[$ORIGIN]" in dynamic, f"the extension's run path is not $ORIGIN:\n{dynamic}"
# The loaded library is the bundled one, not a build tree's or a system install's.
maps = Path("/proc/self/maps").read_text()
loaded = {line.split()[-1] for line in maps.splitlines() if "liblightgraph" in line}
assert loaded == {str(bundled.resolve())}, loaded

scene = lg.Scene(lg.Volume.procedural("cloud", resolution=24), [lg.DistantLight(intensity=3)])
camera = lg.Camera(position=(0, 0, 4), look_at=(0, 0, 0), fov=40)
msg = lg.Msg.bake(lg.Graph(scene, iterations=2, seed=3))
images = lg.render(scene, camera, 32, 24, aovs=("beauty", "multiple"), msg=msg, samples=1)
lg.write_image("package.exr", images)
beauty, multiple = images["beauty"], images["multiple"]
assert np.isfinite(beauty).all() and beauty[..., :3].max() > 0, "empty or non-finite render"
assert multiple.max() > 0, "no multiple scattering in the render"
assert Path("package.exr").stat().st_size > 0
# EXRs need no OpenImageIO; a PNG loads the package's own plugin, beside the library.
def mapped(name):
    return {line.split()[-1] for line in Path("/proc/self/maps").read_text().splitlines() if name in line}
assert not mapped("libOpenImageIO"), "writing an EXR loaded OpenImageIO"
lg.write_image("package.png", images)
assert mapped("lightgraph_oiio") == {str((package / "lightgraph_oiio.so").resolve())}, mapped("lightgraph_oiio")
assert Path("package.png").stat().st_size > 0
print(f"lightgraph {lg.__version__} from {package}: rendered 32x24, beauty mean {beauty[..., :3].mean():.4f}")
EOF

# The binding's suite, against the installed package (run from its directory, as in the tree).
cd "$WORK/tree/bindings/python/tests"
exec "$VENV_PY" -m pytest -q -p no:cacheprovider .
