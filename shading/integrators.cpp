#include "shading/integrators.h"

#include "shading/path_integrator.h"
#include "shading/whitted_integrator.h"

namespace durer {

bool scene_needs_wavelengths(const Scene& scene) {
  for (const Material& m : scene.materials)
    if (m.wavelength_dependent()) return true;
  return false;
}

bool renders_spectrally(const Scene& scene, const RenderSettings& settings) {
  if (settings.spectral == SpectralMode::On) return true;
  if (settings.spectral == SpectralMode::Off) return false;
  return scene_needs_wavelengths(scene);
}

std::unique_ptr<Integrator> make_integrator(const Scene& scene, const Intersector& intersector,
                                            const RenderSettings& settings) {
  switch (settings.integrator) {
    case IntegratorKind::Whitted: {
      const WhittedOptions options = WhittedOptions::from(settings);
      if (renders_spectrally(scene, settings))
        return std::make_unique<SpectralWhittedIntegrator>(scene, intersector, options);
      return std::make_unique<WhittedIntegrator>(scene, intersector, options);
    }
    case IntegratorKind::Path: {
      const PathOptions options = PathOptions::from(settings);
      if (renders_spectrally(scene, settings))
        return std::make_unique<SpectralPathIntegrator>(scene, intersector, options);
      return std::make_unique<PathIntegrator>(scene, intersector, options);
    }
  }
  throw SettingError("integrator", "unknown integrator");
}

}  // namespace durer
