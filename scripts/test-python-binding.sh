#!/usr/bin/env bash
# Installs the Python binding into the project's venv, built against the library in BUILD_DIR,
# and runs its pytest suite. Called by ctest (test_python_binding) with the build directory.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=$(cd "${1:-build}" && pwd)
# No build isolation: setuptools and cffi come from requirements.txt, so no download here.
LIGHTGRAPH_BUILD_DIR="$BUILD_DIR" .venv/bin/python -m pip install -q --no-build-isolation --no-deps \
  --force-reinstall ./bindings/python
# Run from the tests' directory so that `import lightgraph` is the installed package.
cd bindings/python/tests
exec ../../../.venv/bin/python -m pytest -q -p no:cacheprovider .
