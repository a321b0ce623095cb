add_library(durer_shading STATIC
  area_light.cpp
  bsdf.cpp
  bsdfs.cpp
  lights.cpp
  microfacet.cpp
  integrators.cpp
  spectrum.cpp
  whitted_integrator.cpp
)
target_link_libraries(durer_shading PUBLIC durer_renderer)
