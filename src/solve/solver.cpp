#include "solve/solver.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "ocp/shooting.hpp"
#include "solve/certificate.hpp"
#include "solve/convex_dual.hpp"
#include "solve/power_bound.hpp"
#include "solve/truth_check.hpp"
#include "solve/solve_steps.hpp"
#include "solve/verification.hpp"

namespace roeopt {
using namespace solve_steps;

namespace {

void fill_from_evaluation(const transfer_problem& problem, const shooting_evaluation& ev, solve_result& r) {
  r.final_mass_kg = ev.mass_final_kg;
  r.propellant_kg = problem.mass_kg - ev.mass_final_kg;
  r.delta_v_mps = problem.exhaust_velocity_mps * std::log(problem.mass_kg / ev.mass_final_kg);  // Tsiolkovsky
  r.burn_time_s = ev.burn_time_s;
  r.switch_times_s = ev.switch_times_s;
  r.thrust_on_at_start = ev.thrust_on_at_start;
  const int switches = static_cast<int>(ev.switch_times_s.size());
  r.burn_arcs = ev.thrust_on_at_start ? (switches + 2) / 2 : (switches + 1) / 2;
  r.terminal_error_vector_m = ev.roe_final_m - problem.roe_final_m;
  r.terminal_error_m = r.terminal_error_vector_m.head(problem.dimension).lpNorm<Eigen::Infinity>();
}

// The status, termination and message from the Newton outcome and the checks.
void conclude(const shooting_attempt& attempt, solve_result& r) {
  const bool newton_ok = attempt.converged();
  r.termination = !newton_ok          ? termination_type::not_converged
                  : r.checks.all_ok() ? termination_type::converged
                                      : termination_type::verification_failed;
  if (newton_ok && r.checks.all_ok()) {
    r.status = solve_status::converged;
    r.message = "converged; every optimality check passed";
  } else {
    r.status = solve_status::failed;
    std::ostringstream msg;
    if (!newton_ok)
      msg << "not converged: " << attempt.newton.message;
    else {
      msg << "Newton converged but verification failed:";
      if (!r.checks.terminal_ok) msg << " terminal error";
      if (!r.checks.mass_costate_ok) msg << " lambda_m(tf)";
      if (!r.checks.switching_ok) msg << " switching-function signs";
      if (!r.checks.primer_ok) msg << " primer alignment";
      if (!r.checks.gap_ok) msg << " optimality gap";
    }
    r.message = msg.str();
  }
}

// The answer when the target is the free drift (before step 1): no thrust at all.
void answer_free_drift(const transfer_problem& problem, const solver_options& options, const shooting_problem& shooting,
                       solve_result& r) {
  // lambda = 0, lambda_m = 1 keeps S = -1/c < 0 throughout, which satisfies every
  // optimality condition.
  shooting_costates zero;
  const auto ev = shooting.evaluate(shooting.unknowns_from_costates(zero), false);
  fill_from_evaluation(problem, ev, r);
  r.status = solve_status::converged;
  r.termination = termination_type::converged;
  r.path = solve_path::free_drift;
  r.message = "target is the free drift: no thrust needed";
  r.lambda0 = zero.lambda0;
  r.lambda_m0 = zero.lambda_m0;
  r.min_thrust_N = 0;
  r.min_thrust_bracket_N = {0.0, 0.0};
  r.dual_bound_mps = 0;
  r.dual_bound_error_mps = 0;
  r.optimality_gap = 0;
  verify(problem, options, shooting, zero, r);
  r.checks.gap_ok = true;
}

// Ends the solve at a step that gave no answer (its `termination`, method.md).
void fail(solve_result& r, termination_type termination, std::string message) {
  r.status = solve_status::failed;
  r.termination = termination;
  r.message = std::move(message);
}

// The steps of method.md on r, each in its own unit; a step that ends the solve
// returns early.
void run_method(const transfer_problem& problem, const solver_options& options,
                const std::optional<costate_guess>& guess, solve_result& r) {
  r.warnings = domain_warnings(problem);
  const convex_companion companion(problem, options.dual_quadrature_nodes_per_rev);
  const shooting_problem shooting(problem, integration_from(options));
  const vecx& d = companion.required_change();
  if (d.lpNorm<Eigen::Infinity>() <= options.position_tolerance_m) {
    answer_free_drift(problem, options, shooting, r);
    return;
  }

  // Step 1, feasibility (minimum_thrust.cpp): the minimum thrust and its bracket.
  std::optional<vecx> reach_start;
  if (guess && !guess->reach_minimiser.isZero(0)) reach_start = guess->reach_minimiser.head(problem.dimension);
  const auto reach = companion.minimum_thrust(reach_start ? &*reach_start : nullptr);
  r.min_thrust_N = reach.thrust_N;
  r.min_thrust_bracket_N = reach.bracket_N;
  if (reach.ok) r.reach_minimiser.head(problem.dimension) = reach.nu;
  if (!reach.ok) {
    fail(r, termination_type::minimum_thrust_failed, "could not compute the minimum thrust");
    return;
  }
  if (decided_by_reach(problem, reach, r)) return;

  // Steps 2-4, the initial guess, the exact shooting and its damped Newton
  // (exact_search.cpp), then the rescues (rescues.cpp).
  impulsive_optimum impulsive(shooting);
  search_outcome search = search_exact(problem, options, companion, shooting, guess, reach.thrust_N, &impulsive);
  if (!search.converged()) run_rescues(problem, options, companion, shooting, reach.thrust_N, impulsive, search);
  r.iterations = search.iterations;
  r.phases = search.phases;
  r.path = search.converged() ? search.path : solve_path::none;
  r.warm_started = search.warm_started;
  r.warm_start_index = search.warm_started ? search.warm_start_index : -1;
  if (!search.attempt) {
    fail(r, termination_type::no_initial_guess, "the convex companion did not give an initial guess");
    return;
  }
  const shooting_attempt& attempt = *search.attempt;

  // The answer: its costates and the propagation it is filled from.
  const shooting_costates costates = shooting.costates_from_unknowns(attempt.newton.unknowns);
  r.lambda0 = costates.lambda0;
  r.lambda_m0 = costates.lambda_m0;
  const burn_structure* prescribed = attempt.prescribed ? &*attempt.prescribed : nullptr;
  const shooting_evaluation final_eval =
      attempt.at_unknowns ? *attempt.at_unknowns
                          : shooting.evaluate(attempt.newton.unknowns, false, {}, nullptr, prescribed);
  if (!final_eval.ok) {
    fail(r, termination_type::propagation_failed, "final propagation failed: " + final_eval.error);
    return;
  }
  fill_from_evaluation(problem, final_eval, r);
  r.singular_arc = prescribed != nullptr;

  // Step 6 before step 5: the verification checks the gap the certificate computes.
  certify(problem, companion, shooting, costates, search.dual, r);
  verify(problem, options, shooting, costates, r, prescribed);
  conclude(attempt, r);
}

}  // namespace

void solve_unrestricted_reference(const transfer_problem& problem, const solver_options& options,
                                  solve_result& result) {
  if (!problem.thrust_restricted()) return;
  transfer_problem full = problem;
  full.availability.reset();
  const solve_result reference = solve(full, options);
  if (reference.status == solve_status::converged) result.delta_v_unrestricted_mps = reference.delta_v_mps;
}

solve_result solve(const transfer_problem& problem, const solver_options& options,
                   const std::optional<costate_guess>& guess) {
  problem.validate();
  options.validate();
  options.validate_sizes(problem.revolutions());
  const auto started = std::chrono::steady_clock::now();
  solve_result r;
  run_method(problem, options, guess, r);
  r.thrust_N = problem.thrust_N;
  r.exhaust_velocity_mps = problem.exhaust_velocity_mps;
  apply_power_supply(problem, r);
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace roeopt
