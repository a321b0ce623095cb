add_library(durer_renderer STATIC
  camera.cpp
  dispersion.cpp
  environment.cpp
  film.cpp
  light.cpp
  material.cpp
  polygon.cpp
  render_settings.cpp
  sample_loop.cpp
  scene.cpp
  shapes.cpp
  studio_environment.cpp
  threading.cpp
  embree/embree_intersector.cpp
  naive/naive_intersector.cpp
  naive/ray_polygon.cpp
)
target_include_directories(durer_renderer PUBLIC ${PROJECT_SOURCE_DIR})
# Embree is private: no other target sees its headers.
target_link_libraries(durer_renderer PUBLIC TBB::tbb fmt::fmt PRIVATE embree)

# What only durer-bench uses: recording the rays a render traces and replaying them through a
# bare Embree scene. Kept out of the renderer so that no render links it.
add_library(durer_bench_support STATIC
  recording_intersector.cpp
  embree/embree_replay.cpp
)
target_link_libraries(durer_bench_support PUBLIC durer_renderer PRIVATE embree)
