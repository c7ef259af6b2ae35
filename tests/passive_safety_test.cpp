// Passive safety (solve/passive_safety.hpp; D'Amico & Montenbruck 2006): the closed-form
// minimum radial-normal distance against a brute-force minimisation over one revolution,
// its parallel and perpendicular limits and the ARTMS test data, the e/i angle, and the
// path minimum of a solved transfer against an independent dense sampling.
#include <catch2/catch.hpp>

#include <algorithm>
#include <boost/math/tools/minima.hpp>
#include <cmath>
#include <random>

#include "core/constants.hpp"
#include "io/case_config.hpp"
#include "io/sweep_table.hpp"
#include "solve/passive_safety.hpp"
#include "test_problems.hpp"

using namespace roeopt;

namespace {

vec6 roe(double ex, double ey, double ix, double iy) {
  vec6 x;
  x << 0, 0, ex, ey, ix, iy;
  return x;
}

// The R-N distance at argument of latitude u (next-wave.md sec. 4), X = a_c * ROE [m].
double rn_distance(const vec6& x, double u) {
  const double r = -(x[roe_ex] * std::cos(u) + x[roe_ey] * std::sin(u));
  const double n = x[roe_ix] * std::sin(u) - x[roe_iy] * std::cos(u);
  return std::hypot(r, n);
}

// Brute force: the lowest of 720 samples over one revolution brackets the global
// minimum; Brent's method (Boost) then minimises inside the bracket to full precision.
// The squared distance is a trigonometric polynomial of degree 2 in u (two minima per
// revolution, symmetric under u -> u + pi), so a 0.5-deg grid cannot put the global
// minimum outside the bracket of its lowest sample.
double brute_force_min(const vec6& x) {
  constexpr int grid = 720;
  int best = 0;
  for (int k = 1; k < grid; ++k)
    if (rn_distance(x, constants::two_pi * k / grid) < rn_distance(x, constants::two_pi * best / grid)) best = k;
  const double h = constants::two_pi / grid;
  const auto found = boost::math::tools::brent_find_minima([&](double u) { return rn_distance(x, u); }, h * (best - 1),
                                                           h * (best + 1), 52);
  return found.second;
}

}  // namespace

TEST_CASE("passive safety: the closed-form R-N minimum matches a brute-force minimisation to 1e-9", "[unit][safety]") {
  std::mt19937_64 rng(20060301);
  std::uniform_real_distribution<double> component(-1000.0, 1000.0);
  double worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const vec6 x = roe(component(rng), component(rng), component(rng), component(rng));
    const double closed = min_rn_distance_m(x), brute = brute_force_min(x);
    // Relative to the orbit's size: Brent's tolerance is 2^-26 in u (sqrt of the machine
    // epsilon, the best a minimiser of a smooth function can locate u); the distance is
    // quadratic in the error of u at an interior minimum, so the value is at rounding level.
    const double scale = std::max(x.tail<4>().norm(), 1.0);
    worst = std::max(worst, std::abs(closed - brute) / scale);
  }
  CHECK(worst < 1e-9);
}

TEST_CASE("passive safety: parallel vectors give a min(|de|, |di|), perpendicular ones 0", "[unit][safety]") {
  // Parallel and antiparallel (both are e/i separation).
  CHECK(min_rn_distance_m(roe(300, 400, 120, 160)) == Approx(200.0).epsilon(1e-14));  // |de| 500, |di| 200
  CHECK(min_rn_distance_m(roe(300, 400, -120, -160)) == Approx(200.0).epsilon(1e-14));
  CHECK(min_rn_distance_m(roe(-30, 0, -700, 0)) == Approx(30.0).epsilon(1e-14));
  // Perpendicular: R and N vanish together once a revolution.
  CHECK(min_rn_distance_m(roe(300, 400, -400, 300)) == 0.0);
  // (Brent locates u to 2^-26 |u|, about sqrt of the machine epsilon relative to u <= 2 pi;
  // at a zero the distance is V-shaped in u, of slope |de| = 500 m, so it is resolved to
  // 500 m * 2 pi * 2^-26 = 4.7e-5 m, not better.)
  CHECK(brute_force_min(roe(300, 400, -400, 300)) < 500 * constants::two_pi * std::ldexp(1.0, -26));
  // Equal magnitudes, parallel: |de + di| |de - di| = 0, still a |de|.
  CHECK(min_rn_distance_m(roe(100, 0, 100, 0)) == Approx(100.0).epsilon(1e-14));
  // No vectors at all: the relative orbit is a point at the origin.
  CHECK(min_rn_distance_m(roe(0, 0, 0, 0)) == 0.0);
}

