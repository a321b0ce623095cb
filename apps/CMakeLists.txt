# The one place a render is assembled (backend, integrator, sample loop, metadata), shared by
# every command, benchmark and test that renders; and `trace`'s ray tree as JSON.
add_library(durer_assembly STATIC render_assembly.cpp ray_tree_json.cpp scale_out.cpp)
target_link_libraries(durer_assembly PUBLIC durer_io durer_shading durer_renderer PRIVATE spdlog::spdlog fmt::fmt
  nlohmann_json::nlohmann_json)

add_executable(durer durer.cpp batch.cpp diff_command.cpp merge_command.cpp progress_bar.cpp
  validate_command.cpp)
target_link_libraries(durer PRIVATE durer_assembly durer_io durer_shading durer_renderer CLI11::CLI11 nlohmann_json::nlohmann_json
  spdlog::spdlog fmt::fmt)

# The benchmark: Embree against naive over a ladder of sizes, and the bare-Embree limit.
add_executable(durer-bench bench.cpp bench_scenes.cpp)
target_link_libraries(durer-bench PRIVATE durer_bench_support durer_assembly durer_io durer_shading durer_renderer CLI11::CLI11
  nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(durer-bench PRIVATE DURER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The stability study: where ray-tracing methods fail, measured (apps/stability_*.h
# are shared with tests/stability_test.cpp).
add_executable(durer-stability stability.cpp stability_report.cpp)
target_link_libraries(durer-stability PRIVATE durer_io durer_shading durer_renderer CLI11::CLI11 spdlog::spdlog
  fmt::fmt)
target_compile_definitions(durer-stability PRIVATE DURER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The large-mesh figures: load + BVH build time, bytes per triangle, peak RSS.
add_executable(durer-mesh-bench mesh_bench.cpp)
target_link_libraries(durer-mesh-bench PRIVATE durer_assembly durer_io durer_shading durer_renderer CLI11::CLI11
  nlohmann_json::nlohmann_json fmt::fmt)
