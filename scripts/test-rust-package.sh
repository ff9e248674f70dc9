#!/usr/bin/env bash
# The Rust crates as a new user gets them: `cargo test` in bindings/rust of a clean copy of the
# tree (its tracked and unignored files, no build) with no LIGHTGRAPH_DIR, so lightgraph-sys's
# default `bundled` feature builds liblightgraph from the copy through CMake.
# Called by ctest (test_rust_package) with the build directory; ccache keeps it short.
set -euo pipefail
TREE=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=$(cd "${1:-$TREE/build}" && pwd)
WORK="$BUILD_DIR/packaging-rust"
rm -rf "$WORK"
mkdir -p "$WORK"
"$TREE/scripts/copy-tree.sh" "$WORK"

export PATH="$PATH:$HOME/.cargo/bin"
command -v cargo > /dev/null || { echo "test-rust-package: cargo not found (install Rust with rustup)" >&2; exit 1; }
unset LIGHTGRAPH_DIR LIGHTGRAPH_BUNDLED LD_LIBRARY_PATH CARGO_TARGET_DIR
if pkg-config --exists lightgraph; then
  # An installed library would be taken first; this test is of the build from the tree.
  echo "test-rust-package: pkg-config finds an installed lightgraph; forcing the bundled build"
  export LIGHTGRAPH_BUNDLED=1
fi
cd "$WORK/bindings/rust"
cargo test --locked --quiet
# The library the tests ran against is the one built from the copy.
built=$(find target -path "*lightgraph-sys-*/out/lib/liblightgraph.so.0" | head -n 1)
[ -n "$built" ] || { echo "test-rust-package: no bundled liblightgraph under target/" >&2; exit 1; }
echo "test-rust-package: cargo test passed against $built"
