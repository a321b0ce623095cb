// Index of refraction as a function of wavelength: none (a constant), the Abbe-number form of
// the glTF extension KHR_materials_dispersion, or a three-term Sellmeier equation.
#pragma once

#include <string>

namespace durer {

struct Dispersion {
  enum class Kind { None, Abbe, Sellmeier };
  Kind kind = Kind::None;
  float abbe = 0.0f;                 // V_d, for Kind::Abbe
  double b[3] = {0, 0, 0};           // Sellmeier B_i
  double c[3] = {0, 0, 0};           // Sellmeier C_i in µm²
  std::string name;                  // a built-in glass, when one was named

  bool dispersive() const { return kind != Kind::None; }
  // n(λ), λ in nm; n_d is the material's index at the d line (587.56 nm), which the Abbe
  // form needs and the Sellmeier form ignores.
  double ior(double lambda_nm, double n_d) const;
};

// Sellmeier (λ in µm): n² = 1 + Σ B_i λ² / (λ² − C_i).
double sellmeier_ior(const double b[3], const double c[3], double lambda_nm);

// KHR_materials_dispersion: n(λ) = max(n_d + (n_d − 1)/V_d · (523655/λ² − 1.5168), 1), λ in nm.
double abbe_ior(double n_d, double abbe, double lambda_nm);

// Built-in glasses by name: "BK7" (Schott N-BK7), "fused-silica" (Malitson 1965), "SF11"
// (Schott SF11, a dense flint). Returns false for an unknown name.
bool builtin_sellmeier(const std::string& name, Dispersion& out);

constexpr double kLineF = 486.13, kLineD = 587.56, kLineC = 656.27;  // Fraunhofer lines, nm

}  // namespace durer
