// Orbital elements, Cartesian states and ROE (model.md sec. 2, 9): round trips, conventions
// at e = 0 and i = 0, the RTN basis, and the domain errors.
#include "dynamics/orbital_elements.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/constants.hpp"

using namespace roeopt;
using constants::deg;
using constants::pi;

namespace {

// The thesis's chief for cases B and C (thesis-cases.md): a = 7121 km, e = 0.001, i = 80 deg.
const keplerian_elements thesis_chief{7121e3, 0.001, 80.0 * deg, 0.0, 0.0, 0.0};

double angle_diff(double x, double y) { return std::abs(wrap_pi(x - y)); }

// Elements compared through the nonsingular set (a, e cos w, e sin w, i, Omega, u = w + M),
// which is what the state depends on smoothly whatever e.
void check_same_orbit(const keplerian_elements& x, const keplerian_elements& y, double tol) {
  CHECK(std::abs(x.semi_major_axis_m - y.semi_major_axis_m) <= tol * y.semi_major_axis_m);
  CHECK(std::abs(x.eccentricity * std::cos(x.arg_perigee_rad) - y.eccentricity * std::cos(y.arg_perigee_rad)) <= tol);
  CHECK(std::abs(x.eccentricity * std::sin(x.arg_perigee_rad) - y.eccentricity * std::sin(y.arg_perigee_rad)) <= tol);
  CHECK(std::abs(x.inclination_rad - y.inclination_rad) <= tol);
  // Omega only matters through sin i on a near-equatorial orbit.
  CHECK(angle_diff(x.raan_rad, y.raan_rad) * std::sin(y.inclination_rad) <= tol);
  CHECK(angle_diff(x.arg_perigee_rad + x.mean_anomaly_rad + x.raan_rad,
                   y.arg_perigee_rad + y.mean_anomaly_rad + y.raan_rad) <= tol);
}

std::vector<keplerian_elements> test_orbits() {
  std::vector<keplerian_elements> v = {
      thesis_chief,
      {7121e3, 0.0, 80.0 * deg, 0.3, 0.0, 1.0},  // circular (case A's chief is circular)
      {7121e3, 1e-3, 98.0 * deg, 4.0, 2.0, 5.0},
      {9000e3, 0.3, 30.0 * deg, 1.0, 3.0, 0.2},
      {7000e3, 0.01, 1e-7, 0.5, 1.0, 2.0},        // near-equatorial
      {7000e3, 0.01, 0.0, 0.0, 1.0, 2.0},         // equatorial: raan 0 by convention
      {7000e3, 0.05, 90.0 * deg, 2.0, 1.0, 3.0},  // polar
      {7000e3, 0.0, 0.0, 0.0, 0.0, 2.5},          // circular equatorial
      {7000e3, 0.02, pi, 0.0, 1.0, 2.0},          // retrograde equatorial
      {42164e3, 0.7, 63.4 * deg, 5.0, 4.0, 3.1},
  };
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> a(6800e3, 40000e3), e(0.0, 0.8), i(0.0, pi), ang(0.0, 2.0 * pi);
  for (int k = 0; k < 40; ++k) v.push_back({a(rng), e(rng), i(rng), ang(rng), ang(rng), ang(rng)});
  return v;
}

}  // namespace

TEST_CASE("Kepler's equation is solved to rounding in every branch", "[unit][elements]") {
  for (double e : {0.0, 1e-3, 0.3, 0.9, 0.999}) {
    for (double m = -10.0; m <= 10.0; m += 0.37) {
      const double big_e = eccentric_anomaly(m, e);
      // Rounding of E - e sin E with |E| <= 10: a few ulp of 10.
      CHECK(std::abs(big_e - e * std::sin(big_e) - m) < 1e-14);
      CHECK(std::abs(big_e - m) <= e + 1e-15);  // same 2 pi branch as M
      CHECK(std::abs(mean_anomaly_from_true(true_anomaly_from_mean(m, e), e) - m) < 1e-12);
    }
  }
  CHECK_THROWS_AS(eccentric_anomaly(1.0, 1.0), std::domain_error);
  CHECK_THROWS_AS(eccentric_anomaly(1.0, -0.1), std::domain_error);
}

