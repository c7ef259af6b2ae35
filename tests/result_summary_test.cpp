// The result summary: every result says which route produced it, the Newton
// iterations of each phase it tried, and why it stopped.
#include <catch2/catch.hpp>

#include "solve/solver.hpp"
#include "test_problems.hpp"

using namespace roeopt;

TEST_CASE("result summary: path, phase iterations and termination of each kind of solve", "[unit][solver]") {
  const auto problem = test::thesis_rendezvous(1e-4, true);
  const solve_result cold = solve(problem, solver_options{});
  REQUIRE(cold.status == solve_status::converged);
  CHECK(cold.termination == termination_type::converged);
  CHECK((cold.path == solve_path::cold || cold.path == solve_path::monotone));
  CHECK(cold.phases.total() == cold.iterations);
  CHECK(cold.phases.warm == 0);
  CHECK(cold.phases.cold >= 1);

  // From a neighbour's answer: the warm route, with its iterations counted as warm.
  transfer_problem neighbour = problem;
  neighbour.roe_final_m(roe_l) += 20.0;
  const solve_result warm = solve(neighbour, solver_options{}, cold.as_guess());
  REQUIRE(warm.status == solve_status::converged);
  CHECK(warm.path == solve_path::warm);
  CHECK(warm.phases.total() == warm.iterations);
  CHECK(warm.phases.warm == warm.iterations);
  CHECK(warm.warm_start_index == 0);

  // A guess that cannot converge, with the answer as its fallback start: warm_fallback.
  costate_guess bad = cold.as_guess();
  bad.fallback_starts.push_back({bad.lambda0, bad.lambda_m0});
  bad.lambda0 *= -3.0;
  bad.switch_times_s.clear();
  const solve_result fallback = solve(problem, solver_options{}, bad);
  REQUIRE(fallback.status == solve_status::converged);
  if (fallback.path == solve_path::warm_fallback)
    CHECK(fallback.warm_start_index == 1);
  else
    CHECK(fallback.path == solve_path::warm);  // a lucky basin: the route says so either way
  CHECK(fallback.phases.total() == fallback.iterations);

  transfer_problem drift = problem;
  drift.roe_final_m = drift.roe_initial_m;  // then corrected to the free drift by the solver's test
  drift.roe_final_m(roe_l) +=
      -1.5 * problem.chief.mean_motion_rad_s * problem.duration_s * problem.roe_initial_m(roe_a);
  const solve_result free = solve(drift, solver_options{});
  CHECK(free.status == solve_status::converged);
  CHECK(free.path == solve_path::free_drift);
  CHECK(free.iterations == 0);

  transfer_problem weak = problem;
  weak.thrust_N = 0.5 * cold.min_thrust_N;
  const solve_result infeasible = solve(weak, solver_options{});
  CHECK(infeasible.status == solve_status::infeasible);
  CHECK(infeasible.termination == termination_type::infeasible);
  CHECK(infeasible.path == solve_path::none);
  CHECK(infeasible.iterations == 0);

  // The names are the JSON's and the table's codes: both directions from one table.
  for (int c = 0; c <= static_cast<int>(solve_path::impulsive_seed); ++c)
    CHECK(solve_path_from_string(to_string(static_cast<solve_path>(c))) == static_cast<solve_path>(c));
  CHECK(!solve_path_from_string("warmish"));
  CHECK(termination_type_from_string("verification_failed") == termination_type::verification_failed);
}
