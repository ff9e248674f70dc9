add_executable(bench_render bench_render.c)
target_link_libraries(bench_render PRIVATE lightgraph)
target_compile_options(bench_render PRIVATE ${LG_WARNINGS})
