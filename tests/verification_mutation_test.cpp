// The verification against a solver that lies. Each mutation makes the solver's
// semi-analytic map wrong in one way (integration_settings::injected_fault: lambda_m(0)
// off by 1e-6, the first switch moved by 1 s, a short burn not flown), the map's
// answer is taken as solve() would take it (Newton converged on that map), and the
// verification, handed the same map and that answer, must refuse it. Each test also
// shows what the measurements of the map itself say (the verification's route before
// it flew on its own: terminal error, lambda_m(tf), switch list and S's signs from the
// same map on the same unknowns): where they accept the answer, only the verification's
// own flight (solve/verification.cpp, independent_flyer) catches it.
#include <catch2/catch.hpp>

#include "solve/damped_newton.hpp"
#include "solve/solve_steps.hpp"
#include "core/constants.hpp"
#include "random_problems.hpp"
#include "solve/verification.hpp"
#include "test_problems.hpp"
#include "eclipse_cases.hpp"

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

// The flight's measurements of an honest answer: integration level, far inside the
// acceptance limits; its switches the reported ones to ~1e-9 s. The terminal error's
// limit is the caller's (the shadowed flights' 1e-12 integration lands up to 8.2e-7 m).
void check_honest_flight(const verification_report& checks, std::size_t switch_count, double terminal_error_limit_m) {
  CHECK(checks.independent_terminal_error_m < terminal_error_limit_m);
  CHECK(checks.independent_mass_costate_error < 1e-10);
  CHECK(checks.independent_switch_count == static_cast<int>(switch_count));
  CHECK(checks.independent_switch_shift_s < 1e-7);
  CHECK(checks.independent_primer_angle_rad < 1e-10);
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
    check_honest_flight(r.checks, r.switch_times_s.size(), 1e-6);
  }
}

