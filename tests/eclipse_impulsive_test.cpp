// The impulsive optimum with the Earth's shadow (README, "Eclipses"): case B on an
// i = 98 deg chief at 2027-03-20T12:00Z, conical shadow, at several RAANs. The impulses
// sit only where thrust is available, the dual bound holds there (checked on a grid of
// its own, not the solver's), and the delta-v lies between the eclipse-free impulsive
// optimum and the low-thrust optimum with the same shadow.
#include <catch2/catch.hpp>

#include <string>

#include "io/case_config.hpp"
#include "run_roeopt.hpp"
#include "solve/impulsive.hpp"
#include "solve/solver.hpp"
#include "eclipse_cases.hpp"

using namespace roeopt;

namespace {

case_config case_b_eclipse(double raan_deg, double accel) {
  return test::case_b_eclipse(raan_deg, accel, "conical", "case-b-eclipse-impulsive.yaml");
}

// An impulse time is reported as phi / n with phi = n t (solve/impulsive_dual.hpp), so a
// shadow edge comes back within a few ulps of itself: 1e-9 s of slack, far below the
// 1e-4 s the edges are known to.
constexpr double edge_slack_s = 1e-9;

bool where_available(const thrust_availability& nu, double t_s) {
  for (const auto& w : nu.available_intervals())
    if (t_s >= w[0] - edge_slack_s && t_s <= w[1] + edge_slack_s) return true;
  return false;
}

}  // namespace

TEST_CASE("eclipse: the impulsive optimum places its impulses where thrust is available", "[regression][eclipse]") {
  int dark_optima = 0;  // RAANs whose eclipse-free optimum has an impulse in the umbra
  for (const double raan : {0.0, 120.0, 150.0, 180.0}) {
    const case_config c = case_b_eclipse(raan, 1e-4);
    REQUIRE(c.problem.thrust_restricted());
    INFO("raan " << raan << " shadow fraction " << c.eclipse.shadow_fraction);
    const impulsive_result masked = solve_impulsive(c.problem);
    REQUIRE(masked.status == impulsive_status::converged);
    transfer_problem full = c.problem;
    full.availability.reset();
    const impulsive_result free = solve_impulsive(full);
    REQUIRE(free.status == impulsive_status::converged);

    // Every impulse where nu > 0 (the closure of its intervals: an impulse may sit on the
    // umbra's edge); none strictly inside an umbra.
    REQUIRE_FALSE(masked.impulses.empty());
    for (const impulse& k : masked.impulses) {
      INFO("impulse at " << k.time_s << " s, " << k.dv_mps << " m/s");
      CHECK(where_available(*c.problem.availability, k.time_s));
      for (const auto& u : c.eclipse.umbra_s)
        CHECK_FALSE((k.time_s > u[0] + edge_slack_s && k.time_s < u[1] - edge_slack_s));
    }
    for (const impulse& k : free.impulses)
      for (const auto& u : c.eclipse.umbra_s)
        if (k.time_s > u[0] + edge_slack_s && k.time_s < u[1] - edge_slack_s && k.dv_mps > 1e-6) ++dark_optima;

    // The dual bound of the masked problem: |M(t)^T nu| <= 1 wherever nu > 0, on a grid
    // of 20 points a minute, each available interval's ends included (the solver's own
    // check is its continuous-time maxima; this one is independent of them). 1e-9: the
    // polish converges |p| to 1 within 1e-14 at the impulses, and the primer's curvature
    // over a 3-s step moves it by less than 1e-9 elsewhere.
    double lit_max = 0, dark_max = 0;
    for (const auto& w : c.problem.availability->available_intervals())
      for (int i = 0; i <= 2000; ++i)
        lit_max = std::max(lit_max, impulsive_primer_norm(c.problem, masked.nu, w[0] + (w[1] - w[0]) * i / 2000));
    for (const auto& u : c.eclipse.umbra_s)
      for (int i = 1; i < 200; ++i)
        dark_max = std::max(dark_max, impulsive_primer_norm(c.problem, masked.nu, u[0] + (u[1] - u[0]) * i / 200));
    CHECK(lit_max <= 1.0 + 1e-9);
    // The masked dual is the eclipse-free one wherever that one's impulses are all lit;
    // elsewhere its primer exceeds 1 in the dark (it is not feasible for the plain dual).
    INFO("primer: max " << lit_max << " where lit, " << dark_max << " in the umbra");

    // Between the eclipse-free impulsive optimum (a relaxation: impulses at any time) and
    // the low-thrust optimum with the same shadow (its thrust acts only where nu > 0, so
    // it is one of the masked problem's primals once each burn is lumped into impulses,
    // and its delta-v is at least the masked optimum). 1e-9: both impulsive optima are
    // converged to gap 1e-8 or better (impulsive_options::gap_tolerance), measured 2e-16.
    CHECK(masked.delta_v_mps >= free.delta_v_mps * (1 - 1e-9));
    CHECK(masked.dual_bound_mps >= free.dual_bound_mps * (1 - 1e-9));
    const solve_result low_thrust = solve(c.problem, solver_options{});
    REQUIRE(low_thrust.status == solve_status::converged);
    INFO("impulsive " << masked.delta_v_mps << " (without the shadow " << free.delta_v_mps << "), low thrust "
                      << low_thrust.delta_v_mps << " m/s");
    CHECK(masked.delta_v_mps <= low_thrust.delta_v_mps);
  }
  // The test has teeth: where the shadow covers the free optimum's impulses, masking
  // moves them (on today's thesis geometry RAAN 0's middle impulse at 8998 s is in the
  // umbra [7914, 10020] s).
  CHECK(dark_optima >= 1);
}

