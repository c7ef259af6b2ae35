// The sun-synchronous J2 rephasing map (sweeps/sso-j2-map.yaml) next to its free drift,
// and refinement's stopping rule and its fallback. The full map, plain and refined in J2 truth, is
// scripts/sso-j2-map-check.sh (a few minutes); here the grid points that failed
// before the impulsive-dual start, and their mirror images, in a few seconds.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "io/case_config.hpp"
#include "solve/truth_check.hpp"

using namespace roeopt;

namespace {

case_config sso_point(double delta_a_m, double d_m, const char* model = "j2") {
  const std::string a = std::to_string(delta_a_m);
  return load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/rephasing-750km-sso-j2.yaml",
                          {std::string("model=") + model, "maneuver.roe_initial_m[0]=" + a,
                           "maneuver.roe_final_m[0]=" + a, "maneuver.roe_final_m[1]=" + std::to_string(d_m)});
}

// The grid points of the map (41 x 161) that came back failed with model: j2 (singular
// shooting Jacobian), their mirror images, and one more 5 m from the free drift.
const std::vector<std::pair<double, double>> near_free_drift = {{-170, 3200}, {170, -3200}, {-160, 3000}, {160, -3000},
                                                                {-10, 200},   {10, -200},   {-170, 3190}};

truth_options refine_in_j2(double tolerance_m = 0.01) {
  truth_options t;
  t.enabled = true;
  t.model = truth_model::j2;
  t.refine = true;
  t.tolerance_m = tolerance_m;
  return t;
}

}  // namespace

TEST_CASE("SSO J2 map: the points metres from the free drift converge with every check", "[crosscheck][sso]") {
  for (const auto& [da, d] : near_free_drift) {
    const case_config c = sso_point(da, d);
    // The point is in the free drift's neighbourhood of the J2 plant's own transition
    // matrix (its free drift is not -6 pi da: 0.28 % off, 9 m at da = 170 m).
    const double required = c.problem.required_change().head(c.problem.dimension).lpNorm<Eigen::Infinity>();
    const solve_result r = solve(c.problem, c.solver);
    INFO("da " << da << " D " << d << ": |d| = " << required << " m, " << r.message << ", path " << to_string(r.path)
               << ", " << r.iterations << " iterations");
    CHECK(required < 15);
    CHECK(required > 1);
    CHECK(r.status == solve_status::converged);
    CHECK(r.checks.all_ok());
    // Near the impulsive limit: the delta-v is within 1 % of the impulsive lower bound
    // |d| / (1.5 tf) of a push-pull pair (thousands of Tmin; the arcs are seconds long).
    CHECK(r.delta_v_mps == Approx(required / (1.5 * c.problem.duration_s)).epsilon(0.01));
    // The Keplerian plant at the same point, for comparison.
    const solve_result k = solve(sso_point(da, d, "keplerian").problem, c.solver);
    CHECK(k.status == solve_status::converged);
  }
}

// Two of the points that failed plain.
TEST_CASE("SSO J2 map: refined in J2 truth, points next to the free drift land", "[crosscheck][sso][truth]") {
  for (const auto& [da, d] : {near_free_drift[2], near_free_drift[4]}) {
    const case_config c = sso_point(da, d);
    const solve_result r = solve_with_truth(c.problem, c.solver, c.guess, refine_in_j2());
    REQUIRE(r.truth);
    INFO("da " << da << " D " << d << ": " << r.message);
    CHECK(r.status == solve_status::converged);
    CHECK(r.truth->refine_end == refine_termination::landed);
    CHECK(r.truth->terminal_error_m <= 0.01);
    CHECK(r.truth->refine_history_m.size() == static_cast<std::size_t>(r.truth->refine_iterations) + 1);
  }
}

// Points of the refined map whose first re-planned target (2.6 and 3.8 cm off in D,
// 6 mm in the e-vector) no start solves: the shift's e-vector part moves the optimum across the
// birth of a burn in the coast. The e-vector miss is within the tolerance, so the
// re-plan falls back to shifting only the components outside it, and lands.
TEST_CASE("SSO J2 map: refined in J2 truth, a re-plan that fails shifts only the components outside the tolerance",
          "[crosscheck][sso][truth]") {
  for (const auto& [da, d] : std::vector<std::pair<double, double>>{{-100, 1800}, {100, -1800}}) {
    const case_config c = sso_point(da, d);
    const solve_result r = solve_with_truth(c.problem, c.solver, c.guess, refine_in_j2());
    REQUIRE(r.truth);
    INFO("da " << da << " D " << d << ": " << r.message);
    CHECK(r.status == solve_status::converged);
    CHECK(r.checks.all_ok());
    CHECK(r.truth->refine_end == refine_termination::landed);
    CHECK(r.truth->terminal_error_m <= 0.01);
    // The first flight misses by more than the tolerance in D only (2.6 cm), by
    // millimetres in the e-vector: only D's component of the target moved.
    REQUIRE(r.truth->refine_history_m.size() >= 2);
    CHECK(r.truth->refine_history_m[0] > 0.01);
    CHECK(std::abs(r.truth->target_shift_m(1)) > 0.01);
    CHECK(r.truth->target_shift_m(2) == 0);
    CHECK(r.truth->target_shift_m(3) == 0);
  }
}

TEST_CASE("refinement: warm-started rounds, history, and an early stop as diverged", "[numeric][truth]") {
  const case_config c = load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/case-c-3d-12.7.yaml");
  SECTION("a landing refinement: warm-started from the previous round, its misses shrinking") {
    const solve_result r = solve_with_truth(c.problem, c.solver, c.guess, refine_in_j2());
    REQUIRE(r.truth);
    INFO(r.message);
    CHECK(r.status == solve_status::converged);
    CHECK(r.truth->refine_end == refine_termination::landed);
    REQUIRE(r.truth->refine_iterations >= 1);
    // The reported plan is the last round's, which started from the previous answer.
    CHECK(r.warm_started);
    const auto& h = r.truth->refine_history_m;
    REQUIRE(h.size() == static_cast<std::size_t>(r.truth->refine_iterations) + 1);
    for (std::size_t k = 1; k < h.size(); ++k) CHECK(h[k] < h[k - 1]);
    CHECK(h.back() == r.truth->terminal_error_m);
  }
  SECTION("below the flight's own noise floor the miss stops shrinking: diverged, before max_rounds") {
    // 1e-9 m is far below what the truth integrator resolves (relative tolerance 1e-12
    // of a 7e6 m orbit, ~1e-5 m), so after a few rounds the miss no longer falls.
    truth_options t = refine_in_j2(1e-9);
    t.max_rounds = 20;
    const solve_result r = solve_with_truth(c.problem, c.solver, c.guess, t);
    REQUIRE(r.truth);
    INFO(r.message);
    CHECK(r.status == solve_status::failed);
    CHECK(r.truth->refine_end == refine_termination::diverged);
    CHECK(r.truth->refine_iterations < t.max_rounds);
    CHECK_THAT(r.message, Catch::Contains("refinement diverged"));
    const auto& h = r.truth->refine_history_m;
    REQUIRE(h.size() == static_cast<std::size_t>(r.truth->refine_iterations) + 1);
    REQUIRE(h.size() >= 3);
    CHECK(h[1] < 0.01 * h[0]);           // the first round works as usual
    CHECK(h.back() >= h[h.size() - 2]);  // and the last one did not shrink the miss
    CHECK(h.back() == r.truth->terminal_error_m);
  }
}