TEST_CASE("passive safety: the ARTMS test data (Starling, table 2)", "[unit][safety]") {
  // a_c [da, dlambda, dex, dey, dix, diy] in metres; the table gives one decimal.
  vec6 sv2, sv3;
  sv2 << 23, -52266, -471, -523, 35, 1811;
  sv3 << -30, 155320, -297, -315, 16, 1144;
  CHECK(min_rn_distance_m(sv2) == Approx(514.2).margin(0.05));
  CHECK(min_rn_distance_m(sv3) == Approx(308.4).margin(0.05));
  CHECK(brute_force_min(sv2) == Approx(min_rn_distance_m(sv2)).epsilon(1e-12));
}

TEST_CASE("passive safety: the e/i separation angle", "[unit][safety]") {
  CHECK(ei_separation_angle_deg(roe(300, 400, 120, 160)) == Approx(0.0).margin(1e-12));
  CHECK(ei_separation_angle_deg(roe(300, 400, -120, -160)) == Approx(180.0).epsilon(1e-14));
  CHECK(ei_separation_angle_deg(roe(300, 400, -400, 300)) == Approx(90.0).epsilon(1e-14));
  CHECK(ei_separation_angle_deg(roe(1, 0, 1, 1)) == Approx(45.0).epsilon(1e-14));
  CHECK(std::isnan(ei_separation_angle_deg(roe(300, 400, 0, 0))));
}

TEST_CASE("passive safety: the path minimum of a solved transfer against a dense sampling", "[numeric][safety]") {
  // Case C geometry with an initial i vector nearly perpendicular to e (an unsafe start)
  // and a final one parallel to it: the R-N minimum changes along the transfer.
  transfer_problem p = test::thesis_rendezvous(2e-4, true);
  p.roe_initial_m << 50, -10000, 230, -50, 40, 150;
  p.roe_final_m << 0, -5000, 150, 0, 90, 0;
  const solver_options options;
  solve_result r = solve(p, options);
  REQUIRE(r.status == solve_status::converged);
  add_passive_safety(p, options, safety_options{}, r);
  REQUIRE(r.safety);
  const safety_report& s = *r.safety;
  // At tf: the closed form of the reached ROE (the target to the terminal tolerance).
  const trajectory_samples dense = sample_trajectory(p, options, r, 40001);
  REQUIRE(dense.roe_m.size() > 40000);
  CHECK(s.min_rn_distance_m == Approx(min_rn_distance_m(dense.roe_m.back())).margin(1e-6));
  CHECK(s.min_rn_distance_m == Approx(min_rn_distance_m(p.roe_final_m)).margin(1e-3));
  CHECK(s.ei_angle_deg == Approx(0.0).margin(1e-3));
  // Along the path: no dense sample lies below the reported minimum (to rounding), and
  // the reported minimum is not below the dense minimum by more than the dense grid's
  // largest step between neighbours (the most the function moves between its samples).
  double dense_min = INFINITY, largest_step = 0;
  for (std::size_t i = 0; i < dense.roe_m.size(); ++i) {
    const double d = min_rn_distance_m(dense.roe_m[i]);
    dense_min = std::min(dense_min, d);
    if (i) largest_step = std::max(largest_step, std::abs(d - min_rn_distance_m(dense.roe_m[i - 1])));
  }
  INFO("path minimum " << s.path_min_rn_distance_m << " m at " << s.path_min_time_s << " s; dense " << dense_min);
  CHECK(s.path_min_rn_distance_m <= dense_min + 1e-9);
  CHECK(s.path_min_rn_distance_m >= dense_min - largest_step);
  CHECK(s.path_min_rn_distance_m <= std::min(min_rn_distance_m(p.roe_initial_m), s.min_rn_distance_m));
  CHECK(s.path_time_resolution_s < 1e-3);
  CHECK_FALSE(s.passively_safe);  // no requirement, no verdict
}

