#include "solve/verification.hpp"
#include "solve/solve_steps.hpp"

#include <algorithm>
#include <cmath>

#include "core/constants.hpp"

namespace roeopt {

namespace {

// A uniform grid over [0, tf] with `per_rev` points per revolution, the switches, and
// at least 20 samples inside every arc: a fixed grid alone (1000 a revolution is one
// sample every 6 s at 750 km) would not see inside a 0.1-s burn (issue 11).
std::vector<double> verification_times(const transfer_problem& problem, int per_rev,
                                       const std::vector<double>& switches) {
  const int count = std::max(16, static_cast<int>(std::ceil(per_rev * problem.revolutions())));
  std::vector<double> t(count + 1);
  for (int i = 0; i <= count; ++i) t[i] = problem.duration_s * i / count;
  t.insert(t.end(), switches.begin(), switches.end());
  constexpr int per_arc = 20;
  double start = 0;
  for (std::size_t k = 0; k <= switches.size(); ++k) {
    const double end = k < switches.size() ? switches[k] : problem.duration_s;
    for (int j = 1; j < per_arc; ++j) t.push_back(start + (end - start) * j / per_arc);
    start = end;
  }
  std::sort(t.begin(), t.end());
  return t;
}

// Thrust unit vector from alpha, beta (eq. 104) against the primer p = B(t)^T lambda(t)
// composed from the model's B and Phi, lambda(t) = Phi(0, t)^T lambda(0) (model.md
// sec. 4), not from the fused primer map the propagation uses: an independent check of
// the conventions used in the outputs.
double primer_angle(const planner_model& model, const vec6& lambda, double t_s, double alpha, double beta) {
  const vec3 p = model.control_matrix(t_s).transpose() * (model.transition(0.0, t_s).transpose() * lambda);
  const vec3 u{std::cos(beta) * std::sin(alpha), std::cos(beta) * std::cos(alpha), std::sin(beta)};
  const double pn = p.norm();
  if (pn == 0) return constants::pi;
  return std::atan2(u.cross(p).norm(), u.dot(p));  // accurate at small angles, unlike acos
}

}  // namespace

// Thrust angles (alpha from t towards r, beta out of plane; eqs. 122-123) of a primer.
void thrust_angles(const vec3& p, double& alpha, double& beta) {
  const double pn = p.norm();
  alpha = std::atan2(p(0), p(1));  // from t towards r (eqs. 122-123)
  beta = pn > 0 ? std::asin(std::clamp(p(2) / pn, -1.0, 1.0)) : 0.0;
}

// At each reported switch (the samples `at_switches`, in order): S = 0 to within 1e-6 s
// of time (or S's resolution, below), and S crossing in the direction of the arc change
// (on -> off needs dS/dt < 0). Clears `switch_list_ok` where the propagation's own
// switch (`own_switches`) is elsewhere; sets v's switch residuals.
bool check_crossings(const shooting_problem& shooting, const shooting_costates& costates,
                     const std::vector<propagated_sample>& at_switches, bool thrust_on_at_start,
                     const std::vector<double>& own_switches, bool& switch_list_ok, verification_report& v) {
  const planner_model& model = shooting.model();
  const double c = shooting.problem().exhaust_velocity_mps;
  bool crossings_ok = true;
  bool on = thrust_on_at_start;
  for (const auto& s : at_switches) {
    const double ts = s.t_s;
    mat36 map, rate;
    model.primer_maps(ts, map, rate);
    const vec3 p = map * costates.lambda0;
    const vec3 pdot = rate * costates.lambda0;
    const double sdot = p.dot(pdot) / (p.norm() * s.mass_kg);
    const double s_value = shooting.switching_function(costates, ts, s.mass_kg, s.lambda_m);
    const double residual_s = std::abs(s_value / sdot);
    v.max_switch_residual_s = std::max(v.max_switch_residual_s, residual_s);
    // S = |p|/m - lambda_m/c is a difference of two terms of ~lambda_m/c, which two
    // propagations of one solution (with and without the variational equations, so with
    // different steps) give to ~1e-15 of that, so a switch is located no better than
    // 1e-14 (lambda_m/c) / |dS/dt|. That exceeds 1e-6 s only where S is nearly flat:
    // near the free drift at high thrust (|dS/dt| ~ 1e-13 per s, the limit 1e-5 s; the
    // residual measured there is 1.3e-6 s).
    const double limit_s = std::max(1e-6, 1e-14 * (s.lambda_m / c) / std::abs(sdot));
    v.switch_residual_limit_s = std::max(v.switch_residual_limit_s, limit_s);
    if (!(residual_s <= limit_s)) crossings_ok = false;
    const std::size_t k = static_cast<std::size_t>(&s - at_switches.data());
    if (switch_list_ok && k < own_switches.size() && !(std::abs(own_switches[k] - ts) <= limit_s))
      switch_list_ok = false;
    if ((on && sdot >= 0) || (!on && sdot <= 0)) crossings_ok = false;
    on = !on;
  }
  return crossings_ok;
}

// With `prescribed` (a singular transfer) the propagation follows that schedule, and
// instead of the sign of S on each arc and its crossings, S = 0 throughout is checked:
// |S| <= 1e-8 of the switching scale (the singular test allows 1e-9 of flatness in the
// primer; S's rounding is ~1e-15).
void verify(const transfer_problem& problem, const solver_options& options, const shooting_problem& shooting,
            const shooting_costates& costates, solve_result& r, const burn_structure* prescribed) {
  auto& v = r.checks;
  v.switching_scale = costates.lambda_m0 / problem.exhaust_velocity_mps;
  v.min_switching_on_burn = INFINITY;
  v.max_switching_on_coast = -INFINITY;
  v.max_primer_angle_rad = 0;
  v.max_switch_residual_s = 0;
  v.switch_residual_limit_s = 1e-6;
  const planner_model& model = shooting.model();
  // Samples within this distance of a switch have |S| at rounding level; their sign is
  // checked at the arc ends instead (the crossing direction below).
  const double guard_s = 1e-3;
  std::vector<propagated_sample> at_switches;
  const double c = problem.exhaust_velocity_mps;
  bool thrust_in_the_dark = false;  // a sample with thrust where nu = 0 (fails switching_ok)
  auto observe = [&](const propagated_sample& s) {
    const vec3& p = s.primer;  // eq. 124: S = |p|/m - lambda_m/c
    const double sw = (p.norm() / s.mass_kg - s.lambda_m / c) / v.switching_scale;
    double nearest = INFINITY;
    for (double ts : r.switch_times_s) nearest = std::min(nearest, std::abs(s.t_s - ts));
    // (A prescribed schedule has no crossings to check: S is zero on both sides.)
    if (!prescribed && nearest == 0) at_switches.push_back(s);
    if (prescribed) {
      // Both extremes of S, whatever the thrust: on a singular arc they must both vanish.
      v.min_switching_on_burn = std::min(v.min_switching_on_burn, sw);
      v.max_switching_on_coast = std::max(v.max_switching_on_coast, sw);
    } else if (s.availability == 0) {
      // No thrust available (the umbra): S may take either sign, and no thrust may fall.
      if (s.thrust_on) thrust_in_the_dark = true;
    } else if (nearest > guard_s) {
      if (s.thrust_on)
        v.min_switching_on_burn = std::min(v.min_switching_on_burn, sw);
      else
        v.max_switching_on_coast = std::max(v.max_switching_on_coast, sw);
    }
    if (s.thrust_on) {
      // The direction the propagation integrated, as (alpha, beta) (eqs. 122-123),
      // against the primer composed from the model's B and Phi.
      double alpha, beta;
      thrust_angles(s.thrust_direction, alpha, beta);
      v.max_primer_angle_rad =
          std::max(v.max_primer_angle_rad, primer_angle(model, costates.lambda0, s.t_s, alpha, beta));
    }
  };
  const auto ev = shooting.evaluate(shooting.unknowns_from_costates(costates), false,
                                    verification_times(problem, options.verification_grid_per_rev, r.switch_times_s),
                                    observe, prescribed);
  if (!ev.ok) {
    // Nothing of an answer whose own verification does not propagate is verified.
    v.terminal_error_m = v.mass_costate_error = NAN;
    v.terminal_ok = v.mass_costate_ok = v.switching_ok = v.primer_ok = v.gap_ok = false;
    return;
  }
  // The terminal error and lambda_m(tf) of this propagation's own final state.
  v.terminal_error_m = (ev.roe_final_m - problem.roe_final_m).head(problem.dimension).lpNorm<Eigen::Infinity>();
  v.mass_costate_error = std::abs(ev.lambda_m_final - 1.0);
  // Its own switch list must be the reported one: the same count, the same thrust at the
  // start, and times within the switch tolerance (below; a missed or extra burn fails).
  bool switch_list_ok =
      ev.switch_times_s.size() == r.switch_times_s.size() && ev.thrust_on_at_start == r.thrust_on_at_start;
  // At each switch: S = 0 and the crossing's direction (check_crossings).
  const bool each_crossing_ok =
      check_crossings(shooting, costates, at_switches, r.thrust_on_at_start, ev.switch_times_s, switch_list_ok, v);
  const bool crossings_ok = at_switches.size() == r.switch_times_s.size() && each_crossing_ok;
  if (v.min_switching_on_burn == INFINITY) v.min_switching_on_burn = NAN;
  if (v.max_switching_on_coast == -INFINITY) v.max_switching_on_coast = NAN;
  v.terminal_ok = v.terminal_error_m <= options.accept_terminal_error_m;
  v.mass_costate_ok = v.mass_costate_error <= options.accept_mass_costate_error;
  if (prescribed) {
    constexpr double singular_switching_limit = 1e-8;
    v.switching_ok = switch_list_ok && std::abs(v.min_switching_on_burn) <= singular_switching_limit &&
                     std::abs(v.max_switching_on_coast) <= singular_switching_limit;
  } else {
    v.switching_ok = crossings_ok && switch_list_ok && !(v.min_switching_on_burn <= 0) &&
                     !(v.max_switching_on_coast >= 0) && !thrust_in_the_dark;
  }
  v.primer_ok = v.max_primer_angle_rad <= options.accept_primer_angle_rad;
  v.gap_ok = r.optimality_gap <= options.accept_optimality_gap;
}

verification_report verify_solution(const transfer_problem& problem, const solver_options& options,
                                    const solve_result& result) {
  const shooting_problem shooting(problem, solve_steps::integration_from(options));
  solve_result checked = result;
  const burn_structure schedule{result.thrust_on_at_start, result.switch_times_s};
  verify(problem, options, shooting, {result.lambda0, result.lambda_m0}, checked,
         (result.singular_arc || result.schedule_prescribed) ? &schedule : nullptr);
  return checked.checks;
}

std::vector<propagated_sample> sample_plan(const transfer_problem& problem, const solver_options& options,
                                           const solve_result& result, const std::vector<double>& times_s) {
  const shooting_problem shooting(problem, solve_steps::integration_from(options));
  const bool costates_known = result.lambda0.allFinite() && std::isfinite(result.lambda_m0);
  if (!costates_known) {
    if (result.status != solve_status::converged || result.burn_arcs != 0) return {};
    std::vector<propagated_sample> out(times_s.size());
    for (std::size_t i = 0; i < times_s.size(); ++i) {
      out[i].t_s = times_s[i];
      out[i].roe_m = shooting.model().transition(times_s[i], 0.0) * problem.roe_initial_m;
      out[i].mass_kg = problem.mass_kg;
    }
    return out;
  }
  const shooting_costates costates{result.lambda0, result.lambda_m0};
  const burn_structure schedule{result.thrust_on_at_start, result.switch_times_s};
  auto ev = shooting.evaluate(shooting.unknowns_from_costates(costates), false, times_s, nullptr,
                              (result.singular_arc || result.schedule_prescribed) ? &schedule : nullptr);
  if (!ev.ok || ev.samples.size() != times_s.size()) return {};
  return std::move(ev.samples);
}

trajectory_samples sample_trajectory(const transfer_problem& problem, const solver_options& options,
                                     const solve_result& result, int samples) {
  trajectory_samples out;
  if (!result.lambda0.allFinite() || !std::isfinite(result.lambda_m0)) return out;
  const shooting_problem shooting(problem, solve_steps::integration_from(options));
  const shooting_costates costates{result.lambda0, result.lambda_m0};
  std::vector<double> times(std::max(samples, 2));
  for (std::size_t i = 0; i < times.size(); ++i)
    times[i] = problem.duration_s * static_cast<double>(i) / static_cast<double>(times.size() - 1);
  // Each switch appears twice, so that a plot of the thrust flag has vertical edges.
  for (double ts : result.switch_times_s) times.insert(times.end(), {ts, ts});
  std::sort(times.begin(), times.end());
  const burn_structure schedule{result.thrust_on_at_start, result.switch_times_s};
  const auto ev = shooting.evaluate(shooting.unknowns_from_costates(costates), false, times, nullptr,
                                    (result.singular_arc || result.schedule_prescribed) ? &schedule : nullptr);
  const planner_model& model = shooting.model();
  for (std::size_t i = 0; i < ev.samples.size(); ++i) {
    const auto& s = ev.samples[i];
    bool on = s.thrust_on;
    if (i + 1 < ev.samples.size() && ev.samples[i + 1].t_s == s.t_s) on = !ev.samples[i + 1].thrust_on;
    const vec3 p = model.primer_map(s.t_s) * costates.lambda0;
    double alpha, beta;
    thrust_angles(p, alpha, beta);
    out.t_s.push_back(s.t_s);
    out.arg_latitude_rad.push_back(model.arg_latitude(s.t_s));
    out.mass_kg.push_back(s.mass_kg);
    out.alpha_rad.push_back(alpha);
    out.beta_rad.push_back(beta);
    out.switching.push_back(shooting.switching_function(costates, s.t_s, s.mass_kg, s.lambda_m));
    out.thrust_on.push_back(on ? 1 : 0);
    out.roe_m.push_back(s.roe_m);
    out.hill_m.push_back(model.hill_position(s.roe_m, s.t_s));
  }
  return out;
}

}  // namespace roeopt