TEST_CASE("verification: shadowed answers pass their own flight's measurements", "[numeric][verification][eclipse]") {
  // Case B on the i = 98 deg chief in the conical shadow, where the flight's burns stop at
  // every edge of nu and its coasts step across them (nu is not in a coast's right-hand
  // side): RAAN 0 (35 % in shadow, burns through penumbrae), 120 and 150 (burns clipped by
  // the shadow), 60 (a shallow shadow), both thrusts. The flight's terminal error is its
  // 1e-12 integration's: measured up to 8.2e-7 m over RAAN 0-180 deg at both thrusts
  // (scripts/compare_answers.py --checks), hence 2e-6; a flight whose burns stepped across
  // the edges, or whose coasts took the thrust, lands further off.
  for (const double accel : {1e-4, 2e-4})
    for (const double raan : {0.0, 60.0, 120.0, 150.0}) {
      const case_config c = test::case_b_eclipse(raan, accel);
      const auto r = solve(c.problem, solver_options{});
      INFO("accel " << accel << " RAAN " << raan);
      report(r.checks);
      REQUIRE(r.status == solve_status::converged);
      CHECK(r.checks.all_ok());
      check_honest_flight(r.checks, r.switch_times_s.size(), 2e-6);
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
  // The map's own measurements accept it: its terminal error and lambda_m(tf) are what
  // Newton converged (the map adds the offset it reports without), its switch list is
  // the reported one, and S's signs on its samples are those of its own lambda_m.
  CHECK(v.terminal_error_m <= options.accept_terminal_error_m);
  CHECK(v.mass_costate_error <= options.accept_mass_costate_error);
  CHECK(v.max_switch_residual_s <= v.switch_residual_limit_s);
  // The flight starts from the reported lambda_m(0), 1e-6 below what the map used: it
  // ends 1e-6 from lambda_m(tf) = 1, a thousand times the limit of 1e-9.
  CHECK(v.independent_mass_costate_error > 100 * options.accept_mass_costate_error);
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
  // The map's terminal error, lambda_m(tf) and switch list accept it (Newton converged
  // the map with its moved switch). S at the reported switch is not zero, though, and
  // the crossing check (S evaluated from the costates, not located by the map) sees it
  // too: this mutation is caught by both routes.
  CHECK(v.terminal_error_m <= options.accept_terminal_error_m);
  CHECK(v.mass_costate_error <= options.accept_mass_costate_error);
  CHECK(v.max_switch_residual_s > v.switch_residual_limit_s);
  // The flight's first switch is where S of the reported costates changes sign, 1 s
  // before the reported one.
  CHECK(std::abs(v.independent_switch_shift_s - 1.0) < 1e-3);
  CHECK_FALSE(v.switching_ok);
  CHECK_FALSE(v.all_ok());
}

TEST_CASE("verification catches a solver that drops a short burn", "[numeric][verification]") {
  // Random problem 2 of roeopt_bench_random's seed 1 (tests/random_problems.hpp), whose
  // five burns include one of 0.37 s. The mutated map does not fly its shortest burn
  // (fault drop_burn: its search sees it and steps over it, as a search that missed it
  // would): a solver with that map, asked for the target its own flight reaches (the
  // honest costates' flight without the burn, lambda scaled so that lambda_m(tf) = 1),
  // has converged there, and reports two switches fewer.
  std::mt19937 rng(1);
  test::random_problem drawn;
  for (int k = 0; k <= 2; ++k) drawn = test::draw_random_problem(rng);
  transfer_problem problem = drawn.problem;
  const solver_options options;
  problem.thrust_N = solve(problem, options).min_thrust_N * drawn.thrust_ratio;
  const auto honest = solve(problem, options);
  REQUIRE(honest.status == solve_status::converged);
  const auto& switches = honest.switch_times_s;
  REQUIRE(switches.size() >= 4);
  // Its shortest burn that the search starts and ends (not the one at t = 0): burn j of
  // those starts at switch `first_on` + 2 j.
  const std::size_t first_on = honest.thrust_on_at_start ? 1 : 0;
  int shortest = -1;
  double burn_s = INFINITY;
  for (std::size_t on = first_on; on + 1 < switches.size(); on += 2)
    if (switches[on + 1] - switches[on] < burn_s) {
      burn_s = switches[on + 1] - switches[on];
      shortest = static_cast<int>((on - first_on) / 2);
    }
  const std::size_t on_switch = first_on + 2 * static_cast<std::size_t>(shortest);
  INFO("dropping burn " << shortest << ": [" << switches[on_switch] << ", " << switches[on_switch + 1] << "] s, "
                        << burn_s << " s");
  REQUIRE(burn_s < 2.0);
  integration_settings settings = solve_steps::integration_from(options);
  settings.fault.drop_burn = shortest;
  const shooting_problem dropping(problem, settings);
  const auto flown = dropping.evaluate(dropping.unknowns_from_costates({honest.lambda0, honest.lambda_m0}), false);
  REQUIRE(flown.ok);
  REQUIRE(flown.switch_times_s.size() == switches.size() - 2);
  transfer_problem reached = problem;
  reached.roe_final_m = flown.roe_final_m;
  solve_result scaled = honest;
  scaled.lambda0 = honest.lambda0 / flown.lambda_m_final;
  scaled.lambda_m0 = honest.lambda_m0 / flown.lambda_m_final;
  const shooting_problem mutated(reached, settings);
  const auto answer = converge_mutated(mutated, options, scaled);
  REQUIRE(answer.converged);
  REQUIRE(answer.result.switch_times_s.size() == switches.size() - 2);
  const auto v = verify_with(reached, options, mutated, answer);
  report(v);
  // No verification sample falls inside the dropped burn (they are 1/200 revolution
  // apart, plus the reported switches): the map's S's signs cannot show it.
  const double revolution_s = constants::two_pi / problem.chief.mean_motion_rad_s;
  const double spacing_s = revolution_s / options.verification_grid_per_rev;
  const double first = std::ceil(switches[on_switch] / spacing_s) * spacing_s;
  REQUIRE(first > switches[on_switch + 1]);
  // The map's own measurements accept the answer: terminal error, lambda_m(tf), its
  // switch list (the reported one), S's signs on its samples and at its switches.
  CHECK(v.terminal_error_m <= options.accept_terminal_error_m);
  CHECK(v.mass_costate_error <= options.accept_mass_costate_error);
  CHECK(v.max_switch_residual_s <= v.switch_residual_limit_s);
  CHECK(v.max_switching_on_coast < 0);
  CHECK(v.min_switching_on_burn > 0);
  // The flight finds the burn (S > 0 where the answer coasts), and misses the target by
  // what the burn does.
  CHECK(v.independent_switch_count == static_cast<int>(switches.size()));
  CHECK(v.independent_terminal_error_m > 100 * options.accept_terminal_error_m);
  CHECK_FALSE(v.switching_ok);
  CHECK_FALSE(v.terminal_ok);
  CHECK_FALSE(v.all_ok());
}

TEST_CASE("verification: a J2 answer's primer from the flight's own costates, and the wrong plant refused",
          "[numeric][verification][j2]") {
  // The J2 primer check before compared B^T Phi^T lambda with itself, reordered. The
  // flight's primer is B(t)^T lambda(t) with lambda integrated by Odeint from lambda(0)
  // (dlambda/dt = -A^T lambda, not the closed-form Phi): the thrust the map flew lies
  // along it to rounding, so a map whose Phi or thrust direction were wrong would show
  // here. The same answer verified in the Keplerian plant (another A and B) is refused:
  // its flight misses the target.
  for (const bool three_d : {false, true}) {
    auto problem = test::thesis_rendezvous(1e-4, three_d);
    problem.model = planner_model_kind::j2;
    problem.chief.inclination_rad = 1.7;
    problem.chief.eccentricity = 1e-3;
    const solver_options options;
    const auto r = solve(problem, options);
    REQUIRE(r.status == solve_status::converged);
    report(r.checks);
    CHECK(r.checks.all_ok());
    // Rounding of the flight's integrated costates (1e-12 on the scaled state): angles
    // of 1e-15 measured, 1e-10 allowed.
    CHECK(r.checks.independent_primer_angle_rad < 1e-10);
    CHECK(r.checks.independent_terminal_error_m < 1e-6);
    transfer_problem keplerian = problem;
    keplerian.model = planner_model_kind::keplerian;
    const auto wrong = verify_solution(keplerian, options, r);
    report(wrong);
    CHECK(wrong.independent_terminal_error_m > 100 * options.accept_terminal_error_m);
    CHECK_FALSE(wrong.terminal_ok);
    CHECK_FALSE(wrong.all_ok());
  }
}
