// The conversions of the options shared by the steps of solve() (solve/solve_steps.hpp),
// and one exact-shooting run from a start.
#include "solve/solve_steps.hpp"

#include "core/constants.hpp"

namespace roeopt::solve_steps {

integration_settings integration_from(const solver_options& options) {
  integration_settings s;
  s.rel_tol = options.integration_rel_tol;
  s.abs_tol = options.integration_abs_tol;
  s.max_step_rad = constants::two_pi * options.max_step_fraction;
  return s;
}

newton_evaluation as_newton_evaluation(const shooting_evaluation& ev) {
  newton_evaluation e;
  e.ok = ev.ok;
  e.error = ev.error;
  e.residual = ev.residual;
  e.jacobian = ev.jacobian;
  return e;
}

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

// One tolerance per residual of the shooting: position_tolerance_m for the ROE, then
// mass_costate_tolerance for lambda_m(tf) - 1.
vecx shooting_tolerances(const shooting_problem& shooting, const solver_options& options) {
  const int k = shooting.unknown_count();
  vecx tolerances = vecx::Constant(k, options.position_tolerance_m);
  tolerances(k - 1) = options.mass_costate_tolerance;
  return tolerances;
}

shooting_costates lifted_onto_burns(const shooting_problem& shooting, const shooting_costates& start,
                                    double burn_time_s) {
  if (!(burn_time_s > 0)) return start;
  auto scaled = [&](double delta) {
    shooting_costates c = start;
    c.lambda0 *= 1.0 + delta;
    return c;
  };
  auto burn_time = [&](double delta) {
    const auto ev = shooting.evaluate(shooting.unknowns_from_costates(scaled(delta)), false);
    return ev.ok ? ev.burn_time_s : NAN;
  };
  const double at_start = burn_time(0.0);
  if (!std::isfinite(at_start) || at_start >= 0.5 * burn_time_s) return start;
  // The excess grows linearly in delta and the burns as its square root: doubling delta
  // from 1e-15 (rounding) brackets the wanted burn time within ~50 evaluations (40 us each).
  double lo = 0, hi = 1e-15;
  double at_hi = burn_time(hi);
  while (std::isfinite(at_hi) && at_hi < 0.5 * burn_time_s && hi < 1.0) {
    lo = hi;
    hi *= 2;
    at_hi = burn_time(hi);
  }
  if (!std::isfinite(at_hi) || at_hi < 0.5 * burn_time_s) return start;
  // Bisection in log(delta) until within a factor 2 (Newton does the rest).
  for (int k = 0; k < 30 && at_hi > 2 * burn_time_s && lo > 0; ++k) {
    const double mid = std::sqrt(lo * hi);
    const double at_mid = burn_time(mid);
    if (!std::isfinite(at_mid)) break;
    if (at_mid < 0.5 * burn_time_s)
      lo = mid;
    else {
      hi = mid;
      at_hi = at_mid;
    }
  }
  return scaled(hi);
}

shooting_attempt run_shooting(const shooting_problem& shooting, const solver_options& options,
                              const shooting_costates& start, const newton_settings& settings, bool levenberg) {
  const vecx tolerances = shooting_tolerances(shooting, options);
  const bool finite_difference = options.jacobian == jacobian_method::finite_difference;
  vecx latest_unknowns;
  shooting_evaluation latest;
  auto function = [&](const vecx& trial, bool with_jacobian) {
    auto ev = shooting.evaluate(trial, with_jacobian && !finite_difference);
    newton_evaluation e = as_newton_evaluation(ev);
    // The no-thrust plateau: with S < 0 throughout, the terminal state is the free drift
    // whatever the costates, so the Jacobian is zero there and no step leads back. Near
    // the free drift (|d| a few metres) its error, |d| over the tolerance, is within K2
    // of any iterate whose burns are still too short, and a full step that overshoots the
    // burns' square-root growth (burn length ~ sqrt of the primer's excess) lands on it:
    // rejected like a failed evaluation, so that the step is bisected instead.
    if (ev.ok && ev.burn_time_s == 0 && ev.switch_times_s.empty() && !ev.thrust_on_at_start) {
      e.ok = false;
      e.error = "no burn at all: the no-thrust plateau, where the Jacobian vanishes";
    }
    if (e.ok && with_jacobian && finite_difference) e.jacobian = shooting.finite_difference_jacobian(trial);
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

}  // namespace roeopt::solve_steps