TEST_CASE("elements -> Cartesian -> elements round trip", "[unit][elements]") {
  double worst_pos = 0, worst_vel = 0;
  for (const keplerian_elements& k : test_orbits()) {
    const cartesian_state s = to_cartesian(k);
    // Vis-viva and the angular momentum: independent checks of to_cartesian.
    const double r = s.position_m.norm();
    CHECK(s.velocity_mps.squaredNorm() ==
          Approx(constants::mu_earth * (2.0 / r - 1.0 / k.semi_major_axis_m)).epsilon(1e-12));
    const vec3 h = s.position_m.cross(s.velocity_mps);
    CHECK(h.norm() ==
          Approx(std::sqrt(constants::mu_earth * k.semi_major_axis_m * (1 - k.eccentricity * k.eccentricity)))
              .epsilon(1e-12));
    CHECK(std::acos(std::clamp(h.z() / h.norm(), -1.0, 1.0)) == Approx(k.inclination_rad).margin(1e-7));

    const keplerian_elements back = to_elements(s);
    // 1e-9 relative (the brief): the conversion loses a few ulp per operation, far below it.
    check_same_orbit(back, k, 1e-9);
    if (k.eccentricity > 1e-2 && std::sin(k.inclination_rad) > 1e-2) {
      CHECK(angle_diff(back.arg_perigee_rad, k.arg_perigee_rad) < 1e-9);
      CHECK(angle_diff(back.mean_anomaly_rad, k.mean_anomaly_rad) < 1e-9);
      CHECK(angle_diff(back.raan_rad, k.raan_rad) < 1e-9);
    }
    const cartesian_state s2 = to_cartesian(back);
    worst_pos = std::max(worst_pos, (s2.position_m - s.position_m).norm() / r);
    worst_vel = std::max(worst_vel, (s2.velocity_mps - s.velocity_mps).norm() / s.velocity_mps.norm());
  }
  // Measured ~1e-15: rounding only.
  CHECK(worst_pos < 1e-12);
  CHECK(worst_vel < 1e-12);
}

TEST_CASE("conventions at e = 0 and i = 0", "[unit][elements]") {
  const keplerian_elements circ{7121e3, 0.0, 80.0 * deg, 0.3, 0.0, 1.0};
  const keplerian_elements back = to_elements(to_cartesian(circ));
  CHECK(back.eccentricity < 1e-15);  // rounding of the eccentricity vector
  CHECK(angle_diff(back.arg_perigee_rad + back.mean_anomaly_rad, 1.0) < 1e-12);

  const keplerian_elements eq{7000e3, 0.01, 0.0, 0.0, 1.0, 2.0};
  const keplerian_elements back_eq = to_elements(to_cartesian(eq));
  CHECK(back_eq.inclination_rad == 0.0);
  CHECK(back_eq.raan_rad == 0.0);  // node on the x axis by convention
  CHECK(angle_diff(back_eq.arg_perigee_rad, 1.0) < 1e-12);
  CHECK(angle_diff(back_eq.mean_anomaly_rad, 2.0) < 1e-12);

  // Exactly circular and equatorial: both conventions, u = M is the true longitude.
  const cartesian_state s{{7000e3, 0, 0}, {0, std::sqrt(constants::mu_earth / 7000e3), 0}};
  const keplerian_elements k = to_elements(s);
  CHECK(k.inclination_rad == 0.0);
  CHECK(k.raan_rad == 0.0);
  CHECK(k.eccentricity < 1e-15);
  CHECK(angle_diff(k.arg_perigee_rad + k.mean_anomaly_rad, 0.0) < 1e-15);
}

TEST_CASE("non-elliptic inputs throw domain_error", "[unit][elements]") {
  CHECK_THROWS_AS(to_cartesian({7000e3, 1.0, 0.5, 0, 0, 0}), std::domain_error);
  CHECK_THROWS_AS(to_cartesian({7000e3, 1.5, 0.5, 0, 0, 0}), std::domain_error);
  CHECK_THROWS_AS(to_cartesian({-7000e3, 0.1, 0.5, 0, 0, 0}), std::domain_error);
  CHECK_THROWS_AS(to_cartesian({7000e3, 0.1, NAN, 0, 0, 0}), std::domain_error);
  const double v_esc = std::sqrt(2.0 * constants::mu_earth / 7000e3);
  CHECK_THROWS_AS(to_elements({{7000e3, 0, 0}, {0, 1.01 * v_esc, 0}}), std::domain_error);  // hyperbolic
  CHECK_THROWS_AS(to_elements({{7000e3, 0, 0}, {1000, 0, 0}}), std::domain_error);          // rectilinear
  CHECK_THROWS_AS(to_elements({{0, 0, 0}, {0, 7000, 0}}), std::domain_error);
  CHECK_THROWS_WITH(to_elements({{7000e3, 0, 0}, {0, 1.01 * v_esc, 0}}), Catch::Contains("not an elliptic orbit"));
}

