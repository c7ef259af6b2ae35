#include "solve/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/constants.hpp"
#include "ocp/shooting.hpp"
#include "solve/convex_dual.hpp"
#include "solve/damped_newton.hpp"
#include "solve/impulsive.hpp"
#include "solve/multi_arc.hpp"
#include "solve/singular_arc.hpp"
#include "solve/truth_check.hpp"
#include "solve/verification.hpp"

namespace roeopt {
namespace {

newton_settings newton_from(const solver_options& options) {
  return {options.step_fraction_k1, options.error_growth_k2, options.max_bisections, options.max_iterations};
}

// Costates from the convex companion: lambda(t) = (m0/c) Phi(tf,t)^T nu, and
// lambda_m(0) = 1 - integral T |p| / m^2 dt at constant mass (model.md sec. 6).
shooting_costates costates_from_dual(const transfer_problem& problem, const convex_companion& companion,
                                     const vecx& nu) {
  shooting_costates c;
  c.lambda0 = companion.initial_costate(nu);
  const double k = problem.thrust_N / (problem.exhaust_velocity_mps * problem.mass_kg);
  c.lambda_m0 = 1.0 - k * companion.burn_primer_integral(nu);
  return c;
}

// One damped-Newton run of the exact shooting from one start, with its outcome.
struct shooting_attempt {
  newton_outcome newton;
  // The propagation at newton.unknowns when Newton's last evaluation was there (it
  // usually is): the result is filled from it instead of propagating once more.
  std::optional<shooting_evaluation> at_unknowns;
  // The thrust schedule of a singular transfer (solve/singular_arc.hpp), which the
  // costates do not determine; every propagation of the answer follows it.
  std::optional<burn_structure> prescribed;
  bool converged() const { return newton.status == newton_status::converged; }
};

// One tolerance per residual of the shooting: position_tolerance_m for the ROE, then
// mass_costate_tolerance for lambda_m(tf) - 1.
vecx shooting_tolerances(const shooting_problem& shooting, const solver_options& options) {
  const int k = shooting.unknown_count();
  vecx tolerances = vecx::Constant(k, options.position_tolerance_m);
  tolerances(k - 1) = options.mass_costate_tolerance;
  return tolerances;
}

newton_evaluation as_newton_evaluation(const shooting_evaluation& ev) {
  newton_evaluation e;
  e.ok = ev.ok;
  e.error = ev.error;
  e.residual = ev.residual;
  e.jacobian = ev.jacobian;
  return e;
}

shooting_attempt run_shooting(const shooting_problem& shooting, const solver_options& options,
                              const shooting_costates& start, const newton_settings& settings, bool levenberg = false) {
  const vecx tolerances = shooting_tolerances(shooting, options);
  const bool finite_difference = options.jacobian == jacobian_method::finite_difference;
  vecx latest_unknowns;
  shooting_evaluation latest;
  auto function = [&](const vecx& trial, bool with_jacobian) {
    auto ev = shooting.evaluate(trial, with_jacobian && !finite_difference);
    newton_evaluation e = as_newton_evaluation(ev);
    if (ev.ok && with_jacobian && finite_difference) e.jacobian = shooting.finite_difference_jacobian(trial);
    latest_unknowns = trial;
    latest = std::move(ev);
    return e;
  };
  shooting_attempt a;
  // The semi-analytic map's Jacobian costs ~10 % of its residual: form it with every
  // trial (newton_settings::eager_jacobian).
  newton_settings eager = settings;
  eager.eager_jacobian = !finite_difference;
  a.newton = levenberg ? levenberg_marquardt(function, shooting.unknowns_from_costates(start), tolerances,
                                             settings.max_iterations)
                       : damped_newton(function, shooting.unknowns_from_costates(start), tolerances, eager);
  if (latest.ok && latest_unknowns.size() == a.newton.unknowns.size() && latest_unknowns == a.newton.unknowns)
    a.at_unknowns = std::move(latest);
  return a;
}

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

// The outcome of the exact indirect solve without thrust continuation (search_exact):
// from the user's guess if any, else (or if that fails) from the convex companion, then
// the monotone rescue; the best attempt and how it was reached.
struct search_outcome {
  std::optional<shooting_attempt> attempt;
  dual_solution dual;
  int iterations = 0;
  phase_iterations phases;             // their total is `iterations`
  solve_path path = solve_path::none;  // of the converged attempt
  bool warm_started = false;
  int warm_start_index = -1;  // solve_result::warm_start_index
  bool converged() const { return attempt && attempt->converged(); }
};

std::optional<shooting_attempt> solve_structure(const shooting_problem& shooting, const solver_options& options,
                                                const vecx& unknowns, const burn_structure& structure, int& iterations);

// The impulsive optimum (solve/impulsive.hpp), computed once when a cold start fails:
// for the singular test and the impulsive seed.
class impulsive_optimum {
 public:
  explicit impulsive_optimum(const shooting_problem& shooting) : m_shooting(shooting) {}
  // On a first grid of 64 points a revolution (not the 720 of `roeopt impulsive`): the
  // exchange steps still add every continuous-time maximum of the primer, so the answer
  // is as exact, but the barrier over 720 a revolution took 1.3-2.4 s on singular duals,
  // whose primer is maximal everywhere (0.01 s at 64; the same delta-v to 9 digits and
  // the same flatness, 1e-15, on the ten singular random problems).
  const impulsive_result& result() {
    if (!m_result) {
      impulsive_options options;
      options.grid_points_per_rev = 64;
      options.search_points_per_rev = 256;
      m_result = solve_impulsive(m_shooting.problem(), options);
    }
    return *m_result;
  }
  // A singular transfer (solve/singular_arc.hpp) is recognised by its impulsive dual:
  // |M(t)^T nu| constant over [0, tf]. Then S = 0 throughout.
  bool singular() {
    if (!m_singular) {
      const impulsive_result& r = result();
      m_singular = false;
      if (r.status == impulsive_status::converged && !r.impulses.empty()) {
        const int nd = m_shooting.problem().dimension;
        vec6 nu = vec6::Zero();
        nu.head(nd) = r.nu.head(nd);
        m_singular = primer_flatness(m_shooting, nu) <= singular_flatness_limit;
      }
    }
    return *m_singular;
  }

