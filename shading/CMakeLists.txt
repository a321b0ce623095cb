add_library(durer_shading STATIC
  area_light.cpp
  bsdf.cpp
  bsdfs.cpp
  environment_light.cpp
  lights.cpp
  material_bsdf.cpp
  microfacet.cpp
  microfacet_albedo.cpp
  microfacet_albedo_tables.cpp
  path_integrator.cpp
  piecewise_constant.cpp
  shadow_rays.cpp
  integrators.cpp
  spectrum.cpp
  thin_film.cpp
  whitted_integrator.cpp
)
target_link_libraries(durer_shading PUBLIC durer_renderer)
