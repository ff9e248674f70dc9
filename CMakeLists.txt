cmake_minimum_required(VERSION 3.25)
project(LightGraph VERSION 0.5.0 DESCRIPTION "Volume rendering with LightGraph multiple scattering"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Paths relative to the tree, and no working directory in the key: clones and copies of the tree
  # elsewhere (CI's clone, pip's build of the Python package, the packaging test) share the cache.
  set(_lg_ccache ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
    ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${_lg_ccache})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_lg_ccache})
endif()

option(LG_BUILD_TESTS "Build the test suite" ON)
option(LG_BUILD_TOOLS "Build the command-line renderer, the examples and the benchmarks" ON)
# Set by the Python package's build (bindings/python/pyproject.toml, scikit-build-core).
option(LG_PYTHON_MODULE "Build the Python binding's extension and install it (component 'python')" OFF)
if(LG_BUILD_TESTS AND NOT LG_BUILD_TOOLS)
  message(FATAL_ERROR "LG_BUILD_TESTS needs LG_BUILD_TOOLS: the tests drive the command-line renderer")
endif()
set(LG_SANITIZE "" CACHE STRING "Sanitizers for the whole build: '', 'address' (ASan+UBSan) or 'thread'")
option(LG_FUZZ "Build the libFuzzer harnesses (clang; ASan + UBSan everywhere)" OFF)
if(LG_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/tests/fuzz/coverage_ignore.txt)
  add_link_options(-fsanitize=address,undefined)
endif()
if(LG_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(LG_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(TBB CONFIG REQUIRED)
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
# Debian's OpenImageIO config lists /usr/include/opencv4 even when OpenCV is not installed;
# drop include directories that do not exist so the imported target is usable.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_existing "")
foreach(_dir IN LISTS _oiio_includes)
  if(EXISTS "${_dir}")
    list(APPEND _oiio_existing "${_dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_existing}")
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
find_package(OpenEXR CONFIG REQUIRED)

set(LG_WARNINGS -Wall -Wextra -Werror)
if(LG_FUZZ)
  set(LG_WARNINGS -Wall -Wextra)  # clang's warning set differs; the gcc build is the one gated
endif()

# The library's sources; the shared library exports only lg_* (hidden visibility + version script).
add_library(lightgraph_objects OBJECT
  lib/core/context.cpp
  lib/core/math.cpp
  lib/core/params.cpp
  lib/core/registry.cpp
  lib/volume/volume.cpp
  lib/volume/dense_grid.cpp
  lib/volume/vdb_layout.cpp
  lib/volume/procedural.cpp
  lib/scene/camera.cpp
  lib/scene/light_cache.cpp
  lib/scene/light_cache_io.cpp
  lib/scene/lights.cpp
  lib/scene/shading.cpp
  lib/graph/graph_build.cpp
  lib/graph/shortest_paths.cpp
  lib/msg/bake.cpp
  lib/msg/calibration.cpp
  lib/msg/msg_io.cpp
  lib/msg/openness.cpp
  lib/render/integrator.cpp
  lib/render/settings.cpp
  lib/render/tile.cpp
  lib/image/color.cpp
  lib/image/exr.cpp
  lib/image/image_io.cpp
  lib/image/plugin_loader.cpp
  lib/api/api_core.cpp
  lib/api/api_objects.cpp
  lib/api/api_msg.cpp
  lib/api/api_render.cpp
)
target_include_directories(lightgraph_objects
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib>)
target_compile_options(lightgraph_objects PRIVATE ${LG_WARNINGS})
target_compile_definitions(lightgraph_objects PRIVATE LG_BUILDING_LIBRARY)
set_target_properties(lightgraph_objects PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(lightgraph_objects PUBLIC OpenVDB::openvdb TBB::tbb OpenEXR::OpenEXR PkgConfig::OCIO ${CMAKE_DL_LIBS})

# Debug information for the C boundary only, so that the ABI check (abidw/abidiff) sees the
# types of every public function without the cost of debug info for the OpenVDB-heavy core.
set_source_files_properties(lib/api/api_core.cpp lib/api/api_objects.cpp lib/api/api_msg.cpp
  lib/api/api_render.cpp PROPERTIES COMPILE_OPTIONS "-g")

add_library(lightgraph SHARED $<TARGET_OBJECTS:lightgraph_objects>)
add_library(LightGraph::lightgraph ALIAS lightgraph)
target_include_directories(lightgraph PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lightgraph PRIVATE OpenVDB::openvdb TBB::tbb OpenEXR::OpenEXR PkgConfig::OCIO ${CMAKE_DL_LIBS})
set_target_properties(lightgraph PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${PROJECT_SOURCE_DIR}/lib/lightgraph.map)
target_link_options(lightgraph PRIVATE "LINKER:--version-script=${PROJECT_SOURCE_DIR}/lib/lightgraph.map")
if(NOT LG_FUZZ)  # clang links the sanitizer runtimes into the fuzzer executables, not the library
  target_link_options(lightgraph PRIVATE "LINKER:--no-undefined")
endif()

# Every image format but EXR, through OpenImageIO: a module the library loads on first use
# (lib/image/image_plugin.h), beside it in the build tree and in <libdir>/lightgraph/ installed.
add_library(lightgraph_oiio MODULE lib/image/oiio_plugin.cpp)
target_include_directories(lightgraph_oiio PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(lightgraph_oiio PRIVATE OpenImageIO::OpenImageIO)
target_compile_options(lightgraph_oiio PRIVATE ${LG_WARNINGS})
set_target_properties(lightgraph_oiio PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY $<TARGET_FILE_DIR:lightgraph>)
if(NOT LG_FUZZ)
  target_link_options(lightgraph_oiio PRIVATE "LINKER:--no-undefined")
endif()
# Anything that links the library may write a preview: build the plugin with it.
add_dependencies(lightgraph lightgraph_oiio)

if(LG_BUILD_TOOLS)
  add_subdirectory(examples)
  add_subdirectory(bench)
endif()
if(LG_PYTHON_MODULE)
  add_subdirectory(bindings/python)
endif()
if(LG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LG_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# --- install: library, header, CMake package, pkg-config
install(TARGETS lightgraph EXPORT LightGraphTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS lightgraph_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/lightgraph)
install(FILES include/lightgraph.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT LightGraphTargets NAMESPACE LightGraph:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/LightGraph)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/LightGraphConfig.cmake.in
  ${PROJECT_BINARY_DIR}/LightGraphConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/LightGraph)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/LightGraphConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/LightGraphConfig.cmake ${PROJECT_BINARY_DIR}/LightGraphConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/LightGraph)
# Relocatable: the prefix is found from the .pc file's own location (cmake --install --prefix).
file(RELATIVE_PATH LG_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
configure_file(cmake/lightgraph.pc.in ${PROJECT_BINARY_DIR}/lightgraph.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/lightgraph.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
