#include "solve/plan_export.hpp"

#include "dynamics/thrust_availability.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/constants.hpp"
#include "dynamics/j2_mean_model.hpp"
#include "dynamics/mean_osculating.hpp"
#include "ocp/shooting_detail.hpp"
#include "solve/fixed_steering.hpp"
#include "solve/truth_check.hpp"
#include "solve/verification.hpp"

namespace roeopt {

std::vector<burn_record> burn_records(const transfer_problem& problem, const solver_options& options,
                                      const solve_result& result, const std::vector<std::array<double, 2>>& burns_s,
                                      int max_panels_per_rev) {
  if (burns_s.empty()) return {};
  // A fixed-steered plan (solve/fixed_steering.hpp) has no costates: each burn's own direction.
  const std::optional<fixed_plan> fixed = fixed_plan_of(result, problem.duration_s);
  if (!fixed && (!result.lambda0.allFinite() || !std::isfinite(result.lambda_m0))) return {};
  if (fixed && fixed->burns.size() != burns_s.size())
    throw std::runtime_error("burn_records: the burn list does not match the fixed-steered plan's burns");
  std::vector<double> times;
  for (const auto& burn : burns_s) times.insert(times.end(), {burn[0], burn[1]});
  std::sort(times.begin(), times.end());  // (already in order; sorting guards the propagation's contract)
  const auto samples = sample_plan(problem, options, result, times);
  if (samples.size() != times.size()) throw std::runtime_error("burn_records: the propagation of the plan failed");
  const auto mass_at = [&](double t) {
    const auto it = std::lower_bound(times.begin(), times.end(), t);
    return samples[static_cast<std::size_t>(it - times.begin())].mass_kg;
  };
  const auto planner = problem.planner();
  const double period_s = constants::two_pi / problem.chief.mean_motion_rad_s;
  const double c = problem.exhaust_velocity_mps;
  std::vector<burn_record> out;
  for (const auto& burn : burns_s) {
    burn_record b;
    b.start_s = burn[0];
    b.end_s = burn[1];
    b.duration_s = b.end_s - b.start_s;
    b.mass_before_kg = mass_at(b.start_s);
    b.mass_after_kg = mass_at(b.end_s);
    // log1p of the exact difference: ln of a ratio within 1e-5 of 1 would lose five digits.
    b.dv_mps = c * std::log1p((b.mass_before_kg - b.mass_after_kg) / b.mass_after_kg);
    // nu T/m with dm/dt = -nu T/c (nu = 1 where the whole thrust is available: m linear on
    // the arc, between the propagation's own masses; in a penumbra m follows the integral
    // of nu, scaled so that it too ends at the propagation's mass).
    const transfer_problem planned = as_planned(problem, result);  // the nu the plan was solved with
    const thrust_availability* available = planned.thrust_restricted() ? planned.availability.get() : nullptr;
    const double available_s = available ? available->integral(b.start_s, b.end_s) : b.duration_s;
    const auto accel = [&](double t) {
      const double fraction =
          available ? available->integral(b.start_s, t) / available_s : (t - b.start_s) / b.duration_s;
      const double m = b.mass_before_kg + (b.mass_after_kg - b.mass_before_kg) * fraction;
      return (available ? available->at(t) : 1.0) * problem.thrust_N / m;
    };
    const int panels = std::max(1, static_cast<int>(std::ceil(b.duration_s / period_s * max_panels_per_rev)));
    const double h = b.duration_s / panels;
    for (int k = 0; k < panels; ++k) {
      const double mid = b.start_s + (k + 0.5) * h;
      for (std::size_t j = 0; j < shooting_detail::gauss_nodes.size(); ++j) {
        const double t = mid + 0.5 * h * shooting_detail::gauss_nodes[j];
        const fixed_burn* steering = fixed ? fixed->burn_at(t) : nullptr;
        const vec3 p = steering ? fixed_direction(steering->alpha_rad, steering->beta_rad)
                                : vec3(planner->primer_map(t) * result.lambda0);
        const double norm = p.norm();
        if (norm > 0) b.dv_rtn_mps += 0.5 * h * shooting_detail::gauss_weights[j] * accel(t) * p / norm;
      }
    }
    thrust_angles(b.dv_rtn_mps, b.mean_alpha_rad, b.mean_beta_rad);
    out.push_back(b);
  }
  return out;
}

keplerian_elements chief_mean_elements_at(const transfer_problem& problem, double t_s) {
  keplerian_elements e = chief_elements(problem.chief);
  const double n = problem.chief.mean_motion_rad_s;
  if (problem.model == planner_model_kind::j2) {
    const j2_secular_terms j = j2_secular_terms::of(e.semi_major_axis_m, e.eccentricity, e.inclination_rad);
    e.raan_rad += -2.0 * j.kappa * std::cos(e.inclination_rad) * t_s;
    e.arg_perigee_rad += j.kappa * j.q * t_s;
    e.mean_anomaly_rad += (n + j.kappa * j.eta * j.p) * t_s;
  } else {
    e.mean_anomaly_rad += n * t_s;
  }
  return e;
}

std::vector<double> ephemeris_times(double duration_s, double step_s) {
  if (!(step_s > 0)) throw std::invalid_argument("ephemeris_times: the step must be positive");
  std::vector<double> times;
  const auto steps = static_cast<long long>(std::floor(duration_s / step_s));
  for (long long k = 0; k <= steps; ++k) times.push_back(static_cast<double>(k) * step_s);
  // tf itself, unless the grid already ends within rounding of it.
  if (duration_s - times.back() > 1e-9 * duration_s) times.push_back(duration_s);
  return times;
}

std::vector<ephemeris_point> truth_ephemeris(const transfer_problem& problem, const solve_result& result,
                                             truth_model model, double step_s) {
  const std::vector<double> times = ephemeris_times(problem.duration_s, step_s);
  const truth_report flight = fly_plan(problem, result, model, times);
  if (!flight.flown || flight.samples.size() != times.size())
    throw std::runtime_error("the truth flight of the plan failed: " + flight.message);
  std::vector<ephemeris_point> out;
  out.reserve(times.size());
  for (const auto& s : flight.samples) out.push_back({s.t_s, s.deputy});
  return out;
}

std::vector<ephemeris_point> plan_ephemeris(const transfer_problem& problem, const solver_options& options,
                                            const solve_result& result, double step_s) {
  const std::vector<double> times = ephemeris_times(problem.duration_s, step_s);
  const auto samples = sample_plan(problem, options, result, times);
  if (samples.size() != times.size())
    throw std::runtime_error("plan_ephemeris: the plan has no costates or its propagation failed");
  const truth_model map = problem.model == planner_model_kind::j2 ? truth_model::j2 : truth_model::two_body;
  std::vector<ephemeris_point> out;
  out.reserve(times.size());
  for (std::size_t i = 0; i < times.size(); ++i)
    out.push_back({times[i], deputy_cartesian_state(chief_mean_elements_at(problem, times[i]), samples[i].roe_m, map)});
  return out;
}

}  // namespace roeopt
