find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)

# The `lightgraph` command-line renderer: uses the public C API only.
add_executable(lightgraph_cli lightgraph/main.cpp lightgraph/demo.cpp lightgraph/commands.cpp
  lightgraph/legacy.cpp lightgraph/progress.cpp lightgraph/scene_file.cpp)
set_target_properties(lightgraph_cli PROPERTIES OUTPUT_NAME lightgraph)
target_link_libraries(lightgraph_cli PRIVATE lightgraph CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(lightgraph_cli PRIVATE ${LG_WARNINGS})
install(TARGETS lightgraph_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# A minimal C host: the README's example, compiled so it cannot rot.
add_executable(host_example host_example.c)
target_link_libraries(host_example PRIVATE lightgraph)
target_compile_options(host_example PRIVATE ${LG_WARNINGS} -pedantic)
