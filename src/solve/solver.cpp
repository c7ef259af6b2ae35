#include "solve/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "ocp/shooting.hpp"
#include "solve/convex_dual.hpp"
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

// One rescue: its iterations counted, in all and in its phase; its answer taken if it
// has one (each rescue returns only a converged attempt).
template <class Rescue>
void try_rescue(search_outcome& search, int phase_iterations::*phase, solve_path path, const Rescue& rescue) {
  int iterations = 0;
  std::optional<shooting_attempt> rescued = rescue(iterations);
  search.iterations += iterations;
  search.phases.*phase += iterations;
  if (rescued) {
    search.attempt = std::move(rescued);
    search.path = path;
  }
}

// The rescues of a failed exact search, in order, until one converges (README, Method
// step 4).
void rescue(const transfer_problem& problem, const solver_options& options, const convex_companion& companion,
            const shooting_problem& shooting, double min_thrust_N, impulsive_optimum& impulsive,
            search_outcome& search) {
  // A singular transfer: its schedule is solved, and nothing else is tried (search_exact).
  if (impulsive.singular()) {
    try_rescue(search, &phase_iterations::singular_arc, solve_path::singular_arc,
               [&](int& iterations) { return singular_schedule(options, shooting, impulsive.result(), iterations); });
    return;
  }
  if (search.dual.ok)
    try_rescue(search, &phase_iterations::smoothing, solve_path::smoothing, [&](int& iterations) {
      return smoothing_rescue(shooting, options, costates_from_dual(problem, companion, search.dual.nu), iterations);
    });
  // Issue 11: the failures of roeopt_bench_random 200 1 were at 190-480 Tmin; from 20
  // Tmin the burns are short enough for the seed's arcs to be close (a margin of 10).
  // After the smoothing homotopy, not before: on the 101 x 101 rephasing map the seed
  // solved none of the 52 points the homotopy solves (near the free drift, 145-6300
  // Tmin) and cost them 50 ms each; of the 400 random problems it solved one.
  if (!search.converged() && problem.thrust_N >= 20 * min_thrust_N)
    try_rescue(search, &phase_iterations::impulsive_seed, solve_path::impulsive_seed, [&](int& iterations) {
      return impulsive_seed(problem, options, shooting, impulsive.result(), iterations);
    });
  if (!search.converged())
    try_rescue(search, &phase_iterations::thrust_ramp, solve_path::thrust_ramp, [&](int& iterations) {
      search_outcome continued = continue_in_thrust(problem, options, min_thrust_N);
      iterations = continued.iterations;
      return continued.converged() ? continued.attempt : std::nullopt;
    });
}

