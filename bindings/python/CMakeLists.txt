# The Python binding's extension, lightgraph._ffi, built by pip through scikit-build-core
# (pyproject.toml here, which points CMake at the top of the tree with LG_PYTHON_MODULE on).
#
# cffi writes the extension's C source from include/lightgraph.h (lightgraph_build.py); the
# compiler then checks every declaration the binding uses against the real header.
#
# Which liblightgraph it links:
#  - by default the one this tree builds, installed inside the package beside the extension,
#    which finds it through a relative run path ($ORIGIN): the installed package needs neither
#    this tree nor LD_LIBRARY_PATH;
#  - $LIGHTGRAPH_DIR: an install prefix (include/, lib/) or a CMake build directory of this tree,
#    linked where it is (the extension's run path names it), nothing of the library rebuilt;
#  - $LIGHTGRAPH_PKG_CONFIG=1: whatever `pkg-config lightgraph` finds, likewise.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)

set(_ffi_source ${CMAKE_CURRENT_BINARY_DIR}/lightgraph_ffi.c)
add_custom_command(OUTPUT ${_ffi_source}
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lightgraph_build.py
    --header ${PROJECT_SOURCE_DIR}/include/lightgraph.h --emit ${_ffi_source}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lightgraph_build.py ${PROJECT_SOURCE_DIR}/include/lightgraph.h
  COMMENT "cffi: writing the extension's C source from lightgraph.h")

Python_add_library(lightgraph_python MODULE WITH_SOABI ${_ffi_source})
set_target_properties(lightgraph_python PROPERTIES OUTPUT_NAME _ffi)

set(_external_dir "$ENV{LIGHTGRAPH_DIR}")
if(_external_dir)
  get_filename_component(_external_dir "${_external_dir}" ABSOLUTE)
  if(EXISTS "${_external_dir}/include/lightgraph.h")   # an install prefix
    set(_external_include "${_external_dir}/include")
    find_library(_external_library lightgraph PATHS "${_external_dir}/lib" "${_external_dir}/lib64"
      NO_DEFAULT_PATH REQUIRED)
  elseif(EXISTS "${_external_dir}/liblightgraph.so")   # a build directory of this tree
    set(_external_include "${PROJECT_SOURCE_DIR}/include")
    set(_external_library "${_external_dir}/liblightgraph.so")
  else()
    message(FATAL_ERROR "LIGHTGRAPH_DIR=${_external_dir} holds neither include/lightgraph.h "
      "(an install prefix) nor liblightgraph.so (a build directory)")
  endif()
elseif("$ENV{LIGHTGRAPH_PKG_CONFIG}")
  pkg_check_modules(LIGHTGRAPH_PC REQUIRED lightgraph)
  set(_external_include ${LIGHTGRAPH_PC_INCLUDE_DIRS})
  find_library(_external_library lightgraph PATHS ${LIGHTGRAPH_PC_LIBRARY_DIRS} NO_DEFAULT_PATH REQUIRED)
endif()

if(_external_library)
  message(STATUS "Python binding: linking ${_external_library}")
  get_filename_component(_external_libdir "${_external_library}" DIRECTORY)
  target_include_directories(lightgraph_python PRIVATE ${_external_include})
  target_link_libraries(lightgraph_python PRIVATE "${_external_library}")
  set_target_properties(lightgraph_python PROPERTIES INSTALL_RPATH "${_external_libdir}")
else()
  message(STATUS "Python binding: bundling the liblightgraph of this tree")
  target_link_libraries(lightgraph_python PRIVATE lightgraph)
  set_target_properties(lightgraph_python PROPERTIES INSTALL_RPATH "$ORIGIN")
  # One file, named by its SONAME: a wheel cannot hold the usual symlinks.
  set_target_properties(lightgraph PROPERTIES VERSION ${PROJECT_VERSION_MAJOR})
  install(TARGETS lightgraph LIBRARY DESTINATION lightgraph NAMELINK_SKIP COMPONENT python)
  install(TARGETS lightgraph_oiio LIBRARY DESTINATION lightgraph COMPONENT python)  # found beside the library
endif()
install(TARGETS lightgraph_python LIBRARY DESTINATION lightgraph COMPONENT python)
