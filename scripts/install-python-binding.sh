#!/usr/bin/env bash
# Installs the Python binding into the project's venv, linked against the library in BUILD_DIR
# (a ctest fixture of the Python and reference tests): only the cffi extension is compiled.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=$(cd "${1:-build}" && pwd)
# No build isolation: scikit-build-core and cffi come from requirements.txt, so no download here.
if ! output=$(LIGHTGRAPH_DIR="$BUILD_DIR" .venv/bin/python -m pip install -q --no-build-isolation --no-deps \
    --force-reinstall ./bindings/python 2>&1); then
  echo "$output" >&2
  exit 1
fi
[ -z "$output" ] || echo "$output"
.venv/bin/python -c "import lightgraph; print('lightgraph', lightgraph.__version__, 'installed')"
