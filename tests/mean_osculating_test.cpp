// Mean <-> osculating elements (model.md sec. 11; Schaub and Junkins appendix F): the
// iterated inverse is exact to rounding, the first-order inverse is not, the short-period
// amplitudes have the size J2 theory gives, and the singular cases throw.
#include "dynamics/mean_osculating.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <stdexcept>

#include "core/constants.hpp"

using namespace roeopt;
using constants::deg;
using constants::pi;

namespace {
double angle_diff(double x, double y) { return std::abs(wrap_pi(x - y)); }
const double a_thesis = 7121e3;
// gamma2 = (J2/2) (R_E/a)^2 at the thesis's a (eq. F.1): 4.34e-4.
const double gamma2 = 0.5 * constants::j2 * std::pow(constants::earth_radius_m / a_thesis, 2);
}  // namespace

TEST_CASE("osculating_to_mean inverts mean_to_osculating to rounding", "[numeric][mean_osc]") {
  double worst_pos_iter = 0, best_pos_first = 1e30;
  int worst_iterations = 0;
  for (double e : {0.0, 1e-3, 1e-2}) {
    for (double inc : {80.0, 98.0, 30.0}) {
      for (double w : {0.0, 1.0, 4.0}) {
        const keplerian_elements mean{a_thesis, e, inc * deg, 0.3, w, 2.0};
        const keplerian_elements osc = mean_to_osculating(mean);
        mean_conversion_info info;
        const keplerian_elements back = osculating_to_mean(osc, &info);
        worst_iterations = std::max(worst_iterations, info.iterations);
        // Elements: 1e-10 rad and 1e-6 m (the brief); measured ~1e-15 rad, ~1e-9 m.
        CHECK(std::abs(back.semi_major_axis_m - mean.semi_major_axis_m) < 1e-6);
        CHECK(std::abs(back.inclination_rad - mean.inclination_rad) < 1e-10);
        CHECK(angle_diff(back.raan_rad, mean.raan_rad) < 1e-10);
        CHECK(std::abs(back.eccentricity * std::cos(back.arg_perigee_rad) - e * std::cos(w)) < 1e-10);
        CHECK(std::abs(back.eccentricity * std::sin(back.arg_perigee_rad) - e * std::sin(w)) < 1e-10);
        CHECK(angle_diff(back.arg_perigee_rad + back.mean_anomaly_rad, w + 2.0) < 1e-10);
        if (e > 0) CHECK(angle_diff(back.arg_perigee_rad, w) < 1e-10 / e);
        // Position of the two Cartesian states.
        const double pos_iter = (to_cartesian(back).position_m - to_cartesian(mean).position_m).norm();
        const double pos_first =
            (to_cartesian(brouwer_lyddane_map(osc, -1.0)).position_m - to_cartesian(mean).position_m).norm();
        CHECK(pos_iter < 1e-6);
        worst_pos_iter = std::max(worst_pos_iter, pos_iter);
        best_pos_first = std::min(best_pos_first, pos_first);
      }
    }
  }
  // The iteration matters: the first-order inverse alone is off by O(gamma2^2 a) ~ metres
  // (model.md sec. 11: "centimetres to tens of metres"), measured 2.9 .. 24 m here, while the
  // iterated inverse is at rounding (~1e-9 m) after 4 or 5 iterations.
  CHECK(best_pos_first > 0.1);
  CHECK(worst_pos_iter < 1e-7);
  CHECK(worst_iterations <= 8);
}

TEST_CASE("mean -> osc -> mean on random orbits", "[numeric][mean_osc]") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> a(6700e3, 8000e3), e(0.0, 0.05), ang(0.0, 2.0 * pi);
  std::uniform_real_distribution<double> inc(5.0 * deg, 175.0 * deg);
  int done = 0;
  for (int k = 0; k < 100; ++k) {
    const keplerian_elements mean{a(rng), e(rng), inc(rng), ang(rng), ang(rng), ang(rng)};
    // Skip the band around the critical inclination, where the map rightly refuses.
    if (std::abs(1.0 - 5.0 * std::pow(std::cos(mean.inclination_rad), 2)) < 0.05) continue;
    const keplerian_elements back = osculating_to_mean(mean_to_osculating(mean));
    // 1e-6 m in position (the brief); measured ~1e-8 m at most.
    CHECK((to_cartesian(back).position_m - to_cartesian(mean).position_m).norm() < 1e-6);
    ++done;
  }
  CHECK(done > 80);
}

TEST_CASE("short-period amplitudes have the size of J2 theory", "[numeric][mean_osc]") {
  // Circular mean orbit: F.7 reduces to a_osc - a = 3 gamma2 a sin^2 i cos 2u (eta = 1,
  // a/r = 1), i.e. up to 3 gamma2 a = 9.3 km at a = 7121 km.
  for (double inc : {30.0, 80.0, 98.0}) {
    const double s2 = std::pow(std::sin(inc * deg), 2);
    double max_da = 0;
    for (double u = 0; u < 2 * pi; u += 0.1) {
      const keplerian_elements osc = mean_to_osculating({a_thesis, 0.0, inc * deg, 0.0, 0.0, u});
      const double da = osc.semi_major_axis_m - a_thesis;
      // Rounding of a + a gamma2 (...) only.
      CHECK(da == Approx(3.0 * gamma2 * a_thesis * s2 * std::cos(2.0 * u)).margin(1e-6));
      max_da = std::max(max_da, std::abs(da));
      CHECK(std::isfinite(osc.eccentricity));
      // The osculating eccentricity of a circular mean orbit is O(gamma2), not O(1).
      CHECK(osc.eccentricity < 5.0 * gamma2);
      CHECK(std::abs(osc.inclination_rad - inc * deg) < 2.0 * gamma2);
    }
    CHECK(max_da == Approx(3.0 * gamma2 * a_thesis * s2).epsilon(0.01));  // u steps of 0.1 rad
  }
  CHECK(3.0 * gamma2 * a_thesis == Approx(9279).epsilon(1e-3));  // "a few km"
}