TEST_CASE("eclipse: impulsive fixed schemes refuse times in the dark; no lit time is infeasible",
          "[regression][eclipse]") {
  const case_config c = case_b_eclipse(0, 1e-4);
  REQUIRE_FALSE(c.eclipse.umbra_s.empty());
  const auto& umbra = c.eclipse.umbra_s.front();
  const double dark = 0.5 * (umbra[0] + umbra[1]);
  CHECK_THROWS_WITH(evaluate_fixed_scheme(c.problem, {0.0, dark, c.problem.duration_s}),
                    Catch::Contains("times[1]") && Catch::Contains("no thrust is available"));
  // A lit scheme evaluates, and its primer maximum is taken where nu > 0 only.
  const impulsive_result masked = solve_impulsive(c.problem);
  REQUIRE(masked.status == impulsive_status::converged);
  std::vector<double> times;
  for (const impulse& k : masked.impulses) times.push_back(k.time_s);
  const impulsive_result same = evaluate_fixed_scheme(c.problem, times);
  REQUIRE(same.status == impulsive_status::converged);
  CHECK(same.delta_v_mps == Approx(masked.delta_v_mps).epsilon(1e-9));
  CHECK(same.max_primer_norm <= 1.0 + 1e-9);

  // No thrust at any time: nothing can be done, `infeasible`, not a failed solve.
  transfer_problem dark_problem = c.problem;
  dark_problem.availability = std::make_shared<const thrust_availability>(
      c.problem.duration_s,
      std::vector<thrust_availability::piece>{{0.0, c.problem.duration_s, thrust_availability::level::none, {}}});
  CHECK(solve_impulsive(dark_problem).status == impulsive_status::infeasible);
}

TEST_CASE("eclipse: roeopt impulsive --json reports the shadow and the eclipse-free optimum", "[cli][eclipse]") {
  const std::string config = std::string(ROEOPT_SOURCE_DIR) + "/configs/eclipse-case-b-98deg.yaml";
  auto r = roeopt::test::run_roeopt("impulsive '" + config + "' --json", "eclipse-impulsive-test");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("\"eclipse\": {\"model\":\"conical\",") != std::string::npos);
  CHECK(r.out.find("\"intervals_s\":[[1924.87") != std::string::npos);
  // The eclipse-free optimum is case B's (README, "Impulsive optimum"): 0.30795 m/s.
  CHECK(r.out.find("\"delta_v_without_eclipse_mps\": 0.30795") != std::string::npos);
  const std::string plain = std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-12.7.yaml";
  r = roeopt::test::run_roeopt("impulsive '" + plain + "' --json", "eclipse-impulsive-test");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("\"eclipse\": {\"model\":\"none\"") != std::string::npos);
  CHECK(r.out.find("\"delta_v_without_eclipse_mps\": null") != std::string::npos);
  // A fixed time in the umbra is bad usage (exit 2), naming the time.
  r = roeopt::test::run_roeopt("impulsive '" + config + "' --times 0,9000", "eclipse-impulsive-test");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("times[1] = 9000") != std::string::npos);
}
