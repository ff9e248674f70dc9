#!/usr/bin/env bash
# Builds oneTBB with ThreadSanitizer into build-tsan/tbb, from Debian's source of the very
# version the system has (libtbb-dev), checked against Debian's checksum. TSan only sees the
# synchronisation of code it instrumented: with Debian's uninstrumented libtbb, every
# parallel_for join looks like a race. Same soname and version, so OpenVDB uses it too when
# build-tsan/tbb/lib is on LD_LIBRARY_PATH. Does nothing if already built.
# Usage: scripts/build-tsan-tbb.sh
set -euo pipefail
cd "$(dirname "$0")/.."
prefix=$PWD/build-tsan/tbb
version=2021.8.0
sha256=7e9111b8bb59c8800bf6d0b06afe7b0891937443d2dae1ee1101c8e2ede6a7ef  # Debian's Sources index, bookworm
installed=$(dpkg-query -W -f='${Version}' libtbb-dev)
case "$installed" in
  "$version"-*) ;;
  *) echo "build-tsan-tbb: libtbb-dev is $installed, this script builds $version; update version and sha256" >&2
     exit 1 ;;
esac
[ -f "$prefix/lib/libtbb.so.12" ] && exit 0
command -v curl > /dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq curl; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
curl -fsSL --retry 3 "http://deb.debian.org/debian/pool/main/o/onetbb/onetbb_${version}.orig.tar.xz" -o "$work/src.tar.xz"
echo "$sha256  $work/src.tar.xz" | sha256sum -c --quiet -
tar -xf "$work/src.tar.xz" -C "$work"
# Through ccache when there is one, keyed on paths relative to the scratch directory, so that a
# clean clone (CI) rebuilds from the cache rather than from scratch.
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$work" CCACHE_NOHASHDIR=1
fi
cmake -S "$work/oneTBB-$version" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF \
  "${launcher[@]}" -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib > /dev/null
cmake --build "$work/build"
cmake --install "$work/build" > /dev/null
