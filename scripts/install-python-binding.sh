#!/usr/bin/env bash
# Installs the Python binding into the project's venv, built against the library in BUILD_DIR
# (a ctest fixture of the Python and reference tests).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=$(cd "${1:-build}" && pwd)
# No build isolation: setuptools and cffi come from requirements.txt, so no download here.
LIGHTGRAPH_BUILD_DIR="$BUILD_DIR" .venv/bin/python -m pip install -q --no-build-isolation --no-deps \
  --force-reinstall ./bindings/python 2>&1 | grep -v -i "warn\|beta" || true
.venv/bin/python -c "import lightgraph; print('lightgraph', lightgraph.__version__, 'installed')"
