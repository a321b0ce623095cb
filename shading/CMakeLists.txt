add_library(durer_shading STATIC
  area_light.cpp
  dispersion.cpp
  material.cpp
  spectral_whitted_integrator.cpp
  spectrum.cpp
  whitted_integrator.cpp
)
target_link_libraries(durer_shading PUBLIC durer_renderer)
