add_library(durer_shading STATIC
  area_light.cpp
  bsdf.cpp
  environment_light.cpp
  lights.cpp
  piecewise_constant.cpp
  integrators.cpp
  spectrum.cpp
  whitted_integrator.cpp
)
target_link_libraries(durer_shading PUBLIC durer_renderer)