// Step 6, the certificate (README, Method): the dual bound and the flown transfer's
// optimality gap, each with its proven quadrature error.
void certify(const transfer_problem& problem, const convex_companion& companion, const shooting_problem& shooting,
             const shooting_costates& costates, const dual_solution& dual, solve_result& r) {
  // Certified lower bound: with |u| <= T/mf the problem is a relaxation of the exact
  // one (m(t) >= mf), so any nu gives D(nu) <= optimal delta-v. nu candidates: the
  // converged costates (nu = c lambda(tf) / mf) and the companion's optimum.
  const double umax_relaxed = problem.thrust_N / r.final_mass_kg;
  vecx nu = (problem.exhaust_velocity_mps / r.final_mass_kg) *
            (shooting.model().transition(problem.duration_s, 0.0).transpose().inverse() * costates.lambda0)
                .head(problem.dimension);
  // The gap of the transfer flown, against the cheapest transfer to where it lands (it
  // misses the target by up to the Newton tolerance): Delta-v - D(nu; d_flown) as the
  // integral of a non-negative function, never negative. Against the requested target
  // instead, Delta-v - dual_bound differs from it by nu^T (terminal error), which near
  // the free drift (Delta-v ~ 4e-4 m/s, 1e-6 m off) is -1.6e-6 of Delta-v: a negative
  // "gap" that said nothing about optimality.
  const flown_certificate certificate =
      companion.certify_flown(nu, umax_relaxed, {r.thrust_on_at_start, r.switch_times_s, problem.thrust_N});
  r.dual_bound_mps = certificate.dual_value_mps;
  r.dual_bound_error_mps = certificate.quadrature_error_mps;
  if (dual.ok) {
    const dual_lower_bound companion_bound = companion.exact_value(dual.nu, umax_relaxed);
    if (companion_bound.value_mps > r.dual_bound_mps) {
      r.dual_bound_mps = companion_bound.value_mps;
      r.dual_bound_error_mps = companion_bound.quadrature_error_mps;
    }
  }
  r.optimality_gap = certificate.gap_mps / r.delta_v_mps;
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

// The target is the free drift: no thrust at all.
void answer_free_drift(const transfer_problem& problem, const solver_options& options, const shooting_problem& shooting,
                       solve_result& r) {
  // The target is the free drift: no thrust at all; lambda = 0, lambda_m = 1 keeps
  // S = -1/c < 0 throughout, which satisfies every optimality condition.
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

// Step 1's decision (README, Method): infeasible below the minimum thrust's bracket,
// undecided inside it (the reach limit); true if that ends the solve.
bool decided_by_reach(const transfer_problem& problem, const min_thrust_solution& reach, solve_result& r) {
  // The decision is the bracket's where it has one: below it proven infeasible, inside
  // it undecided (at the reach limit), above it proven feasible.
  const auto [proven_below_N, proven_above_N] = reach.bracket_N;
  const bool bracketed = std::isfinite(proven_below_N) && std::isfinite(proven_above_N);
  const double infeasible_below_N = bracketed ? proven_below_N : reach.thrust_N;
  if (problem.thrust_N >= infeasible_below_N &&
      problem.thrust_N <= std::max(reach.thrust_N * (1 + 1e-9), bracketed ? proven_above_N : 0.0)) {
    // Exactly at the reach limit only full thrust throughout reaches the target, and the
    // costates are degenerate (lambda_m/c -> 0 against |p|/m): report it, do not shoot.
    std::ostringstream msg;
    msg.precision(12);
    msg << "at the reach limit: thrust " << problem.thrust_N << " N is within 1e-9 of the minimum thrust "
        << reach.thrust_N << " N";
    if (bracketed)
      msg << ", or inside the bracket [" << proven_below_N << ", " << proven_above_N << "] N that holds it";
    msg << "; only full thrust throughout reaches the target and the indirect solve is degenerate";
    r.status = solve_status::failed;
    r.termination = termination_type::reach_limit;
    r.message = msg.str();
    return true;
  }
  if (problem.thrust_N < infeasible_below_N) {
    std::ostringstream msg;
    msg.precision(6);
    msg << "infeasible: thrust " << problem.thrust_N << " N is below the minimum thrust " << reach.thrust_N
        << " N that reaches this target in " << problem.duration_s << " s";
    r.status = solve_status::infeasible;
    r.termination = termination_type::infeasible;
    r.message = msg.str();
    return true;
  }
  return false;
}

}  // namespace

solve_result solve(const transfer_problem& problem, const solver_options& options,
                   const std::optional<costate_guess>& guess) {
  problem.validate();
  options.validate();
  options.validate_sizes(problem.revolutions());
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  solve_result r;
  r.warnings = domain_warnings(problem);

  const convex_companion companion(problem, options.dual_quadrature_nodes_per_rev);
  const shooting_problem shooting(problem, integration_from(options));
  const vecx& d = companion.required_change();

  if (d.lpNorm<Eigen::Infinity>() <= options.position_tolerance_m) {
    answer_free_drift(problem, options, shooting, r);
    r.solve_time_s = elapsed();
    return r;
  }

  std::optional<vecx> reach_start;
  if (guess && !guess->reach_minimiser.isZero(0)) reach_start = guess->reach_minimiser.head(problem.dimension);
  const auto reach = companion.minimum_thrust(reach_start ? &*reach_start : nullptr);
  r.min_thrust_N = reach.thrust_N;
  r.min_thrust_bracket_N = reach.bracket_N;
  if (reach.ok) r.reach_minimiser.head(problem.dimension) = reach.nu;
  if (!reach.ok) {
    r.status = solve_status::failed;
    r.termination = termination_type::minimum_thrust_failed;
    r.message = "could not compute the minimum thrust";
    r.solve_time_s = elapsed();
    return r;
  }
  if (decided_by_reach(problem, reach, r)) {
    r.solve_time_s = elapsed();
    return r;
  }

  impulsive_optimum impulsive(shooting);
  search_outcome search = search_exact(problem, options, companion, shooting, guess, reach.thrust_N, &impulsive);
  if (!search.converged()) rescue(problem, options, companion, shooting, reach.thrust_N, impulsive, search);
  r.iterations = search.iterations;
  r.phases = search.phases;
  r.path = search.converged() ? search.path : solve_path::none;
  r.warm_started = search.warm_started;
  r.warm_start_index = search.warm_started ? search.warm_start_index : -1;
  if (!search.attempt) {
    r.status = solve_status::failed;
    r.termination = termination_type::no_initial_guess;
    r.message = "the convex companion did not give an initial guess";
    r.solve_time_s = elapsed();
    return r;
  }
  const shooting_attempt* attempt = &*search.attempt;

  const shooting_costates costates = shooting.costates_from_unknowns(attempt->newton.unknowns);
  r.lambda0 = costates.lambda0;
  r.lambda_m0 = costates.lambda_m0;
  const burn_structure* prescribed = attempt->prescribed ? &*attempt->prescribed : nullptr;
  const shooting_evaluation final_eval =
      attempt->at_unknowns ? *attempt->at_unknowns
                           : shooting.evaluate(attempt->newton.unknowns, false, {}, nullptr, prescribed);
  if (!final_eval.ok) {
    r.status = solve_status::failed;
    r.termination = termination_type::propagation_failed;
    r.message = "final propagation failed: " + final_eval.error;
    r.solve_time_s = elapsed();
    return r;
  }
  fill_from_evaluation(problem, final_eval, r);
  r.singular_arc = prescribed != nullptr;

  certify(problem, companion, shooting, costates, search.dual, r);

  verify(problem, options, shooting, costates, r, prescribed);
  conclude(*attempt, r);
  r.solve_time_s = elapsed();
  return r;
}

}  // namespace roeopt
