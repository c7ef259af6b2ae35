// The eccentric planner end to end (model: eccentric, model.md sec. 12): the
// semi-analytic shooting map against the Odeint propagation at high e, and plans flown in
// two-body truth: the thesis's cases, an e = 0.01 chief, and chiefs at e = 0.1, 0.3, 0.7;
// and the J2 planner on eccentric chiefs in J2 truth.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "config_rejection.hpp"
#include "io/case_config.hpp"
#include "ocp/shooting.hpp"
#include "solve/truth_check.hpp"

using namespace roeopt;

namespace {

std::string config_path(const std::string& name) { return std::string(ROEOPT_SOURCE_DIR) + "/configs/" + name; }

case_config load(const std::string& name, const std::vector<std::string>& overrides) {
  return load_case_config(config_path(name), overrides);
}

// Case C's ROE (a 5-km change) on an eccentric chief with perigee >= 500 km altitude, at
// 3e-4 m/s^2 (the measured cases), omega = 30 deg so that no term vanishes.
struct eccentric_case {
  double e, a_km;
  int revolutions;
};
std::vector<std::string> overrides_of(const eccentric_case& c) {
  return {"model=eccentric",
          "chief.eccentricity=" + std::to_string(c.e),
          "chief.semi_major_axis_km=" + std::to_string(c.a_km),
          "chief.arg_perigee_deg=30",
          "deputy.thrust_accel_mps2=3e-4",
          "maneuver.revolutions=" + std::to_string(c.revolutions)};
}

truth_options two_body(bool refine) {
  truth_options t;
  t.enabled = true;
  t.model = truth_model::two_body;
  t.refine = refine;
  t.tolerance_m = 0.01;
  return t;
}

}  // namespace

TEST_CASE("eccentric planner: the semi-analytic map equals the Odeint propagation at e = 0.1, 0.3, 0.7",
          "[crosscheck][eccentric]") {
  for (const eccentric_case ec :
       {eccentric_case{0.1, 7700, 2}, eccentric_case{0.3, 10000, 2}, eccentric_case{0.7, 23000, 2}}) {
    const case_config c = load("case-c-3d-12.7.yaml", overrides_of(ec));
    const solve_result r = solve(c.problem, c.solver, c.guess);
    INFO("e = " << ec.e << ": " << r.message);
    REQUIRE(r.status == solve_status::converged);
    integration_settings reference;
    reference.rel_tol = reference.abs_tol = 1e-13;  // the Odeint error well below the agreement asked
    const shooting_problem sh(c.problem, reference);
    vecx u = sh.unknowns_from_costates({r.lambda0, r.lambda_m0});
    for (int i = 0; i < u.size(); ++i) u(i) *= 1.0 + 1e-3 * ((i % 3) - 1 + 0.37 * i);  // off the optimum
    const auto semi = sh.evaluate(u, true);
    const auto ode = sh.evaluate_integrated(u, true);
    REQUIRE(semi.ok);
    REQUIRE(ode.ok);
    REQUIRE(semi.switch_times_s.size() == ode.switch_times_s.size());
    REQUIRE(!semi.switch_times_s.empty());
    for (std::size_t k = 0; k < semi.switch_times_s.size(); ++k)
      CHECK(std::abs(semi.switch_times_s[k] - ode.switch_times_s[k]) <= 1e-6);
    const int nd = c.problem.dimension;
    const double roe_difference = (semi.residual.head(nd) - ode.residual.head(nd)).lpNorm<Eigen::Infinity>();
    INFO("final ROE differ by " << roe_difference << " m, lambda_m by "
                                << std::abs(semi.residual(nd) - ode.residual(nd)));
    // As for the near-circular plant (burn_quadrature_test): 1e-7 m of a 5-km state, the
    // Odeint error at 1e-13 and its switch times' resolution (measured: 3e-9, 5e-9 and
    // 1.1e-8 m at e = 0.1, 0.3, 0.7). Panels of a revolution / 32 instead of rho / 4 leave
    // 1.0e-7 m at e = 0.7 (B's strip is 0.18 wide in M there).
    CHECK(roe_difference <= 1e-7);
    CHECK(std::abs(semi.residual(nd) - ode.residual(nd)) <= 1e-11);
    CHECK(std::abs(semi.mass_final_kg - ode.mass_final_kg) <= 1e-12 * c.problem.mass_kg);
    for (int col = 0; col <= nd; ++col)
      CHECK((semi.jacobian.col(col) - ode.jacobian.col(col)).norm() <= 1e-6 * ode.jacobian.col(col).norm() + 1e-9);
  }
}

