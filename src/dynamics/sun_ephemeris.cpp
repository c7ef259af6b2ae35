#include "dynamics/sun_ephemeris.hpp"

#include <algorithm>
#include <cmath>

#include "core/constants.hpp"

namespace roeopt {
namespace {

constexpr double arcsec = constants::deg / 3600.0;
// Obliquity of the ecliptic at J2000 [rad] (M&G eq. 3.46).
constexpr double obliquity_j2000_rad = 23.43929111 * constants::deg;

// Montenbruck & Gill sec. 3.3.2, with T in Julian centuries since J2000 and
// `precession_rad` added to the ecliptic longitude (0 for the equinox of J2000).
vec3 sun_position(double julian_date, double precession_rad_per_century) {
  const double t = (julian_date - julian_date_j2000) / 36525.0;
  const double mean_anomaly = (357.5256 + 35999.049 * t) * constants::deg;
  const double longitude = 282.9400 * constants::deg + mean_anomaly + 6892.0 * arcsec * std::sin(mean_anomaly) +
                           72.0 * arcsec * std::sin(2.0 * mean_anomaly) + precession_rad_per_century * t;
  const double distance_m =
      (149.619 - 2.499 * std::cos(mean_anomaly) - 0.021 * std::cos(2.0 * mean_anomaly)) * 1e9;  // 10^6 km
  // Ecliptic latitude 0; rotate about x by -epsilon (ecliptic -> equator).
  const double x = distance_m * std::cos(longitude), y_ecliptic = distance_m * std::sin(longitude);
  return {x, y_ecliptic * std::cos(obliquity_j2000_rad), y_ecliptic * std::sin(obliquity_j2000_rad)};
}

}  // namespace

vec3 sun_position_eme2000_m(double julian_date) { return sun_position(julian_date, 0.0); }

vec3 sun_position_mean_of_date_m(double julian_date) { return sun_position(julian_date, 1.3972 * constants::deg); }

// A bound on |d^3 r_sun / dt^3| for the series above: with r = d(M) (cos L, sin L) in the
// ecliptic (the obliquity's rotation keeps lengths), d^3/dM^3 of d e^{iL} is at most
// d''' + 3 d'' L' + 3 d' (L'' + L'^2) + d (L''' + 3 L' L'' + L'^3), per rad^3 of M, with
// d <= 1.5214e11 m, d', d'', d''' <= (2.499 + 0.021 * {2, 4, 8}) 1e9 m, L' <= 1.0341,
// L'' <= (6892 + 4 * 72)", L''' <= (6892 + 8 * 72)": 2.093e11 m; times (dM/dt)^3 =
// (35999.049 deg / 36525 d)^3 = (1.99102e-7 rad/s)^3, 1.652e-9 m/s^3; rounded up.
constexpr double sun_third_derivative_bound = 1.7e-9;  // [m/s^3]

sun_track::sun_track(double epoch_julian_date, double duration_s, double piece_s) {
  m_pieces = static_cast<std::size_t>(std::max(1.0, std::ceil(duration_s / piece_s)));
  m_piece_s = duration_s > 0 ? duration_s / static_cast<double>(m_pieces) : piece_s;
  m_samples.reserve(2 * m_pieces + 1);
  for (std::size_t k = 0; k <= 2 * m_pieces; ++k)
    m_samples.push_back(sun_position_eme2000_m(epoch_julian_date + 0.5 * m_piece_s * static_cast<double>(k) / 86400.0));
}

vec3 sun_track::position_m(double t_s) const {
  const double u = t_s / m_piece_s;
  const std::size_t i = static_cast<std::size_t>(std::clamp(std::floor(u), 0.0, static_cast<double>(m_pieces - 1)));
  // Lagrange's quadratic through s = -1, 0, 1 (the piece's start, middle and end).
  const double s = 2.0 * (u - static_cast<double>(i)) - 1.0;
  const vec3& p0 = m_samples[2 * i];
  const vec3& p1 = m_samples[2 * i + 1];
  const vec3& p2 = m_samples[2 * i + 2];
  return p1 + 0.5 * s * (p2 - p0) + 0.5 * s * s * (p0 - 2.0 * p1 + p2);
}

double sun_track::interpolation_error_bound_m(double piece_s) {
  const double h = 0.5 * piece_s;
  return sun_third_derivative_bound * h * h * h / (9.0 * std::sqrt(3.0));
}

}  // namespace roeopt