TEST_CASE("passive safety: a requirement gives the verdict and a warning", "[numeric][safety]") {
  transfer_problem p = test::thesis_rendezvous(2e-4, true);
  const solver_options options;
  const solve_result plain = solve(p, options);
  REQUIRE(plain.status == solve_status::converged);
  // Case C starts with di = 0: R and N vanish together at t = 0, so nothing is safe.
  solve_result strict = plain;
  add_passive_safety(p, options, safety_options{50.0}, strict);
  REQUIRE(strict.safety);
  CHECK(strict.safety->path_min_rn_distance_m == Approx(0.0).margin(1e-9));
  REQUIRE(strict.safety->passively_safe);
  CHECK_FALSE(*strict.safety->passively_safe);
  REQUIRE(strict.warnings.size() == plain.warnings.size() + 1);
  CHECK_THAT(strict.warnings.back(), Catch::Contains("not passively safe"));
  // A start and an end with e/i separation (parallel vectors): the verdict follows the
  // path minimum, safe for a requirement below it and not above it.
  p.roe_initial_m << 50, -10000, 230, 0, 200, 0;
  p.roe_final_m << 0, -5000, 150, 0, 90, 0;
  solve_result separated = solve(p, options);
  REQUIRE(separated.status == solve_status::converged);
  solve_result probe = separated;
  add_passive_safety(p, options, safety_options{}, probe);
  const double worst = probe.safety->path_min_rn_distance_m;
  INFO("path minimum " << worst << " m at t = " << probe.safety->path_min_time_s << " s");
  REQUIRE(worst > 0);
  CHECK(worst < min_rn_distance_m(p.roe_final_m));  // the transfer passes closer than either end
  solve_result safe = separated, unsafe = separated;
  add_passive_safety(p, options, safety_options{0.5 * worst}, safe);
  add_passive_safety(p, options, safety_options{2.0 * worst}, unsafe);
  REQUIRE(safe.safety->passively_safe);
  REQUIRE(unsafe.safety->passively_safe);
  CHECK(*safe.safety->passively_safe);
  CHECK_FALSE(*unsafe.safety->passively_safe);
  CHECK(safe.warnings.size() == separated.warnings.size());
  CHECK(unsafe.warnings.size() == separated.warnings.size() + 1);
}

TEST_CASE("passive safety: config safety.min_rn_distance_m is checked", "[unit][safety]") {
  const std::string base = std::string(ROEOPT_SOURCE_DIR) + "/configs/case-c-3d-25.4.yaml";
  const case_config ok = load_case_config(base, {"safety.min_rn_distance_m=25"});
  REQUIRE(ok.safety.min_rn_distance_m);
  CHECK(*ok.safety.min_rn_distance_m == 25.0);
  CHECK_THAT(ok.resolved_yaml, Catch::Contains("safety:\n  min_rn_distance_m: 25"));
  CHECK_FALSE(load_case_config(base).safety.min_rn_distance_m);
  try {
    load_case_config(base, {"safety.min_rn_distance_m=-5"});
    FAIL("a negative distance was accepted");
  } catch (const config_error& error) {
    CHECK(error.key() == "safety.min_rn_distance_m");
    CHECK_THAT(error.rule(), Catch::Contains("must be positive"));
  }
}

TEST_CASE("passive safety: a schema-3 sweep table reads with the safety columns missing", "[unit][safety]") {
  // The fuzz corpus's smoke table was written by schema 3, before the safety columns.
  const sweep_table table = read_table(std::string(ROEOPT_SOURCE_DIR) + "/tests/fuzz/corpus/table/smoke.h5");
  REQUIRE(!table.rows.empty());
  for (const auto& row : table.rows) {
    CHECK_FALSE(row.min_rn_distance_m);
    CHECK_FALSE(row.ei_angle_deg);
    CHECK_FALSE(row.path_min_rn_distance_m);
    CHECK_FALSE(row.passively_safe);
  }
  CHECK(std::any_of(table.rows.begin(), table.rows.end(), [](const auto& row) { return row.delta_v_mps.has_value(); }));
}

TEST_CASE("passive safety: a sample at exactly 0 is the path minimum, located exactly", "[numeric][safety]") {
  // No distance is below 0: where a sample is 0 the search stops there, with resolution 0.
  const solver_options options;
  const auto assessed = [&](const transfer_problem& problem) {
    solve_result r = solve(problem, options);
    REQUIRE(r.status == solve_status::converged);
    add_passive_safety(problem, options, safety_options{}, r);
    REQUIRE(r.safety);
    CHECK(r.safety->path_min_rn_distance_m == 0.0);
    CHECK(r.safety->path_min_time_s == 0.0);
    CHECK(r.safety->path_time_resolution_s == 0.0);
    return r;
  };
  // A planar transfer (di = 0) is at 0 all the way, so its first sample is a minimum.
  const transfer_problem planar = test::thesis_rendezvous(2e-4, false);
  const solve_result r = assessed(planar);
  const trajectory_samples dense = sample_trajectory(planar, options, r, 4001);
  REQUIRE(dense.roe_m.size() > 4000);
  double largest = 0;
  for (const vec6& x : dense.roe_m) largest = std::max(largest, min_rn_distance_m(x));
  CHECK(largest == 0.0);
  // Case C starts with di = 0: 0 at t = 0, the same minimum the refinement found there.
  assessed(test::thesis_rendezvous(2e-4, true));
}
