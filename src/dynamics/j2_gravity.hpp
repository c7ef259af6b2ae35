#pragma once
// Earth gravity in ECI: point mass plus the J2 zonal term (Schaub and Junkins eq. 11.61;
// Vallado, Fundamentals of Astrodynamics, eq. 8-30). The potential is
//   U = mu/r [1 - J2 (R/r)^2 (3 z^2/r^2 - 1)/2],  a = grad U,
// which gives
//   a_J2 = -(3/2) J2 mu R^2 / r^5 [x (1 - 5 z^2/r^2), y (1 - 5 z^2/r^2), z (3 - 5 z^2/r^2)].
// Written for any consistent units so that the truth propagator can call it on scaled
// states (mu = 1, R = R_E/a).
#include <cmath>

#include "core/constants.hpp"
#include "core/types.hpp"

namespace roeopt {

// -mu r / |r|^3 [length/time^2].
inline vec3 point_mass_acceleration(const vec3& r, double mu) {
  const double r2 = r.squaredNorm();
  return (-mu / (r2 * std::sqrt(r2))) * r;
}

// The J2 zonal acceleration alone [length/time^2]; radius = the body's equatorial radius.
inline vec3 j2_acceleration(const vec3& r, double mu, double j2, double radius) {
  const double r2 = r.squaredNorm();
  const double r5 = r2 * r2 * std::sqrt(r2);
  const double z2_r2 = r.z() * r.z() / r2;
  const double k = -1.5 * j2 * mu * radius * radius / r5;
  return {k * r.x() * (1.0 - 5.0 * z2_r2), k * r.y() * (1.0 - 5.0 * z2_r2), k * r.z() * (3.0 - 5.0 * z2_r2)};
}

// Earth point mass plus J2 in SI units [m/s^2], position in ECI [m].
inline vec3 earth_j2_gravity_mps2(const vec3& r_m) {
  return point_mass_acceleration(r_m, constants::mu_earth) +
         j2_acceleration(r_m, constants::mu_earth, constants::j2, constants::earth_radius_m);
}

}  // namespace roeopt