TEST_CASE("eccentric planner: the thesis's B and C and an e = 0.01 chief land in two-body truth unrefined",
          "[numeric][eccentric][truth]") {
  struct item {
    const char* config;
    std::vector<std::string> overrides;
    double limit_m;  // the issue's: the circular-chief share (0.3 m), 0.5 m at e = 0.01
  };
  const item items[] = {
      {"case-b-planar-12.7.yaml", {"model=eccentric"}, 0.3},
      {"case-c-3d-12.7.yaml", {"model=eccentric"}, 0.3},
      {"case-c-3d-12.7.yaml", {"model=eccentric", "chief.eccentricity=0.01"}, 0.5},
  };
  for (const auto& it : items) {
    const case_config c = load(it.config, it.overrides);
    std::vector<std::string> keplerian = it.overrides;
    keplerian[0] = "model=keplerian";
    const case_config k = load(it.config, keplerian);
    const solve_result r = solve_with_truth(c.problem, c.solver, c.guess, two_body(false));
    const solve_result kr = solve_with_truth(k.problem, k.solver, k.guess, two_body(false));
    REQUIRE(r.truth);
    REQUIRE(kr.truth);
    INFO(it.config << " " << it.overrides.back() << ": eccentric misses " << r.truth->terminal_error_m
                   << " m, keplerian " << kr.truth->terminal_error_m << " m; " << r.message);
    REQUIRE(r.status == solve_status::converged);
    CHECK(r.checks.all_ok());
    CHECK(r.optimality_gap < 1e-3);
    CHECK(r.truth->terminal_error_m <= it.limit_m);
    // Both plans are the same transfer (the Keplerian one neglects e = 0.001 or 0.01).
    CHECK(std::abs(r.delta_v_mps - kr.delta_v_mps) < 0.01 * kr.delta_v_mps);
    CHECK(kr.truth->terminal_error_m > 3 * r.truth->terminal_error_m);  // what the eccentricity cost
  }
}

TEST_CASE("eccentric planner: chiefs at e = 0.1, 0.3, 0.7 converge, land within 2 m per 10 km and refine to 1 cm",
          "[numeric][eccentric][truth]") {
  for (const eccentric_case ec :
       {eccentric_case{0.1, 7700, 2}, eccentric_case{0.3, 10000, 4}, eccentric_case{0.7, 23000, 2}}) {
    const case_config c = load("case-c-3d-12.7.yaml", overrides_of(ec));
    REQUIRE(c.problem.chief.semi_major_axis_m * (1 - ec.e) - constants::earth_radius_m >= 500e3);
    const solve_result plain = solve_with_truth(c.problem, c.solver, c.guess, two_body(false));
    const solve_result refined = solve_with_truth(c.problem, c.solver, c.guess, two_body(true));
    REQUIRE(plain.truth);
    REQUIRE(refined.truth);
    const double change_m = (c.problem.roe_final_m - c.problem.roe_initial_m).head(c.problem.dimension).norm();
    INFO("e = " << ec.e << ", " << ec.revolutions << " revs, ROE change " << change_m << " m: misses "
                << plain.truth->terminal_error_m << " m, refined " << refined.truth->terminal_error_m << " m in "
                << refined.truth->refine_iterations << " rounds; " << refined.message);
    REQUIRE(plain.status == solve_status::converged);
    CHECK(plain.checks.all_ok());
    CHECK(plain.truth->terminal_error_m <= 2.0 * change_m / 10e3);
    CHECK(refined.status == solve_status::converged);
    CHECK(refined.truth->terminal_error_m <= 0.01);
  }
}

TEST_CASE("eccentric planner: bad chiefs are refused naming the key (exit 65 at the CLI)", "[unit][eccentric]") {
  auto rejected = [](const std::vector<std::string>& overrides, const std::string& key, const std::string& rule) {
    test::require_overrides_rejected(config_path("case-c-3d-12.7.yaml"), overrides, key, rule);
  };
  rejected({"model=eccentric", "chief.eccentricity=1"}, "chief.eccentricity", "must be in [0, 1)");
  rejected({"model=eccentric", "chief.eccentricity=1.5"}, "chief.eccentricity", "must be in [0, 1)");
  rejected({"model=eccentric", "chief.eccentricity=0.2"}, "chief.eccentricity", "below the Earth's surface");
  rejected({"model=eccentric", "chief.eccentricity=0.1", "chief.inclination_deg=0"}, "chief.inclination_deg",
           "model eccentric: a 3D case on an equatorial chief");
}