TEST_CASE("osculating states of one mean orbit share the J2 energy", "[numeric][mean_osc]") {
  // Independent physics check of the map: the energy v^2/2 + V_J2(r) is conserved by the J2
  // flow, and the true orbit passes (to first order) through the osculating states of every
  // point of its mean orbit. So along u the energy of mean_to_osculating's states must be
  // constant up to the first-order map's own error O(gamma2^2 mu/a), i.e. the spread must
  // shrink as a^-5 when a doubles; the short-period terms the map cancels are O(gamma2 mu/a)
  // (~2.4e4 m^2/s^2 at 7121 km: osc = mean shows them). Measured: 113.9 and 3.57 m^2/s^2.
  auto spread = [](double a, bool use_map) {
    double lo = 1e300, hi = -1e300;
    for (double u = 0; u < 2 * pi; u += 0.25) {
      const keplerian_elements m{a, 1e-3, 80.0 * deg, 0.0, 0.0, u};
      const cartesian_state s = to_cartesian(use_map ? mean_to_osculating(m) : m);
      const double r = s.position_m.norm(), sin_lat = s.position_m.z() / r;
      const double v_j2 = constants::mu_earth / r * constants::j2 * std::pow(constants::earth_radius_m / r, 2) *
                          (1.5 * sin_lat * sin_lat - 0.5);
      const double energy = 0.5 * s.velocity_mps.squaredNorm() - constants::mu_earth / r + v_j2;
      lo = std::min(lo, energy);
      hi = std::max(hi, energy);
    }
    return hi - lo;
  };
  const double mu_a = constants::mu_earth / a_thesis;
  const double with_map = spread(a_thesis, true), without = spread(a_thesis, false);
  UNSCOPED_INFO("energy spread with the map " << with_map << " m^2/s^2, without " << without);
  CHECK(with_map < 12.0 * gamma2 * gamma2 * mu_a);  // measured 10.8 gamma2^2 mu/a
  CHECK(without > 0.5 * gamma2 * mu_a);
  CHECK(with_map / spread(2.0 * a_thesis, true) == Approx(32.0).epsilon(0.02));  // second order: a^-5
}

TEST_CASE("mean/osculating domain errors", "[unit][mean_osc]") {
  const double i_crit = std::acos(std::sqrt(0.2));  // 63.43 deg
  CHECK_THROWS_AS(mean_to_osculating({a_thesis, 1e-3, i_crit, 0, 0, 0}), std::domain_error);
  CHECK_THROWS_WITH(mean_to_osculating({a_thesis, 1e-3, i_crit, 0, 0, 0}), Catch::Contains("critical inclination"));
  CHECK_THROWS_AS(mean_to_osculating({a_thesis, 1e-3, pi - i_crit, 0, 0, 0}), std::domain_error);
  CHECK_THROWS_AS(osculating_to_mean({a_thesis, 1e-3, i_crit, 0, 0, 0}), std::domain_error);
  // Close to critical with e > 0: the 1/(1 - 5 cos^2 i)^2 terms are no longer small.
  CHECK_THROWS_AS(mean_to_osculating({a_thesis, 0.05, i_crit + 1e-5, 0, 1, 0}), std::domain_error);
  // e >= 1, a <= 0.
  CHECK_THROWS_AS(mean_to_osculating({a_thesis, 1.0, 1.0, 0, 0, 0}), std::domain_error);
  CHECK_THROWS_AS(osculating_to_mean({a_thesis, 1.2, 1.0, 0, 0, 0}), std::domain_error);
  CHECK_THROWS_AS(mean_to_osculating({-1.0, 0.1, 1.0, 0, 0, 0}), std::domain_error);
  // Near-equatorial with e > 0: the 1/tan(i) term.
  CHECK_THROWS_AS(mean_to_osculating({a_thesis, 1e-3, 1e-8, 0, 0, 0}), std::domain_error);
  CHECK_THROWS_WITH(mean_to_osculating({a_thesis, 1e-3, 1e-8, 0, 0, 0}), Catch::Contains("equatorial"));
  CHECK_THROWS_AS(osculating_to_mean({a_thesis, 0.0, 0.0, 0, 0, 0}), std::domain_error);
  // Circular and equatorial mean orbit: the singular term is multiplied by e = 0; finite result.
  const keplerian_elements eq = mean_to_osculating({a_thesis, 0.0, 0.0, 0, 0, 1.0});
  CHECK(std::isfinite(eq.semi_major_axis_m));
  CHECK(std::isfinite(eq.mean_anomaly_rad));
  CHECK(eq.inclination_rad == 0.0);
}
