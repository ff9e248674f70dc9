# libFuzzer harnesses (configure with -DLG_FUZZ=ON and clang; `make fuzz` does both).
find_package(nlohmann_json 3 CONFIG REQUIRED)

function(lg_fuzzer name)
  add_executable(${name} ${name}.cpp bounded_allocator.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE lightgraph)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

lg_fuzzer(fuzz_vdb)
lg_fuzzer(fuzz_params)
lg_fuzzer(fuzz_scene ${PROJECT_SOURCE_DIR}/examples/lightgraph/scene_file.cpp)
target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR}/examples/lightgraph)
target_link_libraries(fuzz_scene PRIVATE nlohmann_json::nlohmann_json)
set(cli ${PROJECT_SOURCE_DIR}/examples/lightgraph)
lg_fuzzer(fuzz_flags ${cli}/legacy.cpp ${cli}/commands.cpp ${cli}/progress.cpp ${cli}/scene_file.cpp)
target_include_directories(fuzz_flags PRIVATE ${cli})
target_link_libraries(fuzz_flags PRIVATE nlohmann_json::nlohmann_json)
