add_library(durer_io STATIC
  asset_paths.cpp
  atomic_file.cpp
  default_view.cpp
  draco_mesh.cpp
  environment_image.cpp
  escaped_text.cpp
  gltf_reader.cpp
  mikktspace.cpp
  image_diff.cpp
  image_file.cpp
  image_metadata.cpp
  image_output.cpp
  json_scene_reader.cpp
  json_lines_log.cpp
  json_mesh_shapes.cpp
  mapped_file.cpp
  mesh_file.cpp
  nff_reader.cpp
  oiio_texture.cpp
  obj_reader.cpp
  ply_reader.cpp
  polygon_mesh.cpp
  scene_loader.cpp
  spd_generators.cpp
  subdivision.cpp
)
target_link_libraries(durer_io
  PUBLIC durer_renderer durer_shading
  PRIVATE OpenImageIO::OpenImageIO durer::OpenColorIO nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
  durer::tinygltf durer::OpenSubdiv tinyobjloader::tinyobjloader draco::draco)
target_compile_definitions(durer_io PRIVATE DURER_SOURCE_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
