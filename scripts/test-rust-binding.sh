#!/usr/bin/env bash
# Stages an install of the library from BUILD_DIR and runs the Rust binding's cargo tests
# against it, found through pkg-config as a user's build would find an installed library.
# Called by ctest (test_rust_binding) with the build directory.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=$(cd "${1:-build}" && pwd)
STAGE="$BUILD_DIR/stage"
cmake --install "$BUILD_DIR" --prefix "$STAGE" > /dev/null
export PATH="$PATH:$HOME/.cargo/bin"
command -v cargo > /dev/null || { echo "test-rust-binding: cargo not found (install Rust with rustup)" >&2; exit 1; }
export PKG_CONFIG_PATH="$STAGE/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
# cargo adds only target-directory search paths to the loader path; the staged library is outside.
export LD_LIBRARY_PATH="$STAGE/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export CARGO_TARGET_DIR="$BUILD_DIR/cargo"
cd bindings/rust
exec cargo test --locked --quiet
