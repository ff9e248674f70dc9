#!/usr/bin/env bash
# Installs everything the build and the test suite need on Debian 12: the Debian packages below
# and a Python venv inside the tree (.venv) from requirements.txt. Idempotent, and fast when
# everything is already present (it only asks apt and pip when something is missing).
set -euo pipefail
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libopenvdb-dev libopenvdb-tools libtbb-dev libblosc-dev libboost-iostreams-dev zlib1g-dev
  libopenimageio-dev openimageio-tools libopencolorio-dev libopenexr-dev libimath-dev
  libcmocka-dev abigail-tools libcli11-dev nlohmann-json3-dev
  python3-venv python3-dev
  libclang-dev
)

missing=()
for package in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The project's Python environment: always the tree's own venv, never the system's site-packages.
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  echo "install-deps: creating .venv"
  "$PYTHON" -m venv .venv
fi
stamp=.venv/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "install-deps: installing Python requirements"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -r requirements.txt
  echo "$want" > "$stamp"
fi

# The Rust binding's crates (bindgen, pkg-config), fetched once so the tests build offline.
CARGO=$(command -v cargo || echo "$HOME/.cargo/bin/cargo")
if [ -x "$CARGO" ]; then
  (cd bindings/rust && "$CARGO" fetch --locked --quiet)
else
  echo "install-deps: cargo not found: the Rust binding's tests need Rust (rustup)" >&2
fi
