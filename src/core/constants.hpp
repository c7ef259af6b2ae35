#pragma once
// Physical constants, each with its unit and source (model.md sec. 1).

namespace roeopt::constants {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double two_pi = 2.0 * pi;
inline constexpr double deg = pi / 180.0;  // rad per degree

// Earth gravitational parameter [m^3/s^2] (EGM96 / WGS-84, model.md sec. 1).
inline constexpr double mu_earth = 3.986004418e14;
// Standard gravity [m/s^2], used for c = Isp g0 (model.md sec. 1).
inline constexpr double g0 = 9.80665;
// Earth equatorial radius [m] (WGS-84); altitude h -> a = R_E + h.
inline constexpr double earth_radius_m = 6378137.0;
// Earth's second zonal harmonic J2 [-], unnormalised (EGM96, -C20 = 4.84165371736e-4 sqrt(5));
// the value of model.md sec. 10 (Koenig, Guffanti and D'Amico 2017), used with R_E above.
inline constexpr double j2 = 1.08262668e-3;

}  // namespace roeopt::constants
