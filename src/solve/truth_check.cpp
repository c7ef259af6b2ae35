#include "solve/truth_check.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "solve/burn_constraints.hpp"
#include "solve/deputy_shadow.hpp"
#include "solve/fixed_steering.hpp"
#include "dynamics/sun_ephemeris.hpp"

namespace roeopt {

keplerian_elements chief_elements(const chief_orbit& chief) {
  return {chief.semi_major_axis_m, chief.eccentricity,    chief.inclination_rad,
          chief.raan_rad,          chief.arg_perigee_rad, chief.theta0_rad - chief.arg_perigee_rad};
}

truth_report fly_plan(const transfer_problem& problem, const solve_result& plan, truth_model model, int samples,
                      eclipse_model shadow, double epoch_julian_date) {
  std::vector<double> times;
  if (samples >= 2)
    for (int i = 0; i < samples; ++i) times.push_back(problem.duration_s * i / (samples - 1));
  return fly_plan(problem, plan, model, times, shadow, epoch_julian_date);
}

truth_report fly_plan(const transfer_problem& problem, const solve_result& plan, truth_model model,
                      const std::vector<double>& sample_times_s, eclipse_model shadow, double epoch_julian_date) {
  truth_report report;
  report.model = model;
  const std::optional<fixed_plan> fixed = fixed_plan_of(plan, problem.duration_s);
  if (!fixed && (!plan.lambda0.allFinite() || !std::isfinite(plan.lambda_m0))) {
    report.message = "not flown: the plan has no costates";
    return report;
  }
  const auto planner = problem.planner();
  const vec6 lambda0 = plan.lambda0;
  thrust_schedule schedule;
  schedule.on_at_start = plan.thrust_on_at_start;
  schedule.switch_times_s = plan.switch_times_s;
  schedule.thrust_N = problem.thrust_N;
  schedule.exhaust_velocity_mps = problem.exhaust_velocity_mps;
  // The thrust points along the primer p = B^T lambda(t) (eqs. 122-123): (alpha, beta) in RTN.
  schedule.direction_rtn = [planner, lambda0](double t_s) {
    const vec3 p = planner->primer_map(t_s) * lambda0;
    const double norm = p.norm();
    return norm > 0 ? vec3(p / norm) : vec3(0, 1, 0);
  };
  // A fixed-steered plan (solve/fixed_steering.hpp): each burn's own direction.
  if (fixed)
    schedule.direction_rtn = [steering = *fixed](double t_s) {
      const fixed_burn* b = steering.burn_at(t_s);
      return b ? fixed_direction(b->alpha_rad, b->beta_rad) : vec3(0, 1, 0);
    };
  // The nu the plan was solved with (along the chief's orbit, or its own deputy path).
  const std::shared_ptr<const thrust_availability> planned_nu = as_planned(problem, plan).availability;
  if (shadow != eclipse_model::none) {
    schedule.availability = [shadow, epoch_julian_date](double t_s, const vec3& deputy_position_m) {
      return lit_fraction(shadow, deputy_position_m, sun_position_eme2000_m(epoch_julian_date + t_s / 86400.0));
    };
    if (planned_nu) schedule.availability_edges_s = planned_nu->edges_s();
  } else if (planned_nu && !planned_nu->always_full()) {
    // The plan's own nu(t), as planned.
    const auto available = planned_nu;
    schedule.availability = [available](double t_s, const vec3&) { return available->at(t_s); };
    schedule.availability_edges_s = available->edges_s();
  }
  truth_settings settings;
  settings.model = model;
  settings.sample_times_s = sample_times_s;
  const truth_result flight = fly_truth(chief_elements(problem.chief), problem.roe_initial_m, problem.mass_kg,
                                        problem.duration_s, schedule, settings);
  report.flown = flight.ok;
  report.message = flight.message;
  report.samples = flight.samples;
  if (!flight.ok) return report;
  report.final_mass_kg = flight.final_mass_kg;
  report.delta_v_mps = flight.delta_v_mps;
  if (shadow != eclipse_model::none)
    report.thrust_in_own_shadow_s =
        (flight.final_mass_kg - plan.final_mass_kg) * problem.exhaust_velocity_mps / problem.thrust_N;
  report.terminal_error_vector_m = flight.final_roe_m - problem.roe_final_m;
  report.terminal_error_m = report.terminal_error_vector_m.head(problem.dimension).lpNorm<Eigen::Infinity>();
  return report;
}

solve_result solve_with_truth(const transfer_problem& problem, const solver_options& options,
                              const std::optional<costate_guess>& guess, const truth_options& truth,
                              const operations_options& operations) {
  solve_result plan =
      solve_in_shadow(problem, options, guess, operations, truth.shadow, truth.plan_shadow_of, truth.epoch_julian_date);
  if (!truth.enabled) return plan;
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  if (plan.status != solve_status::converged) {
    truth_report report;
    report.model = truth.model;
    report.message = "not flown: the plan is " + std::string(to_string(plan.status));
    report.tolerance_m = truth.tolerance_m;
    plan.truth = report;
    return plan;
  }
  truth_report report =
      fly_plan(problem, plan, truth.model, truth.refine ? 0 : truth.samples, truth.shadow, truth.epoch_julian_date);
  if (report.flown) report.refine_history_m = {report.terminal_error_m};
  const double first_delta_v = plan.delta_v_mps;
  const double requested_target_dual_bound = plan.dual_bound_mps;  // re-planning certifies shifted targets
  if (truth.refine && report.flown) {
    // Target shifting: the planner aims at Xf - (accumulated miss), so that the real
    // manoeuvre lands on Xf. The truth map is the identity plus a bias that changes
    // slowly with the target, so the miss falls by orders of magnitude each round.
    vec6 shift = vec6::Zero();
    int rounds = 0;
    const int nd = problem.dimension;
    std::vector<double> history{report.terminal_error_m};
    bool diverged = false;
    while (report.flown && report.terminal_error_m > truth.tolerance_m && rounds < truth.max_rounds) {
      const vec6 previous_shift = shift;
      shift.head(nd) -= report.terminal_error_vector_m.head(nd);
      // Warm-started from the previous round's answer; solve() falls back to the cold
      // start and its whole rescue chain when that start does not converge.
      // (In the deputy's own shadow, its rounds start from the previous plan's nu.)
      auto replan = [&](const vec6& target_shift) {
        transfer_problem shifted = problem;
        shifted.roe_final_m = problem.roe_final_m + target_shift;
        return solve_in_shadow(shifted, options, plan.as_guess(), operations, truth.shadow, truth.plan_shadow_of,
                               truth.epoch_julian_date, plan.planned_shadow);
      };
      solve_result next = replan(shift);
      // If that fails, the components of the miss already within the tolerance keep
      // their previous shift and only the others move. Near the free drift a miss of a
      // few millimetres in the e-vector (within a 1-cm tolerance) moves the optimum
      // across the birth of a burn in the coast, where the costates are nearly
      // undetermined and no start converges; the same target without that part solves
      // as before (measured on the SSO map, da = -100 m, D = 1800 m).
      if (next.status != solve_status::converged) {
        vec6 partial = previous_shift;
        for (int i = 0; i < nd; ++i)
          if (std::abs(report.terminal_error_vector_m(i)) > truth.tolerance_m)
            partial(i) -= report.terminal_error_vector_m(i);
        if (partial != shift) {
          solve_result within = replan(partial);
          if (within.status == solve_status::converged) {
            shift = partial;
            next = std::move(within);
          }
        }
      }
      ++rounds;
      plan = std::move(next);
      if (plan.status != solve_status::converged) break;
      const double previous_miss = report.terminal_error_m;
      report = fly_plan(problem, plan, truth.model, 0, truth.shadow, truth.epoch_julian_date);
      if (!report.flown) break;
      history.push_back(report.terminal_error_m);
      // The truth map is the identity plus a slowly varying bias, so each round shrinks
      // the miss by orders of magnitude; a miss that grows means the bias varies as fast
      // as the shift (the linearisation has failed): further rounds only move away.
      if (report.terminal_error_m > truth.tolerance_m && report.terminal_error_m >= previous_miss) {
        diverged = true;
        break;
      }
    }
    report.refine_history_m = history;
    report.diverged = diverged;
    report.refine_end = plan.status != solve_status::converged         ? refine_termination::solve_failed
                        : !report.flown                                ? refine_termination::flight_failed
                        : report.terminal_error_m <= truth.tolerance_m ? refine_termination::landed
                        : diverged                                     ? refine_termination::diverged
                                                                       : refine_termination::max_rounds;
    report.refine_iterations = rounds;
    report.target_shift_m = shift;
    report.delta_v_change_mps = plan.delta_v_mps - first_delta_v;
    if (plan.status == solve_status::converged && report.flown && truth.samples >= 2)
      report.samples =
          fly_plan(problem, plan, truth.model, truth.samples, truth.shadow, truth.epoch_julian_date).samples;
    std::ostringstream msg;
    msg.precision(4);
    if (diverged) {
      msg << "refinement diverged: the truth miss did not shrink in round " << rounds << " (history";
      for (double m : history) msg << " " << m;
      msg << " m); the plan does not land within truth.tolerance_m = " << truth.tolerance_m << " m";
      plan.status = solve_status::failed;
      plan.message = msg.str();
    } else if (plan.status != solve_status::converged) {
      msg << "refinement round " << rounds << ": the re-planned solve is " << to_string(plan.status) << " ("
          << plan.message << ")";
      plan.status = solve_status::failed;
      plan.message = msg.str();
    } else if (!report.flown) {
      plan.status = solve_status::failed;
      plan.message = "refinement: the truth flight failed: " + report.message;
    } else if (report.terminal_error_m > truth.tolerance_m) {
      msg << "refinement did not land: truth miss " << report.terminal_error_m << " m after " << rounds
          << (rounds == 1 ? " round" : " rounds") << " exceeds truth.tolerance_m = " << truth.tolerance_m << " m";
      plan.status = solve_status::failed;
      plan.message = msg.str();
    } else {
      msg << "; refined in " << rounds << (rounds == 1 ? " round" : " rounds") << " to a truth miss of "
          << report.terminal_error_m << " m";
      plan.message += msg.str();
    }
  } else if (report.flown && report.terminal_error_m > truth.tolerance_m) {
    // Flown without refinement: the plan stands (the planner converged), and the miss
    // says how far the real manoeuvre lands from the target.
    std::ostringstream msg;
    msg.precision(4);
    msg << "the truth miss " << report.terminal_error_m << " m exceeds truth.tolerance_m = " << truth.tolerance_m
        << " m (--refine re-plans until it lands)";
    report.message = msg.str();
  } else if (!report.flown) {
    // A flight that cannot be completed (an orbit reaching the Earth, an integrator
    // failure) leaves an answer whose real effect is unknown: failed, with the reason.
    plan.status = solve_status::failed;
    plan.message = std::string(truth.refine ? "refinement: " : "") + "the truth flight failed: " + report.message;
    if (truth.refine) report.refine_end = refine_termination::flight_failed;
  }
  report.requested_target_dual_bound_mps = requested_target_dual_bound;
  report.elapsed_s = elapsed();
  report.tolerance_m = truth.tolerance_m;
  plan.truth = report;
  return plan;
}

std::vector<std::string> domain_warnings(const transfer_problem& problem) {
  std::vector<std::string> out;
  std::ostringstream msg;
  msg.precision(3);
  const double a = problem.chief.semi_major_axis_m;
  const double revolutions = problem.revolutions();
  if (problem.chief.eccentricity > 0.01 && problem.model == planner_model_kind::keplerian) {
    msg << "chief eccentricity " << problem.chief.eccentricity
        << " is above about 0.01: the near-circular planner neglects it; plan with model: eccentric, or measure "
           "the error with --truth two-body";
    out.push_back(msg.str());
    msg.str("");
  } else if (problem.chief.eccentricity > 0.3 && problem.model == planner_model_kind::j2) {
    // B_mean is a 64-sample Fourier series in theta, whose harmonics fall like e^k
    // (model.md sec. 10): measured 0.72 m in J2 truth at e = 0.3, 56 m at e = 0.7.
    msg << "chief eccentricity " << problem.chief.eccentricity
        << " is above about 0.3: the J2 planner's control matrix does not resolve it (tens of metres of miss at "
           "e = 0.7); measure with --truth j2";
    out.push_back(msg.str());
    msg.str("");
  }
  if (revolutions > 50) {
    msg << "duration of " << revolutions
        << " revolutions: the linear model's errors grow with time; measure them with --truth j2";
    out.push_back(msg.str());
    msg.str("");
  } else if (problem.model == planner_model_kind::keplerian && revolutions > 5) {
    msg << "duration of " << revolutions
        << " revolutions with the Keplerian planner: J2 moves the ROE by tens of metres over 15 revolutions; "
           "plan with model: j2, or measure with --truth j2";
    out.push_back(msg.str());
    msg.str("");
  }
  const double separation =
      std::max(problem.roe_initial_m.lpNorm<Eigen::Infinity>(), problem.roe_final_m.lpNorm<Eigen::Infinity>());
  if (separation > 0.01 * a) {
    msg << "separation of " << separation / 1000.0 << " km is above about 1 % of a (" << 0.01 * a / 1000.0
        << " km): the linearised ROE model's error grows with its square; measure it with --truth two-body";
    out.push_back(msg.str());
  }
  return out;
}

}  // namespace roeopt
