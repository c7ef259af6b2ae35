#include "dynamics/sun_ephemeris.hpp"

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

}  // namespace roeopt
