#include "solve/deputy_shadow.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/constants.hpp"
#include "dynamics/truth_propagation.hpp"
#include "solve/plan_export.hpp"
#include "solve/verification.hpp"

namespace roeopt {
namespace {

// Every edge of a timeline: the ends of its passages and of their umbrae, sorted.
std::vector<double> shadow_edges(const eclipse_timeline& timeline) {
  std::vector<double> edges;
  for (const auto& i : timeline.intervals_s) edges.insert(edges.end(), {i[0], i[1]});
  for (const auto& u : timeline.umbra_s) edges.insert(edges.end(), {u[0], u[1]});
  std::sort(edges.begin(), edges.end());
  return edges;
}

// The timeline of a problem's own nu (the chief's, as decoded): its passages (pieces with
// nu < 1, merged) and umbrae (nu = 0), as chief_eclipses sets them.
eclipse_timeline timeline_of(const thrust_availability& nu, eclipse_model model) {
  eclipse_timeline out;
  out.model = model;
  out.availability = nu;
  for (const auto& p : nu.pieces()) {
    if (p.kind == thrust_availability::level::full) continue;
    if (!out.intervals_s.empty() && out.intervals_s.back()[1] == p.t0_s)
      out.intervals_s.back()[1] = p.t1_s;
    else
      out.intervals_s.push_back({p.t0_s, p.t1_s});
  }
  out.umbra_s = nu.unavailable_intervals();
  const double tf = nu.duration_s();
  out.shadow_fraction = tf > 0 ? 1.0 - nu.integral(0.0, tf) / tf : 0.0;
  return out;
}

// The largest move of an edge from a to b; infinite when they differ in number (a
// passage that appears or vanishes, e.g. a grazing penumbra).
double edge_change_s(const eclipse_timeline& a, const eclipse_timeline& b) {
  const auto ea = shadow_edges(a), eb = shadow_edges(b);
  if (ea.size() != eb.size()) return INFINITY;
  double change = 0;
  for (std::size_t i = 0; i < ea.size(); ++i) change = std::max(change, std::abs(ea[i] - eb[i]));
  return change;
}

}  // namespace

eclipse_timeline deputy_eclipses(const transfer_problem& problem, const solver_options& options,
                                 const solve_result& plan, eclipse_model model, double epoch_julian_date) {
  const transfer_problem planned = as_planned(problem, plan);
  const double tf = problem.duration_s;
  const double n = problem.chief.mean_motion_rad_s;
  const double step_s = constants::two_pi / n / 256;
  // The samples: a uniform grid, and every time the ROE's rate jumps (the switches, the
  // edges of the plan's nu), so that the linear interpolant's error is the smooth one.
  std::vector<double> times = ephemeris_times(tf, step_s);
  times.insert(times.end(), plan.switch_times_s.begin(), plan.switch_times_s.end());
  if (planned.availability)
    for (double e : planned.availability->edges_s()) times.push_back(e);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  const auto samples = sample_plan(planned, options, plan, times);
  if (samples.size() != times.size())
    throw std::runtime_error("deputy_eclipses: the plan has no costates or its propagation failed");

  // The map of the truth flight and the exports (plan_ephemeris): the chief's mean
  // elements at t and X(t) to the deputy's ECI position.
  const truth_model map = problem.model == planner_model_kind::j2 ? truth_model::j2 : truth_model::two_body;
  const auto roe_at = [&](double t) -> vec6 {
    const auto it = std::upper_bound(times.begin(), times.end(), t);
    const std::size_t i =
        it == times.begin() ? 0
                            : std::min<std::size_t>(static_cast<std::size_t>(it - times.begin()) - 1, times.size() - 2);
    const double h = times[i + 1] - times[i];
    const double f = h > 0 ? std::clamp((t - times[i]) / h, 0.0, 1.0) : 0.0;
    return (1 - f) * samples[i].roe_m + f * samples[i + 1].roe_m;
  };
  const auto position = [&](double t) {
    return deputy_cartesian_state(chief_mean_elements_at(problem, t), roe_at(t), map).position_m;
  };

  // The chief's bounds widened by the separation: |r_d - r_c| <= D, |v_d - v_c| <= 4 n D
  // (relative motion about a near-circular orbit moves at a few n times its size; the
  // factor 4 and the 1.5 D + 100 m margin over the sampled separation are generous, not
  // proven), and |d r^/dt| <= |v| / |r|.
  const chief_ephemeris chief(problem.chief, problem.model, epoch_julian_date);
  double separation = 0;
  for (std::size_t i = 0; i < times.size(); ++i)
    separation = std::max(separation, (position(times[i]) - chief.position_m(times[i])).norm());
  const double d = 1.5 * separation + 100.0;
  path_bounds bounds;
  bounds.speed_mps = chief.speed_bound_mps() + 4 * n * d;
  bounds.min_radius_m = chief.min_radius_m() - d;
  bounds.max_radius_m = chief.max_radius_m() + d;
  bounds.direction_rate = std::max(chief.direction_rate_bound(), bounds.speed_mps / bounds.min_radius_m);
  eclipse_timeline out = eclipses_along(model, position, bounds, epoch_julian_date, tf);
  out.shadow_of = shadow_body::deputy;
  return out;
}

solve_result solve_in_shadow(const transfer_problem& problem, const solver_options& options,
                             const std::optional<costate_guess>& guess, const operations_options& operations,
                             eclipse_model model, shadow_body shadow_of, double epoch_julian_date,
                             const std::shared_ptr<const eclipse_timeline>& start) {
  const bool own_shadow = shadow_of == shadow_body::deputy && model != eclipse_model::none && problem.availability;
  if (!own_shadow) return solve_operational(problem, options, guess, operations);
  transfer_problem current = problem;
  std::shared_ptr<const eclipse_timeline> used = start;
  if (used) current.availability = std::shared_ptr<const thrust_availability>(used, &used->availability);
  eclipse_timeline previous = used ? *used : timeline_of(*problem.availability, model);
  solve_result plan = solve_operational(current, options, guess, operations);
  plan.planned_shadow = used;
  int rounds = 0;
  double change = INFINITY;
  while (plan.status == solve_status::converged && rounds < max_shadow_rounds) {
    std::shared_ptr<eclipse_timeline> next;
    try {
      next = std::make_shared<eclipse_timeline>(deputy_eclipses(problem, options, plan, model, epoch_julian_date));
    } catch (const std::exception& error) {  // a converged plan whose propagation fails: a status, not a crash
      plan.status = solve_status::failed;
      plan.message = std::string("eclipse.shadow_of deputy: the planned deputy path: ") + error.what();
      break;
    }
    change = edge_change_s(previous, *next);
    if (change < edge_tolerance_s) break;  // the plan's nu is its own path's
    next->shadow_rounds = ++rounds;
    used = next;
    current.availability = std::shared_ptr<const thrust_availability>(used, &used->availability);
    const double time_so_far = plan.solve_time_s;
    solve_result again = solve_operational(current, options, plan.as_guess(), operations);
    again.solve_time_s += time_so_far;
    plan = std::move(again);
    plan.planned_shadow = used;
    previous = *used;
  }
  if (!used) {  // the chief's (or the start's) nu was already the deputy path's
    auto same = std::make_shared<eclipse_timeline>(previous);
    same->shadow_of = shadow_body::deputy;
    used = same;
    plan.planned_shadow = used;
  }
  if (plan.status == solve_status::converged && !(change < edge_tolerance_s))
    plan.warnings.push_back(
        "eclipse.shadow_of deputy: the shadow's edges along the planned deputy path still moved by " +
        std::to_string(change) + " s after " + std::to_string(rounds) + " re-plans (the plan holds the last nu)");
  return plan;
}

}  // namespace roeopt
