// The verification against a solver that lies. Each mutation makes the solver's
// semi-analytic map wrong in one way (integration_settings::injected_fault: lambda_m(0)
// off by 1e-6, the first switch moved by 1 s), Newton converges that wrong map, and the verification, handed the same map and its answer as solve()
// would hand them, must refuse the answer. A verification that only re-ran the map would
// accept every one of them: the measurements that catch them are its own flight's
// (solve/verification.cpp, independent_flyer).
#include <catch2/catch.hpp>

#include "solve/damped_newton.hpp"
#include "solve/solve_steps.hpp"
#include "solve/verification.hpp"
#include "test_problems.hpp"

using namespace roeopt;

namespace {

struct mutated_answer {
  bool converged = false;
  shooting_costates costates;
  solve_result result;
};

// Newton on the mutated map from the honest answer's costates, and the answer a solver
// with that map would report (its costates, switches and thrust at the start; the
// honest answer's optimality gap, which the verification only compares with its limit).
mutated_answer converge_mutated(const shooting_problem& mutated, const solver_options& options,
                                const solve_result& honest) {
  const auto map = [&](const vecx& u, bool with_jacobian) {
    return solve_steps::as_newton_evaluation(mutated.evaluate(u, with_jacobian));
  };
  const vecx start = mutated.unknowns_from_costates({honest.lambda0, honest.lambda_m0});
  const vecx tolerances = solve_steps::shooting_tolerances(mutated, options);
  const auto outcome = damped_newton(map, start, tolerances, solve_steps::newton_from(options));

  mutated_answer out;
  out.converged = outcome.status == newton_status::converged;
  out.costates = mutated.costates_from_unknowns(outcome.unknowns);
  const auto ev = mutated.evaluate(outcome.unknowns, false);
  out.result = honest;
  out.result.lambda0 = out.costates.lambda0;
  out.result.lambda_m0 = out.costates.lambda_m0;
  out.result.switch_times_s = ev.switch_times_s;
  out.result.thrust_on_at_start = ev.thrust_on_at_start;
  out.result.checks = verification_report{};
  return out;
}

// The verification of `answer` given the mutated map, as solve() runs it.
verification_report verify_with(const transfer_problem& problem, const solver_options& options,
                                const shooting_problem& mutated, mutated_answer answer) {
  verify(problem, options, mutated, answer.costates, answer.result);
  return answer.result.checks;
}

void report(const verification_report& v) {
  UNSCOPED_INFO("checks: terminal " << v.terminal_error_m << " m (flight " << v.independent_terminal_error_m
                                    << "), lambda_m " << v.mass_costate_error << " (flight "
                                    << v.independent_mass_costate_error << "), flight switches "
                                    << v.independent_switch_count << " shift " << v.independent_switch_shift_s
                                    << " s, primer " << v.max_primer_angle_rad << " (flight "
                                    << v.independent_primer_angle_rad << ") rad; terminal_ok " << v.terminal_ok
                                    << " mass_costate_ok " << v.mass_costate_ok << " switching_ok " << v.switching_ok
                                    << " primer_ok " << v.primer_ok);
}

}  // namespace

TEST_CASE("verification: the honest answer passes its own flight's measurements", "[numeric][verification]") {
  for (const bool three_d : {false, true}) {
    const auto problem = test::thesis_rendezvous(1e-4, three_d);
    const solver_options options;
    const auto r = solve(problem, options);
    REQUIRE(r.status == solve_status::converged);
    report(r.checks);
    CHECK(r.checks.all_ok());
    // The flight is an independent integration at 1e-12: its terminal error and
    // lambda_m(tf) are at integration level, far inside the acceptance limits, and its
    // switches are the reported ones to ~1e-9 s.
    CHECK(r.checks.independent_terminal_error_m < 1e-6);
    CHECK(r.checks.independent_mass_costate_error < 1e-10);
    CHECK(r.checks.independent_switch_count == static_cast<int>(r.switch_times_s.size()));
    CHECK(r.checks.independent_switch_shift_s < 1e-7);
    CHECK(r.checks.independent_primer_angle_rad < 1e-10);
  }
}

TEST_CASE("verification catches a solver whose lambda_m(0) is off by 1e-6", "[numeric][verification]") {
  const auto problem = test::thesis_rendezvous(1e-4, true);
  const solver_options options;
  const auto honest = solve(problem, options);
  REQUIRE(honest.status == solve_status::converged);
  integration_settings settings = solve_steps::integration_from(options);
  settings.fault.lambda_m0_offset = 1e-6;
  const shooting_problem mutated(problem, settings);
  const auto answer = converge_mutated(mutated, options, honest);
  REQUIRE(answer.converged);
  const auto v = verify_with(problem, options, mutated, answer);
  report(v);
  // The flight starts from the reported lambda_m(0), 1e-6 below what the map used: it
  // ends 1e-6 from lambda_m(tf) = 1, a thousand times the limit of 1e-9.
  CHECK_FALSE(v.mass_costate_ok);
  CHECK_FALSE(v.all_ok());
}

TEST_CASE("verification catches a solver that moves a switch by 1 s", "[numeric][verification]") {
  const auto problem = test::thesis_rendezvous(1e-4, true);
  const solver_options options;
  const auto honest = solve(problem, options);
  REQUIRE(honest.status == solve_status::converged);
  integration_settings settings = solve_steps::integration_from(options);
  settings.fault.first_switch_shift_s = 1.0;
  const shooting_problem mutated(problem, settings);
  const auto answer = converge_mutated(mutated, options, honest);
  REQUIRE(answer.converged);
  REQUIRE(!answer.result.switch_times_s.empty());
  const auto v = verify_with(problem, options, mutated, answer);
  report(v);
  // The flight's first switch is where S of the reported costates changes sign, 1 s
  // before the reported one.
  CHECK(std::abs(v.independent_switch_shift_s - 1.0) < 1e-3);
  CHECK_FALSE(v.switching_ok);
  CHECK_FALSE(v.all_ok());
}
