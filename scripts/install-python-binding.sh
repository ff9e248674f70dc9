#!/usr/bin/env bash
# Installs the Python binding into the project's venv, built against the library in BUILD_DIR
# (a ctest fixture of the Python and reference tests).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=$(cd "${1:-build}" && pwd)
# No build isolation: setuptools and cffi come from requirements.txt, so no download here.
# A fresh extension every time: setuptools would otherwise reuse an earlier build's object,
# linked against whichever library directory that build was given.
rm -rf bindings/python/build
# setuptools' deprecation chatter is dropped from the output, never pip's exit status.
if ! output=$(LIGHTGRAPH_BUILD_DIR="$BUILD_DIR" .venv/bin/python -m pip install -q --no-build-isolation --no-deps \
    --force-reinstall ./bindings/python 2>&1); then
  echo "$output" >&2
  exit 1
fi
echo "$output" | grep -v -i "warn\|beta\|^ *\*\|^ *!!\|^ *$" || true
.venv/bin/python -c "import lightgraph; print('lightgraph', lightgraph.__version__, 'installed')"
