#!/usr/bin/env bash
# Builds the original LightGraph (github asiroisvigneux/LightGraph) as a comparison oracle, with
# only the changes ../shared/data/original/README.md lists (Debian 12's OpenVDB 10, OpenEXR 3.1,
# oneTBB). usage: build_original.sh SOURCE_DIR BUILD_DIR — SOURCE_DIR is a checkout of the
# original (left untouched: the patched copy is made in BUILD_DIR); prints the binary's path.
set -euo pipefail
source_dir=$(realpath "$1")
build_dir=$(realpath -m "$2")
mkdir -p "$build_dir"
rm -rf "$build_dir/src" && cp -r "$source_dir/src" "$source_dir/CMakeLists.txt" "$build_dir/"
cd "$build_dir"
# oneTBB has no task_scheduler_init (the default arena uses every core, as `automatic` did).
sed -i -e '/task_scheduler_init/d' src/main.cc
# One TBB task per iteration (SPEC §8 B1).
sed -i -e 's/tbb::blocked_range<std::size_t>(0, opts.iter)/tbb::blocked_range<std::size_t>(0, opts.iter, 1)/' src/main.cc
# Imath's headers moved out of OpenEXR/.
sed -i -e 's|#include <OpenEXR/ImathBox.h>|#include <Imath/ImathBox.h>|' src/Sampling.h
# OpenVDB 10 dropped dilateVoxels; the file-local clamp is ambiguous with std::clamp.
sed -i -e 's/tools::dilateVoxels(\*mTree, dilationCount)/tools::dilateActiveValues(*mTree, dilationCount, tools::NN_FACE, tools::IGNORE_TILES)/' \
       -e 's/pow(clamp(pDensity, 0.0, 1.0)/pow(std::min(std::max(pDensity, 0.0), 1.0)/' src/Renderer.h
cat > CMakeLists.txt <<'CMAKE'
cmake_minimum_required(VERSION 3.13)
project(LightGraphOriginal CXX)
set(CMAKE_BUILD_TYPE Release)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_FLAGS_RELEASE "-O3")
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(Boost REQUIRED COMPONENTS filesystem system)
add_executable(main src/main.cc)
target_link_libraries(main Boost::filesystem Boost::system OpenVDB::openvdb OpenEXR::OpenEXR)
CMAKE
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build -G Ninja "${launcher[@]}" >/dev/null
ninja -C build >&2
echo "$build_dir/build/main"
