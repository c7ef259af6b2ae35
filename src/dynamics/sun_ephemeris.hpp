#pragma once
// The Sun's geocentric position from the low-precision analytic series of Montenbruck
// and Gill, Satellite Orbits (2000), sec. 3.3.2: the Sun's mean anomaly, its ecliptic
// longitude with the equation of centre to sin 2M, and its distance, rotated from the
// ecliptic to the equator by the obliquity of J2000. The result is in EME2000 (mean
// equator and equinox of J2000, the inertial frame GCRF realises to ~20 mas): roeopt's
// inertial frame (dynamics/orbital_elements.hpp). The series is good to ~0.01 deg in
// direction (M&G: ~0.1-1 % of the position, 1950-2050) against a full ephemeris.
//
// Time: the series wants TT; it is given UTC (TT - UTC = 69.184 s in 2027). The Sun
// moves 0.0008 deg in 69 s, a twelfth of the series' own error, so the difference is
// neglected (README, "Eclipses").
#include <vector>

#include "core/types.hpp"

namespace roeopt {

// Julian date of the J2000 epoch, 2000-01-01 12:00 [d].
inline constexpr double julian_date_j2000 = 2451545.0;

// The Sun's position [m] relative to the Earth's centre in EME2000, at the Julian date
// `julian_date` (UTC taken as TT, see above).
vec3 sun_position_eme2000_m(double julian_date);
// The same referred to the mean equinox of date (the ecliptic longitude advanced by the
// general precession, 1.3972 deg per Julian century since J2000; M&G eq. 3.47's note):
// the frame Vallado's published example is given in.
vec3 sun_position_mean_of_date_m(double julian_date);

// sun_position_eme2000_m from an epoch over [0, duration_s], interpolated: on each of
// equal pieces at most piece_s long, the quadratic through the exact series at the
// piece's ends and middle. The shadow search evaluates the Sun thousands of times along
// one transfer, over which it moves ~1e-4 deg a minute: the interpolation error is at
// most interpolation_error_bound_m(piece_s) (the quadratic's remainder,
// max|r'''| h^3 / (9 sqrt 3) with h the half-piece), 3e-3 m for 600-s pieces, below
// the exact series' own rounding (its Julian date is an ulp of 4e-5 s, 1.3 m of the
// Sun's motion).
class sun_track {
 public:
  static constexpr double default_piece_s = 600.0;
  sun_track(double epoch_julian_date, double duration_s, double piece_s = default_piece_s);
  // The Sun at t [s] from the epoch, t in [0, duration_s] (beyond, the end pieces' quadratics extend).
  vec3 position_m(double t_s) const;
  // The bound above on |position_m(t) - sun_position_eme2000_m(epoch + t)| [m].
  static double interpolation_error_bound_m(double piece_s);

 private:
  double m_piece_s = 0;
  std::size_t m_pieces = 1;
  std::vector<vec3> m_samples;  // the series at the pieces' ends and middles: 2 m_pieces + 1
};

}  // namespace roeopt
