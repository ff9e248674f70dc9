add_executable(bench_render bench_render.c)
target_link_libraries(bench_render PRIVATE lightgraph)
target_compile_options(bench_render PRIVATE ${LG_WARNINGS})

add_executable(bench_multiple bench_multiple.c)
target_link_libraries(bench_multiple PRIVATE lightgraph)
target_compile_options(bench_multiple PRIVATE ${LG_WARNINGS})

# Pure-C++ graph code compiled from source: Floyd-Warshall is not part of the library's API.
add_executable(bench_paths bench_paths.cpp ${PROJECT_SOURCE_DIR}/lib/graph/shortest_paths.cpp)
target_include_directories(bench_paths PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_compile_options(bench_paths PRIVATE ${LG_WARNINGS})

# The layout check (compiled from source: it is internal) against the open it guards.
add_executable(bench_vdb_layout bench_vdb_layout.cpp ${PROJECT_SOURCE_DIR}/lib/volume/vdb_layout.cpp)
target_include_directories(bench_vdb_layout PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(bench_vdb_layout PRIVATE lightgraph OpenVDB::openvdb TBB::tbb)
target_compile_options(bench_vdb_layout PRIVATE ${LG_WARNINGS})

# The host emission lookup against OpenVDB's own sampler on the same grid.
add_executable(bench_lookup bench_lookup.cpp)
target_link_libraries(bench_lookup PRIVATE lightgraph OpenVDB::openvdb TBB::tbb)
target_compile_options(bench_lookup PRIVATE ${LG_WARNINGS})
