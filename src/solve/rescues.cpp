#include <algorithm>
#include <cmath>

#include "solve/multi_arc.hpp"
#include "solve/solve_steps.hpp"
#include "solve/verification.hpp"

namespace roeopt::solve_steps {

// The exact answer from a burn structure: the multiple-arc Newton with that structure,
// then the exact single shooting from its costates. If that fails, S has the wrong sign
// inside some arc of the multiple-arc solution (a dip below zero inside a burn, a hump
// above it inside a coast), and two active-set corrections are tried from it: the
// structure read off it exactly (no smoothing), re-read from each corrected solution at
// most twice, and its own structure with a short arc inserted at each worst violation.
// Measured: D - D_free = 75 m at 148 Tmin, where the smoothed solutions down to width
// 1e-8 show one burn at each end and the optimum has a 3-s coast inside each, is solved
// by the first at the first level (0.02 s instead of 4.9 s); a 1.9-revolution case at
// 578 Tmin, whose two-burn solution has S > 0 over 3400 s of its coast, by the second.
std::optional<shooting_attempt> solve_structure(const shooting_problem& shooting, const solver_options& options,
                                                const vecx& unknowns, const burn_structure& structure,
                                                int& iterations) {
  const vecx tolerances = shooting_tolerances(shooting, options);
  // c S(t_i) to 1e-14 (of |q| ~ 1): the switch times to 1e-14 / |dcS/dt|, 1e-5 s at the
  // flattest switch measured (1e-9 per s), which moves the target by 4e-8 m.
  const double switching_tolerance = 1e-14;
  newton_settings settings = newton_from(options);
  settings.max_bisections = std::max(options.max_bisections, 20);
  settings.max_iterations = 20;
  settings.least_squares_if_singular = true;
  // The multiple-arc Jacobian costs 2 propagations a switch (its time columns): a
  // structure of more than 40 switches (S chattering about zero over a long flat
  // stretch) is not solved, first or as a correction. Measured: one random
  // 2.1-revolution 3D case spent 500 s, mostly in corrections read off solutions whose
  // S chatters (their exact propagations then exceed 500 switches), and failed anyway.
  constexpr std::size_t max_switches = 40;
  auto solvable = [](const burn_structure& b) { return !b.empty() && b.switch_times_s.size() <= max_switches; };
  auto same_shape = [](const burn_structure& a, const burn_structure& b) {
    return a.on_at_start == b.on_at_start && a.switch_times_s.size() == b.switch_times_s.size();
  };
  // The multiple-arc solve from `start` with `arcs`, then the exact shooting if it converged.
  auto attempt = [&](const vecx& start, const burn_structure& arcs, multi_arc_outcome& solved) {
    solved = solve_multi_arc(shooting, start, arcs, tolerances, switching_tolerance, settings);
    iterations += solved.newton.iterations;
    if (!solved.converged()) return std::optional<shooting_attempt>{};
    shooting_attempt exact =
        run_shooting(shooting, options, shooting.costates_from_unknowns(solved.unknowns), newton_from(options));
    iterations += exact.newton.iterations;
    return exact.converged() ? std::optional<shooting_attempt>(std::move(exact)) : std::nullopt;
  };

  if (!solvable(structure)) return std::nullopt;
  multi_arc_outcome first;
  if (auto exact = attempt(unknowns, structure, first)) return exact;
  if (!first.converged()) return std::nullopt;
  multi_arc_outcome current = first;
  for (int correction = 0; correction < 2; ++correction) {
    const burn_structure corrected = exact_structure(shooting, current.unknowns);
    if (!solvable(corrected) || same_shape(corrected, current.structure)) break;
    const vecx from = current.unknowns;
    if (auto exact = attempt(from, corrected, current)) return exact;
    if (!current.converged()) break;
  }
  const burn_structure inserted = insert_violated_arcs(shooting, first.unknowns, first.structure);
  if (!solvable(inserted) || same_shape(inserted, first.structure)) return std::nullopt;
  multi_arc_outcome unused;
  return attempt(first.unknowns, inserted, unused);
}

// Near-impulsive thrust: where T is many times the minimum thrust the burns
// are short, the companion's quadrature resolves them poorly and single shooting's
// basin is tiny. The impulsive optimum (solve/impulsive.hpp) gives the structure
// (arcs_from_impulses: one arc centred on each impulse); and the costates lambda(t) = (m0/c) Phi(tf, t)^T nu
// of its dual, with lambda_m0 = 1 (the primer bound |M^T nu| <= 1, reached at the
// impulses, is S = 0 there). The multiple-arc Newton (solve_structure) takes it from
// there, the switch times being unknowns.
std::optional<shooting_attempt> impulsive_seed(const transfer_problem& problem, const solver_options& options,
                                               const shooting_problem& shooting, const impulsive_result& impulses,
                                               int& iterations) {
  if (impulses.status != impulsive_status::converged || impulses.impulses.empty()) return std::nullopt;
  const burn_structure structure = arcs_from_impulses(problem, impulses);
  shooting_costates start;
  start.lambda0 = costates_of_impulsive_dual(shooting, impulses.nu, problem.mass_kg);
  start.lambda_m0 = 1.0;
  return solve_structure(shooting, options, shooting.unknowns_from_costates(start), structure, iterations);
}

// The free-drift neighbourhood (|d| of metres, thousands of Tmin): the smoothed
// companion's value there is mostly its softplus bias (T/m0 * width * ln 2 * tf, ~1e-3 m/s
// at width 1e-3 on the SSO map, against a delta-v of ~1e-4 m/s), so its costates put the
// primer's peaks below the threshold and the cold start sits on the no-thrust plateau.
// The impulsive dual is exact at that limit; its costates (lambda_m0 = 1, S = 0 at the
// impulses) are lifted onto burns of the impulsive delta-v's total length
// (lifted_onto_burns) and shot by the monotone Newton.
std::optional<shooting_attempt> lifted_impulsive_start(const transfer_problem& problem, const solver_options& options,
                                                       const shooting_problem& shooting,
                                                       const impulsive_result& impulses, int& iterations) {
  if (impulses.impulses.empty() || !impulses.nu.allFinite() || !(impulses.delta_v_mps > 0)) return std::nullopt;
  shooting_costates start;
  start.lambda0 = costates_of_impulsive_dual(shooting, impulses.nu, problem.mass_kg);
  start.lambda_m0 = 1.0;
  start = lifted_onto_burns(shooting, start, impulses.delta_v_mps / problem.initial_accel_mps2());
  newton_settings monotone{1.0, 1.0, 20, std::max(options.max_iterations, 100)};
  monotone.least_squares_if_singular = true;
  shooting_attempt a = run_shooting(shooting, options, start, monotone);
  iterations += a.newton.iterations;
  if (a.converged()) return a;
  return std::nullopt;
}

// A singular transfer's answer: a schedule found by Gauss-Newton on the switch times,
// with the costates fixed (solve/singular_arc.hpp).
std::optional<shooting_attempt> singular_schedule(const solver_options& options, const shooting_problem& shooting,
                                                  const impulsive_result& impulses, int& iterations) {
  const auto singular = solve_singular(shooting, impulses, shooting_tolerances(shooting, options));
  if (!singular) return std::nullopt;
  iterations += singular->iterations;
  shooting_attempt attempt;
  attempt.newton.status = newton_status::converged;
  attempt.newton.unknowns = singular->unknowns;
  attempt.newton.iterations = singular->iterations;
  attempt.prescribed = singular->schedule;
  attempt.at_unknowns = singular->evaluation;
  return attempt;
}

// The smoothing homotopy (solve/multi_arc.hpp), the rescue of a cold start whose exact
// Newton found no basin: the throttle sigma(c S / width) replaces the bang-bang control,
// and the smoothed problem is solved by damped Newton from width 1e-2 down, 10x per
// level (the factor's square root after a failure, back towards 10x after a success).
// At each level the burn structure the smoothed solution points to is solved by
// solve_structure; the first exact convergence is the answer, verified as any other.
// Measured: the failed points of sweeps/rephasing-map.yaml went from 22 to 0 (the run
// 11.5 s before, 10.9 s after, on 2 threads), those of sweeps/overnight-map.yaml from
// 171 to 0 (108 s before, 58 s after: failing points had cost more than rescued ones
// do); da = -170 m, D = 3200 m (2526 Tmin, burns of 0.4 and 0.8 s at either end):
// 10 levels, 0.2 s.
std::optional<shooting_attempt> smoothing_rescue(const shooting_problem& shooting, const solver_options& options,
                                                 const shooting_costates& start, int& iterations) {
  const int k = shooting.unknown_count();
  const vecx tolerances = shooting_tolerances(shooting, options);
  newton_settings smoothed = newton_from(options);
  smoothed.max_bisections = std::max(options.max_bisections, 10);
  smoothed.least_squares_if_singular = true;
  vecx unknowns = shooting.unknowns_from_costates(start);
  double width = 1e-2, factor = 0.1;
  double solved_width = 0;  // of `unknowns`, once a level has converged
  const double min_width = 1e-10;
  // Work spent, in variational steps (solver_options::smoothing_work_limit): a level
  // whose evaluations would pass the budget fails them, and the rescue stops.
  double work = 0;
  const double work_limit = options.smoothing_work_limit;
  for (int level = 0; level < 40 && width >= min_width; ++level) {
    // Predictor: where a target is small against the thrust, the smoothed optimum needs
    // only a faint throttle, c S <= -10 width everywhere, which vanishes (e^-100) at a
    // 10x narrower width. Scaling w so that the peak of c S scales with the width keeps
    // the throttle at the peak as it was (measured: da = -136 m, D = 2560 m, 3158 Tmin,
    // where every narrower level failed from the unscaled start).
    vecx level_start = unknowns;
    if (solved_width > 0) {
      const double peak = peak_switching(shooting, unknowns);
      const double lambda_m0 = unknowns(k - 1);
      if (peak < 0 && lambda_m0 + peak > 0)
        level_start.head(k - 1) *= (lambda_m0 + peak * width / solved_width) / (lambda_m0 + peak);
    }
    auto function = [&](const vecx& trial, bool with_jacobian) {
      if (work >= work_limit) {
        newton_evaluation spent;
        spent.error = "the smoothing homotopy's work budget is spent";
        return spent;
      }
      const shooting_evaluation ev = shooting.evaluate_smoothed(trial, width, with_jacobian);
      work += with_jacobian ? ev.integration_steps : ev.integration_steps / 8.0;
      return as_newton_evaluation(ev);
    };
    const newton_outcome level_solution = damped_newton(function, level_start, tolerances, smoothed);
    iterations += level_solution.iterations;
    if (work >= work_limit) break;
    if (level_solution.status != newton_status::converged) {
      if (factor > 0.7) break;  // three failures in a row
      width /= factor;
      factor = std::sqrt(factor);
      width *= factor;
      continue;
    }
    unknowns = level_solution.unknowns;
    solved_width = width;
    if (auto exact =
            solve_structure(shooting, options, unknowns, structure_of_smoothed(shooting, unknowns, width), iterations))
      return exact;
    factor = std::max(factor * factor, 0.1);
    width *= factor;
  }
  return std::nullopt;
}

// Continuation in thrust, the last resort of a cold start: where an arc is about to
// vanish (a structural transition, e.g. four arcs becoming three as the thrust changes)
// Newton has a tiny basin, but the side of the transition where the arc is still
// finite leads into it. Solve at r T and move the thrust to T in steps, each
// warm-started from the last, the step shrinking (square root of the factor) after a
// failure. From below: r = 0.9, 0.75, 0.5 (above the minimum thrust; 10 steps). From
// above, only near the reach limit (T < 2 Tmin), where the arcs that vanish are the
// ones that shrink as the thrust falls: r = 1.02, 1.1 (24 steps). Measured: da = -30 m,
// D = 11200 m of sweeps/rephasing-map.yaml (T = 1.05 Tmin, a burn of 1.06 s) fails
// from every cold start and converges by the ramp down from 1.02 T (0.17 s, 172 Newton
// iterations in all).
search_outcome continue_in_thrust(const transfer_problem& problem, const solver_options& options, double min_thrust_N) {
  search_outcome s;
  auto ramp = [&](double ratio, int max_steps) {
    transfer_problem step = problem;
    double thrust = problem.thrust_N * ratio;
    step.thrust_N = thrust;
    {
      const convex_companion companion(step, options.dual_quadrature_nodes_per_rev);
      const shooting_problem shooting(step, integration_from(options));
      const search_outcome base = search_exact(step, options, companion, shooting, std::nullopt, min_thrust_N, nullptr);
      s.iterations += base.iterations;
      if (!base.converged()) return false;
      s.attempt = base.attempt;
    }
    const bool rising = ratio < 1;
    double factor = 1.0 / std::sqrt(ratio);
    for (int steps = 0; steps < max_steps && thrust != problem.thrust_N; ++steps) {
      const double next =
          rising ? std::min(thrust * factor, problem.thrust_N) : std::max(thrust * factor, problem.thrust_N);
      step.thrust_N = next;
      const shooting_problem shooting(step, integration_from(options));
      shooting_attempt a = run_shooting(shooting, options, shooting.costates_from_unknowns(s.attempt->newton.unknowns),
                                        newton_from(options));
      s.iterations += a.newton.iterations;
      if (a.converged()) {
        thrust = next;
        s.attempt = std::move(a);
      } else {
        factor = std::sqrt(factor);
      }
    }
    return thrust == problem.thrust_N;
  };
  for (double ratio : {0.9, 0.75, 0.5}) {
    if (problem.thrust_N * ratio < 1.05 * min_thrust_N) break;
    if (ramp(ratio, 10)) return s;
  }
  if (problem.thrust_N < 2 * min_thrust_N)
    for (double ratio : {1.02, 1.1})
      if (ramp(ratio, 24)) return s;
  s.attempt.reset();
  return s;
}

namespace {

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

}  // namespace

// The order of the rescues, and why each comes where it does (method.md, step 4).
void run_rescues(const transfer_problem& problem, const solver_options& options, const convex_companion& companion,
                 const shooting_problem& shooting, double min_thrust_N, impulsive_optimum& impulsive,
                 search_outcome& search) {
  // A singular transfer: its schedule is solved, and nothing else is tried (search_exact).
  if (impulsive.singular()) {
    try_rescue(search, &phase_iterations::singular_arc, solve_path::singular_arc,
               [&](int& iterations) { return singular_schedule(options, shooting, impulsive.result(), iterations); });
    return;
  }
  if (problem.thrust_N >= 20 * min_thrust_N)
    try_rescue(search, &phase_iterations::impulsive_seed, solve_path::impulsive_seed, [&](int& iterations) {
      return lifted_impulsive_start(problem, options, shooting, impulsive.result(), iterations);
    });
  if (!search.converged() && search.dual.ok)
    try_rescue(search, &phase_iterations::smoothing, solve_path::smoothing, [&](int& iterations) {
      return smoothing_rescue(shooting, options, costates_from_dual(problem, companion, search.dual.nu), iterations);
    });
  // The failures of roeopt_bench_random 200 1 were at 190-480 Tmin; from 20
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

}  // namespace roeopt::solve_steps
