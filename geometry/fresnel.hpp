// Reflectance of a smooth surface for unpolarised light: the mean of the squared Fresnel
// amplitude coefficients, R = ½(r_s² + r_p²), with Snell's law for the transmitted angle (paper
// 000, Eq. 1, with the squares its text conversion lost). Shared by the renderer and the
// reflection estimator. Water n ≈ 1.33, PVC ≈ 1.54, glazed tiles ≈ 1.5.
#pragma once

#include <cmath>

namespace glint::geometry {

inline double fresnelReflectance(double incidence_rad, double n_incident, double n_transmit) {
  const double ci = std::cos(incidence_rad);
  const double si = std::sin(incidence_rad);
  const double st = n_incident / n_transmit * si;  // Snell
  if (st >= 1.0) return 1.0;                       // total internal reflection
  const double ct = std::sqrt(1.0 - st * st);
  const double rs = (n_incident * ci - n_transmit * ct) / (n_incident * ci + n_transmit * ct);
  const double rp = (n_transmit * ci - n_incident * ct) / (n_transmit * ci + n_incident * ct);
  return 0.5 * (rs * rs + rp * rp);
}

}  // namespace glint::geometry