TEST_CASE("refinement stops early and reports diverged when a round misses by more than the last", "[numeric][truth]") {
  // The near-circular planner on an e = 0.7 chief: its plant is wrong by kilometres, the
  // shifted targets do not converge, and refinement stops at the first round whose miss
  // grows instead of running all max_rounds.
  std::vector<std::string> overrides = overrides_of({0.7, 23000, 2});
  overrides[0] = "model=keplerian";
  const case_config c = load("case-c-3d-12.7.yaml", overrides);
  const solve_result r = solve_with_truth(c.problem, c.solver, c.guess, two_body(true));
  REQUIRE(r.truth);
  INFO(r.message);
  CHECK(r.status == solve_status::failed);
  CHECK(r.truth->diverged);
  const auto& history = r.truth->refine_history_m;
  REQUIRE(history.size() >= 2);
  CHECK(history.size() == static_cast<std::size_t>(r.truth->refine_iterations) + 1);
  CHECK(history.back() > history[history.size() - 2]);
  for (std::size_t k = 1; k + 1 < history.size(); ++k) CHECK(history[k] <= history[k - 1]);
  CHECK(r.truth->refine_iterations < c.truth.max_rounds);
  CHECK(r.message.find("refinement diverged") != std::string::npos);
  // A case that lands keeps diverged false, with its history ending below the tolerance.
  const case_config b = load("case-c-3d-12.7.yaml", {});
  const solve_result lands = solve_with_truth(b.problem, b.solver, b.guess, two_body(true));
  REQUIRE(lands.truth);
  CHECK_FALSE(lands.truth->diverged);
  REQUIRE(lands.truth->refine_history_m.size() == static_cast<std::size_t>(lands.truth->refine_iterations) + 1);
  CHECK(lands.truth->refine_history_m.back() <= 0.01);
}

TEST_CASE("J2 planner with an eccentric chief: e = 0.05 and 0.1 land in J2 truth as near-circular ones do",
          "[numeric][j2][truth]") {
  // The J2 plant for any e (model.md sec. 10: eta, the STM's e-terms, B_mean following the
  // chief's perigee) on case C's ROE. Measured unrefined misses in J2 truth: 0.14 m at
  // e = 0.001 and 0.37 m at e = 0.1, the linearisation's second-order share about the
  // chief; the near-circular plant (eta = 1, no e-terms, perigee frozen) missed by 0.34 m
  // at e = 0.1 and 2.4 m at e = 0.3 on the same case. Bound: 0.6 m per 5 km of change.
  truth_options j2_truth;
  j2_truth.enabled = true;
  j2_truth.model = truth_model::j2;
  j2_truth.tolerance_m = 0.01;
  for (const eccentric_case ec : {eccentric_case{0.05, 7400, 2}, eccentric_case{0.1, 7700, 2}}) {
    std::vector<std::string> overrides = overrides_of(ec);
    overrides[0] = "model=j2";
    const case_config c = load("case-c-3d-12.7.yaml", overrides);
    const solve_result plain = solve_with_truth(c.problem, c.solver, c.guess, j2_truth);
    truth_options refine = j2_truth;
    refine.refine = true;
    const solve_result refined = solve_with_truth(c.problem, c.solver, c.guess, refine);
    REQUIRE(plain.truth);
    REQUIRE(refined.truth);
    const double change_m = (c.problem.roe_final_m - c.problem.roe_initial_m).head(c.problem.dimension).norm();
    INFO("e = " << ec.e << ": J2-truth miss " << plain.truth->terminal_error_m << " m, refined "
                << refined.truth->terminal_error_m << " m in " << refined.truth->refine_iterations << " rounds");
    REQUIRE(plain.status == solve_status::converged);
    CHECK(plain.checks.all_ok());
    CHECK(plain.truth->terminal_error_m <= 0.6 * change_m / 5e3);
    CHECK(refined.status == solve_status::converged);
    CHECK(refined.truth->terminal_error_m <= 0.01);
  }
}
