#include "renderer/dispersion.h"

#include <algorithm>
#include <cmath>

namespace durer {

double sellmeier_ior(const double b[3], const double c[3], double lambda_nm) {
  const double l2 = (lambda_nm * 1e-3) * (lambda_nm * 1e-3);
  double n2 = 1.0;
  for (int i = 0; i < 3; ++i) n2 += b[i] * l2 / (l2 - c[i]);
  return std::sqrt(std::max(1.0, n2));
}

double abbe_ior(double n_d, double abbe, double lambda_nm) {
  if (abbe <= 0) return n_d;
  return std::max(n_d + (n_d - 1.0) / abbe * (523655.0 / (lambda_nm * lambda_nm) - 1.5168), 1.0);
}

double Dispersion::ior(double lambda_nm, double n_d) const {
  switch (kind) {
    case Kind::None: return n_d;
    case Kind::Abbe: return abbe_ior(n_d, abbe, lambda_nm);
    case Kind::Sellmeier: return sellmeier_ior(b, c, lambda_nm);
  }
  return n_d;
}

bool builtin_sellmeier(const std::string& name, Dispersion& out) {
  struct Glass {
    const char* name;
    double b[3], c[3];
  };
  // Schott optical glass data sheets (N-BK7, SF11); fused silica: I. H. Malitson, "Interspecimen
  // comparison of the refractive index of fused silica", JOSA 55 (1965), C_i = (0.0684043,
  // 0.1162414, 9.896161 µm)².
  static const Glass kGlasses[] = {
      {"BK7", {1.03961212, 0.231792344, 1.01046945}, {0.00600069867, 0.0200179144, 103.560653}},
      {"fused-silica",
       {0.6961663, 0.4079426, 0.8974794},
       {0.0684043 * 0.0684043, 0.1162414 * 0.1162414, 9.896161 * 9.896161}},
      {"SF11", {1.73759695, 0.313747346, 1.89878101}, {0.013188707, 0.0623068142, 155.23629}},
  };
  for (const Glass& g : kGlasses) {
    if (name != g.name && !(name == "N-BK7" && std::string(g.name) == "BK7") &&
        !(name == "fused_silica" && std::string(g.name) == "fused-silica"))
      continue;
    out.kind = Dispersion::Kind::Sellmeier;
    out.name = g.name;
    std::copy(g.b, g.b + 3, out.b);
    std::copy(g.c, g.c + 3, out.c);
    return true;
  }
  return false;
}

}  // namespace durer
