// The integrators, built by the name the settings give (RenderSettings::integrator): the one
// factory every command's render goes through (apps/render_assembly.h).
#pragma once

#include <memory>

#include "renderer/integrator.h"
#include "renderer/intersector.h"
#include "renderer/render_settings.h"
#include "renderer/scene.h"

namespace durer {

// Whether a scene needs sampled wavelengths: a dielectric with dispersion, or a thin film
// (Material::wavelength_dependent).
bool scene_needs_wavelengths(const Scene& scene);
// settings.spectral resolved for this scene: auto is on exactly when the scene needs
// wavelengths, so a scene pays for spectral sampling only when it uses it.
bool renders_spectrally(const Scene& scene, const RenderSettings& settings);

// The integrator `settings.integrator` names, in RGB or at sampled wavelengths as
// renders_spectrally says, with its options read from `settings`. The scene and the
// intersector must outlive it.
std::unique_ptr<Integrator> make_integrator(const Scene& scene, const Intersector& intersector,
                                            const RenderSettings& settings);

}  // namespace durer
