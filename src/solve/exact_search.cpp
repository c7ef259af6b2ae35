#include <algorithm>
#include <optional>

#include "solve/solve_steps.hpp"

namespace roeopt::solve_steps {

namespace {

// The monotone variant of the damped Newton (K2 = 1, up to 20 halvings, at least 100
// iterations): the rescue where the K2 test lets the error cycle (search_exact).
newton_settings monotone_settings(const solver_options& options) {
  return {1.0, 1.0, 20, std::max(options.max_iterations, 100)};
}

// The warm part of search_exact: the guess, its fallback starts, then its burn structure.
void search_from_guess(const transfer_problem& problem, const solver_options& options, const shooting_problem& shooting,
                       const costate_guess& guess, search_outcome& s) {
  // The guess, then its fallback starts, each until one converges.
  std::vector<shooting_costates> starts{{guess.lambda0, guess.lambda_m0}};
  for (const auto& f : guess.fallback_starts) starts.push_back({f.first, f.second});
  for (std::size_t k = 0; k < starts.size() && !s.converged(); ++k) {
    s.attempt = run_shooting(shooting, options, starts[k], newton_from(options));
    s.iterations += s.attempt->newton.iterations;
    s.phases.warm += s.attempt->newton.iterations;
    if (s.attempt->converged()) {
      s.warm_start_index = static_cast<int>(k);
      s.path = k == 0 ? solve_path::warm : solve_path::warm_fallback;
    }
  }
  // Then the guess's own burn structure, by the multiple-arc Newton from the last
  // start (a sweep's plain parent): where an arc is about to vanish or appear the
  // single shooting's basin is tiny, but with the switch times as unknowns the
  // structure is kept while it still exists (model.md sec. 5; solve_structure).
  // Measured on a 101 x 101 rephasing map: scripts/README.md, "Where the time goes".
  if (!s.converged() && !guess.switch_times_s.empty()) {
    burn_structure structure{guess.thrust_on_at_start, {}};
    for (double t : guess.switch_times_s)
      if (t > 0 && t < problem.duration_s && (structure.switch_times_s.empty() || t > structure.switch_times_s.back()))
        structure.switch_times_s.push_back(t);
    int iterations = 0;
    auto exact =
        solve_structure(shooting, options, shooting.unknowns_from_costates(starts.back()), structure, iterations);
    s.iterations += iterations;
    s.phases.structure += iterations;
    if (exact) {
      s.attempt = std::move(*exact);
      s.warm_start_index = static_cast<int>(starts.size());
      s.path = solve_path::warm_structure;
    }
  }
  s.warm_started = s.converged();
}

}  // namespace

search_outcome search_exact(const transfer_problem& problem, const solver_options& options,
                            const convex_companion& companion, const shooting_problem& shooting,
                            const std::optional<costate_guess>& guess, double min_thrust_N,
                            impulsive_optimum* impulsive) {
  search_outcome s;
  if (guess) search_from_guess(problem, options, shooting, *guess, s);
  // Cold start: the companion on the configured quadrature and width; if a burn is
  // resolved by fewer than 8 nodes (short arcs: high thrust, or a target near the free
  // drift) or the exact solve does not converge from it, the companion is refined 4x
  // in nodes and 10x in width, continuing from where it stopped, up to 4 times.
  std::optional<shooting_costates> rescue_start;
  int nodes = options.dual_quadrature_nodes_per_rev;
  double dual_width_end = std::min(options.dual_smoothing_end, options.dual_smoothing_start);
  const int max_refinements = 3;  // up to 23040 nodes per revolution
  // Short burns come from thrust well above the minimum; near the reach limit the arcs
  // are long and a finer grid only costs time.
  const bool short_arcs_possible = problem.thrust_N > 2 * min_thrust_N;
  for (int level = 0; level <= max_refinements && !s.converged(); ++level) {
    // A singular transfer has no extremal whose S changes sign, which the refinements
    // and the rescues below look for (measured: the ten singular random problems failed
    // them all, after 1-5 s); solve() solves its schedule instead.
    if (level > 0 && impulsive && impulsive->singular()) return s;
    // The caller's companion at level 0; a refined one (nodes grown below) after.
    std::optional<convex_companion> refined;
    if (level > 0) refined.emplace(problem, nodes);
    const convex_companion& used = refined ? *refined : companion;
    const dual_solution trial =
        s.dual.ok ? used.maximize(problem.initial_accel_mps2(), dual_width_end * 10, dual_width_end, &s.dual.nu)
                  : used.maximize(problem.initial_accel_mps2(), options.dual_smoothing_start, dual_width_end);
    // Near the reach limit only the width shrinks; and the nodes stop growing at 8e6
    // in all (1.2 GB of influence matrices), whatever the refinement level.
    if (short_arcs_possible && 4.0 * nodes * problem.revolutions() <= 8e6) nodes *= 4;
    dual_width_end *= 0.1;
    if (!trial.ok) continue;
    s.dual = trial;
    if (short_arcs_possible && level < max_refinements && used.shortest_burn_nodes(trial.nu) < 8) continue;
    const shooting_costates start = costates_from_dual(problem, used, trial.nu);
    s.attempt = run_shooting(shooting, options, start, newton_from(options));
    s.iterations += s.attempt->newton.iterations;
    s.phases.cold += s.attempt->newton.iterations;
    if (s.attempt->converged()) s.path = solve_path::cold;
    rescue_start = start;
    // Before refining the companion (4x the nodes a level, which dominated cold solves),
    // the monotone Newton below from this level-0 start: an exact evaluation costs
    // ~40 us against ~5 ms for a refined companion. Measured: case C "50.9" fails the
    // plain Newton from level 0 and converges monotone in 12 iterations; its cold solve
    // went from 15.7 to 6.9 ms, with the same answer.
    if (level == 0 && !s.converged()) {
      auto rescued = run_shooting(shooting, options, start, monotone_settings(options));
      s.iterations += rescued.newton.iterations;
      s.phases.monotone += rescued.newton.iterations;
      if (rescued.converged()) {
        s.attempt = std::move(rescued);
        s.path = solve_path::monotone;
      }
    }
  }
  // Rescue: near the reach limit or where a switching-function extremum grazes zero,
  // arcs appear and vanish between full Newton steps and the K2 test lets the error
  // cycle. A monotone variant (K2 = 1, up to 20 halvings) then still converges; the
  // answer is verified exactly as any other.
  if (s.attempt && !s.attempt->converged() && rescue_start) {
    const newton_settings monotone = monotone_settings(options);
    auto rescued = run_shooting(shooting, options, *rescue_start, monotone);
    s.iterations += rescued.newton.iterations;
    s.phases.monotone += rescued.newton.iterations;
    if (rescued.converged()) {
      s.attempt = std::move(rescued);
      s.path = solve_path::monotone;
    } else {
      // Then Levenberg-Marquardt, whose basin is larger where the Jacobian is nearly
      // singular (short arcs close to the free drift, arcs about to vanish).
      auto lm = run_shooting(shooting, options, *rescue_start, monotone, true);
      s.iterations += lm.newton.iterations;
      s.phases.levenberg_marquardt += lm.newton.iterations;
      if (lm.converged()) {
        s.attempt = std::move(lm);
        s.path = solve_path::levenberg_marquardt;
      }
    }
  }
  return s;
}

}  // namespace roeopt::solve_steps