TEST_CASE("rtn_basis: r-hat radial, n-hat along r x v, right-handed", "[unit][elements]") {
  const cartesian_state s = to_cartesian(thesis_chief);
  const Eigen::Matrix3d m = rtn_basis(s);
  CHECK((m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(m.determinant() == Approx(1.0).epsilon(1e-15));
  CHECK((m.col(0) - s.position_m.normalized()).norm() < 1e-15);
  CHECK((m.col(2) - s.position_m.cross(s.velocity_mps).normalized()).norm() < 1e-15);
  CHECK(m.col(1).dot(s.velocity_mps) > 0.0);  // along-track points forwards
}

TEST_CASE("ROE <-> deputy elements: the thesis case and random ones", "[unit][elements]") {
  // Thesis cases B/C initial ROE [m] (thesis-cases.md).
  const vec6 x0 = (vec6() << 50, -10000, 230, -50, 89.986, 1.571).finished();
  const keplerian_elements dep = deputy_from_roe(thesis_chief, x0);
  CHECK(dep.semi_major_axis_m == 7121e3 + 50);
  // Exact inverse: rounding of a_c * (difference of O(1) angles) is ~1e-9 m at a = 7e6 m.
  CHECK((roe_from_elements(thesis_chief, dep) - x0).cwiseAbs().maxCoeff() < 1e-8);
  // The deputy's state differs from the chief's by ~ |X| (10 km of along-track).
  const double sep = (to_cartesian(dep).position_m - to_cartesian(thesis_chief).position_m).norm();
  CHECK(sep == Approx(10000).epsilon(0.05));

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ang(0.0, 2.0 * pi), inc(0.1, pi - 0.1), ecc(0.0, 0.1);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const keplerian_elements c{7000e3 + 1e6 * u(rng), ecc(rng), inc(rng), ang(rng), ang(rng), ang(rng)};
    vec6 x;
    for (int j = 0; j < 6; ++j) x(j) = 20000.0 * u(rng);
    const keplerian_elements d = deputy_from_roe(c, x);
    worst = std::max(worst, (roe_from_elements(c, d) - x).cwiseAbs().maxCoeff());
    // And the other way: elements -> ROE -> elements is the same deputy orbit.
    check_same_orbit(deputy_from_roe(c, roe_from_elements(c, d)), d, 1e-12);
  }
  // Measured 1.6e-8 m: theta up to 4 pi has an ulp of 1.8e-15 rad, times a_c <= 8e6 m is
  // 1.4e-8 m per rounding; 1e-7 m allows a few.
  CHECK(worst < 1e-7);
}

TEST_CASE("ROE of a circular or equatorial chief, and the domain errors", "[unit][elements]") {
  // Circular chief: the deputy's e-vector is (dex, dey) itself.
  const keplerian_elements circ{7121e3, 0.0, 80.0 * deg, 0.0, 0.0, 0.3};
  const vec6 x = (vec6() << 10, 20, 30, -40, 50, 60).finished();
  const keplerian_elements d = deputy_from_roe(circ, x);
  CHECK(d.eccentricity == Approx(50.0 / 7121e3).epsilon(1e-14));
  CHECK((roe_from_elements(circ, d) - x).cwiseAbs().maxCoeff() < 1e-8);
  // Zero ROE on a circular chief: e_d = 0 and the convention omega_d = 0 (no NaN).
  const keplerian_elements same = deputy_from_roe(circ, vec6::Zero());
  CHECK(same.eccentricity == 0.0);
  CHECK(same.arg_perigee_rad == 0.0);

  // Equatorial chief: diy = 0 is fine, diy != 0 is impossible.
  const keplerian_elements eq{7121e3, 0.001, 0.0, 0.0, 0.0, 0.0};
  vec6 y = x;
  y(roe_iy) = 0.0;
  y(roe_ix) = 50.0;
  CHECK_NOTHROW(deputy_from_roe(eq, y));
  CHECK_THROWS_AS(deputy_from_roe(eq, x), std::domain_error);
  CHECK_THROWS_WITH(deputy_from_roe(eq, x), Catch::Contains("equatorial"));
  // i_d < 0, e_d >= 1, a_d <= 0.
  vec6 neg_i = vec6::Zero();
  neg_i(roe_ix) = -100.0;
  CHECK_THROWS_AS(deputy_from_roe(eq, neg_i), std::domain_error);
  vec6 big_e = vec6::Zero();
  big_e(roe_ex) = 7121e3;
  CHECK_THROWS_AS(deputy_from_roe(thesis_chief, big_e), std::domain_error);
  vec6 neg_a = vec6::Zero();
  neg_a(roe_a) = -8000e3;
  CHECK_THROWS_AS(deputy_from_roe(thesis_chief, neg_a), std::domain_error);
  CHECK_THROWS_AS(deputy_from_roe({7121e3, 1.0, 1.0, 0, 0, 0}, vec6::Zero()), std::domain_error);
}

TEST_CASE("ROE angle differences are wrapped to (-pi, pi]", "[unit][elements]") {
  keplerian_elements c = thesis_chief;
  c.mean_anomaly_rad = 2.0 * pi - 1e-4;
  keplerian_elements d = c;
  d.mean_anomaly_rad = 1e-4;  // 2e-4 rad ahead across the 2 pi seam
  const vec6 x = roe_from_elements(c, d);
  CHECK(x(roe_l) == Approx(7121e3 * 2e-4).epsilon(1e-9));
  d = c;
  d.raan_rad = c.raan_rad - 1e-5 + 2.0 * pi;
  CHECK(roe_from_elements(c, d)(roe_iy) == Approx(-7121e3 * 1e-5 * std::sin(c.inclination_rad)).epsilon(1e-9));
}
