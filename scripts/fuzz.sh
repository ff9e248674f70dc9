#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (ASan + UBSan) in build-fuzz and runs each for
# FUZZ_SECONDS (default 60) from its seed corpus in tests/fuzz/corpus/<name>; new inputs go to
# build-fuzz/corpus/<name>, crashes to build-fuzz/artifacts/. Exits non-zero on a crash.
# FUZZ_TARGETS picks harnesses (default all four); tests/fuzz/<name>.dict, where present, is
# the harness's libFuzzer dictionary.
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-${FUZZ_SECONDS:-60}}
targets=${FUZZ_TARGETS:-fuzz_vdb fuzz_params fuzz_scene fuzz_flags}
for package in clang-14 libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing="${missing:-} $package"
done
if [ -n "${missing:-}" ]; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing
fi
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLG_FUZZ=ON -DLG_BUILD_TESTS=OFF \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 > /dev/null
cmake --build build-fuzz --target $targets
mkdir -p build-fuzz/artifacts
status=0
for name in $targets; do
  mkdir -p "build-fuzz/corpus/$name"
  echo "== $name for ${seconds}s"
  dict=()
  [ -f "tests/fuzz/$name.dict" ] && dict=(-dict="tests/fuzz/$name.dict")
  ASAN_OPTIONS=${ASAN_RUN_OPTIONS:-detect_leaks=1:fast_unwind_on_malloc=0:intercept_tls_get_addr=0} LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp \
    UBSAN_OPTIONS=suppressions=$PWD/tests/ubsan.supp \
    "build-fuzz/tests/fuzz/$name" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 "${dict[@]}" \
    -artifact_prefix=build-fuzz/artifacts/"$name"- "build-fuzz/corpus/$name" "tests/fuzz/corpus/$name" || status=1
done
exit $status