 private:
  const shooting_problem& m_shooting;
  std::optional<impulsive_result> m_result;
  std::optional<bool> m_singular;
};

// The monotone variant of the damped Newton (K2 = 1, up to 20 halvings, at least 100
// iterations): the rescue where the K2 test lets the error cycle (search_exact).
newton_settings monotone_settings(const solver_options& options) {
  return {1.0, 1.0, 20, std::max(options.max_iterations, 100)};
}

search_outcome search_exact(const transfer_problem& problem, const solver_options& options,
                            const convex_companion& companion, const shooting_problem& shooting,
                            const std::optional<costate_guess>& guess, double min_thrust_N,
                            impulsive_optimum* impulsive) {
  search_outcome s;
  if (guess) {
    // The guess, then its fallback starts, each until one converges.
    std::vector<shooting_costates> starts{{guess->lambda0, guess->lambda_m0}};
    for (const auto& f : guess->fallback_starts) starts.push_back({f.first, f.second});
    for (std::size_t k = 0; k < starts.size() && !s.converged(); ++k) {
      if (problem.planar()) starts[k].lambda0.tail<2>().setZero();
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
    // Measured on a 101 x 101 rephasing map: see the README's performance section.
    if (!s.converged() && !guess->switch_times_s.empty()) {
      burn_structure structure{guess->thrust_on_at_start, {}};
      for (double t : guess->switch_times_s)
        if (t > 0 && t < problem.duration_s &&
            (structure.switch_times_s.empty() || t > structure.switch_times_s.back()))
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
    const convex_companion refined(problem, nodes);
    const convex_companion& used = level == 0 ? companion : refined;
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

// Near-impulsive thrust (issue 11): where T is many times the minimum thrust the burns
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
  if (structure.empty()) return std::nullopt;
  shooting_costates start;
  vec6 nu = vec6::Zero();
  nu.head(problem.dimension) = impulses.nu.head(problem.dimension);
  start.lambda0 = (problem.mass_kg / problem.exhaust_velocity_mps) *
                  (shooting.model().transition(problem.duration_s, 0.0).transpose() * nu);
  start.lambda_m0 = 1.0;
  return solve_structure(shooting, options, shooting.unknowns_from_costates(start), structure, iterations);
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
  attempt.newton.unknowns = shooting.unknowns_from_costates(singular->costates);
  attempt.newton.iterations = singular->iterations;
  attempt.prescribed = singular->schedule;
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
  const vecx d = companion.required_change();

  if (d.lpNorm<Eigen::Infinity>() <= options.position_tolerance_m) {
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
    r.solve_time_s = elapsed();
    return r;
  }
  if (problem.thrust_N < infeasible_below_N) {
    std::ostringstream msg;
    msg.precision(6);
    msg << "infeasible: thrust " << problem.thrust_N << " N is below the minimum thrust " << reach.thrust_N
        << " N that reaches this target in " << problem.duration_s << " s";
    r.status = solve_status::infeasible;
    r.termination = termination_type::infeasible;
    r.message = msg.str();
    r.solve_time_s = elapsed();
    return r;
  }

  impulsive_optimum impulsive(shooting);
  search_outcome search = search_exact(problem, options, companion, shooting, guess, reach.thrust_N, &impulsive);
  // A singular transfer: its schedule is solved, and nothing else is tried (search_exact).
  const bool singular = !search.converged() && impulsive.singular();
  if (singular) {
    int singular_iterations = 0;
    auto scheduled = singular_schedule(options, shooting, impulsive.result(), singular_iterations);
    search.iterations += singular_iterations;
    search.phases.singular_arc += singular_iterations;
    if (scheduled) {
      search.attempt = std::move(scheduled);
      search.path = solve_path::singular_arc;
    }
  }
  if (!search.converged() && !singular && search.dual.ok) {
    int smoothing_iterations = 0;
    auto rescued = smoothing_rescue(shooting, options, costates_from_dual(problem, companion, search.dual.nu),
                                    smoothing_iterations);
    search.iterations += smoothing_iterations;
    search.phases.smoothing += smoothing_iterations;
    if (rescued) {
      search.attempt = std::move(rescued);
      search.path = solve_path::smoothing;
    }
  }
  // Issue 11: the failures of roeopt_bench_random 200 1 were at 190-480 Tmin; from 20
  // Tmin the burns are short enough for the seed's arcs to be close (a margin of 10).
  // After the smoothing homotopy, not before: on the 101 x 101 rephasing map the seed
  // solved none of the 52 points the homotopy solves (near the free drift, 145-6300
  // Tmin) and cost them 50 ms each; of the 400 random problems it solved one.
  if (!search.converged() && !singular && problem.thrust_N >= 20 * reach.thrust_N) {
    int seeded_iterations = 0;
    auto seeded = impulsive_seed(problem, options, shooting, impulsive.result(), seeded_iterations);
    search.iterations += seeded_iterations;
    search.phases.impulsive_seed += seeded_iterations;
    if (seeded) {
      search.attempt = std::move(seeded);
      search.path = solve_path::impulsive_seed;
    }
  }
  if (!search.converged() && !singular) {
    search_outcome continued = continue_in_thrust(problem, options, reach.thrust_N);
    search.iterations += continued.iterations;
    search.phases.thrust_ramp += continued.iterations;
    if (continued.converged()) {
      search.attempt = std::move(continued.attempt);
      search.path = solve_path::thrust_ramp;
    }
  }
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
  const dual_solution& dual = search.dual;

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

  verify(problem, options, shooting, costates, r, prescribed);
  const bool newton_ok = attempt->converged();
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
      msg << "not converged: " << attempt->newton.message;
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
  r.solve_time_s = elapsed();
  return r;
}

}  // namespace roeopt
