#include "io/solution_file.hpp"

#include <ctime>

#include "io/hdf5_file.hpp"
#include "io/text_util.hpp"
#include "roeopt_version.hpp"

namespace roeopt {

namespace {

std::vector<double> to_vector(const vec6& v) { return {v.data(), v.data() + v.size()}; }

void write_scalar(hdf5_writer& out, const std::string& path, double value, const std::string& units) {
  out.write_doubles(path, {value}, units);
}

void write_flag(hdf5_writer& out, const std::string& path, bool value) {
  out.write_int8(path, {static_cast<std::int8_t>(value ? 1 : 0)}, "1");
}

void write_trajectory(hdf5_writer& out, const trajectory_samples& tr) {
  const std::size_t n = tr.t_s.size();
  out.write_doubles("/trajectory/t_s", tr.t_s, "s");
  out.write_doubles("/trajectory/arg_latitude_rad", tr.arg_latitude_rad, "rad");
  out.write_doubles("/trajectory/mass_kg", tr.mass_kg, "kg");
  std::vector<std::int8_t> on(tr.thrust_on.size());
  for (std::size_t i = 0; i < on.size(); ++i) on[i] = static_cast<std::int8_t>(tr.thrust_on[i] != 0 ? 1 : 0);
  out.write_int8("/trajectory/thrust_on", on, "1");
  out.write_doubles("/trajectory/alpha_rad", tr.alpha_rad, "rad");
  out.write_doubles("/trajectory/beta_rad", tr.beta_rad, "rad");
  // S = |B^T lambda| / m - lambda_m / c (model.md sec. 4): lambda is conjugate to X [m] for
  // the objective m(tf) [kg], so both terms are in s/m.
  out.write_doubles("/trajectory/switching_function", tr.switching, "s/m");
  out.set_attribute("/trajectory/switching_function", "definition",
                    std::string("S(t) = |B(t)^T lambda(t)| / m(t) - lambda_m(t) / c (model.md sec. 4)"));
  std::vector<double> roe;
  roe.reserve(tr.roe_m.size() * 6);
  for (const auto& x : tr.roe_m) roe.insert(roe.end(), x.data(), x.data() + 6);
  out.write_doubles_2d("/trajectory/roe_m", roe, tr.roe_m.size(), 6, "m");
  out.set_attribute("/trajectory/roe_m", "columns", std::string("a_c [da, dlambda, dex, dey, dix, diy]"));
  std::vector<double> hill;
  hill.reserve(tr.hill_m.size() * 3);
  for (const auto& r : tr.hill_m) hill.insert(hill.end(), r.data(), r.data() + 3);
  out.write_doubles_2d("/trajectory/hill_m", hill, tr.hill_m.size(), 3, "m");
  out.set_attribute("/trajectory/hill_m", "columns",
                    std::string("radial (away from the Earth), along-track, cross-track (model.md sec. 7)"));
  out.set_attribute("/trajectory", "samples", static_cast<std::int64_t>(n));
}

// The issue 9 /truth/ group: the flown manoeuvre's sampled states and its summary.
void write_truth(hdf5_writer& out, const truth_report& t) {
  out.write_string("/truth/model", to_string(t.model));
  write_flag(out, "/truth/ok", t.ok);
  out.write_string("/truth/message", t.message);
  write_scalar(out, "/truth/terminal_error_m", t.terminal_error_m, "m");
  out.write_doubles("/truth/terminal_error_vector_m", to_vector(t.terminal_error_vector_m), "m");
  write_scalar(out, "/truth/final_mass_kg", t.final_mass_kg, "kg");
  write_scalar(out, "/truth/delta_v_mps", t.delta_v_mps, "m/s");
  out.write_int32("/truth/refine_iterations", {t.refine_iterations}, "1");
  write_scalar(out, "/truth/delta_v_change_mps", t.delta_v_change_mps, "m/s");
  out.write_doubles("/truth/target_shift_m", to_vector(t.target_shift_m), "m");
  if (t.samples.empty()) return;
  const std::size_t n = t.samples.size();
  std::vector<double> time, mass, chief_r, chief_v, deputy_r, deputy_v, rtn, roe;
  for (const auto& s : t.samples) {
    time.push_back(s.t_s);
    mass.push_back(s.mass_kg);
    chief_r.insert(chief_r.end(), s.chief.position_m.data(), s.chief.position_m.data() + 3);
    chief_v.insert(chief_v.end(), s.chief.velocity_mps.data(), s.chief.velocity_mps.data() + 3);
    deputy_r.insert(deputy_r.end(), s.deputy.position_m.data(), s.deputy.position_m.data() + 3);
    deputy_v.insert(deputy_v.end(), s.deputy.velocity_mps.data(), s.deputy.velocity_mps.data() + 3);
    rtn.insert(rtn.end(), s.relative_rtn_m.data(), s.relative_rtn_m.data() + 3);
    roe.insert(roe.end(), s.mean_roe_m.data(), s.mean_roe_m.data() + 6);
  }
  out.write_doubles("/truth/t_s", time, "s");
  out.write_doubles("/truth/deputy_mass_kg", mass, "kg");
  out.write_doubles_2d("/truth/chief_position_m", chief_r, n, 3, "m");
  out.write_doubles_2d("/truth/chief_velocity_mps", chief_v, n, 3, "m/s");
  out.write_doubles_2d("/truth/deputy_position_m", deputy_r, n, 3, "m");
  out.write_doubles_2d("/truth/deputy_velocity_mps", deputy_v, n, 3, "m/s");
  out.write_doubles_2d("/truth/relative_rtn_m", rtn, n, 3, "m");
  out.write_doubles_2d("/truth/mean_roe_m", roe, n, 6, "m");
  out.set_attribute("/truth/chief_position_m", "frame", std::string("ECI (Earth-centred inertial)"));
  out.set_attribute("/truth/relative_rtn_m", "columns",
                    std::string("deputy minus chief in the chief's RTN frame: radial out, along-track, normal"));
  out.set_attribute("/truth/mean_roe_m", "columns",
                    std::string("a_c [da, dlambda, dex, dey, dix, diy] of mean elements (osculating in two-body)"));
}

void write_checks(hdf5_writer& out, const verification_report& c) {
  write_scalar(out, "/summary/checks/terminal_error_m", c.terminal_error_m, "m");
  write_scalar(out, "/summary/checks/mass_costate_error", c.mass_costate_error, "1");
  write_scalar(out, "/summary/checks/min_switching_on_burn", c.min_switching_on_burn, "1");
  write_scalar(out, "/summary/checks/max_switching_on_coast", c.max_switching_on_coast, "1");
  write_scalar(out, "/summary/checks/switching_scale", c.switching_scale, "s/m");
  write_scalar(out, "/summary/checks/max_primer_angle_rad", c.max_primer_angle_rad, "rad");
  write_scalar(out, "/summary/checks/max_switch_residual_s", c.max_switch_residual_s, "s");
  write_scalar(out, "/summary/checks/switch_residual_limit_s", c.switch_residual_limit_s, "s");
  write_flag(out, "/summary/checks/terminal_ok", c.terminal_ok);
  write_flag(out, "/summary/checks/mass_costate_ok", c.mass_costate_ok);
  write_flag(out, "/summary/checks/switching_ok", c.switching_ok);
  write_flag(out, "/summary/checks/primer_ok", c.primer_ok);
  write_flag(out, "/summary/checks/gap_ok", c.gap_ok);
  write_flag(out, "/summary/checks/all_ok", c.all_ok());
}

}  // namespace

void write_solution_file(const std::string& path, const case_config& config, const solve_result& result,
                         const std::optional<trajectory_samples>& trajectory) {
  hdf5_writer out(path);
  out.set_attribute("/", "roeopt_version", std::string(version_string));
  out.set_attribute("/", "git_commit", std::string(git_commit));
  out.set_attribute("/", "created_utc", utc_timestamp());
  out.set_attribute("/", "schema_version", static_cast<std::int64_t>(solution_schema_version));
  out.set_attribute("/", "status", std::string(to_string(result.status)));
  out.set_attribute("/", "config_source", config.source_name);

  if (trajectory) write_trajectory(out, *trajectory);
  out.write_doubles("/switch_times_s", result.switch_times_s, "s");

  out.write_string("/summary/status", to_string(result.status));
  out.write_string("/summary/message", result.message);
  write_scalar(out, "/summary/delta_v_mps", result.delta_v_mps, "m/s");
  write_scalar(out, "/summary/propellant_kg", result.propellant_kg, "kg");
  write_scalar(out, "/summary/final_mass_kg", result.final_mass_kg, "kg");
  write_scalar(out, "/summary/burn_time_s", result.burn_time_s, "s");
  out.write_int32("/summary/burn_arcs", {result.burn_arcs}, "1");
  write_flag(out, "/summary/thrust_on_at_start", result.thrust_on_at_start);
  write_flag(out, "/summary/singular_arc", result.singular_arc);
  write_scalar(out, "/summary/terminal_error_m", result.terminal_error_m, "m");
  out.write_doubles("/summary/terminal_error_vector_m", to_vector(result.terminal_error_vector_m), "m");
  // Costates in the normalisation of model.md sec. 4 (lambda_m(tf) = 1, objective m(tf) in kg).
  out.write_doubles("/summary/lambda0", to_vector(result.lambda0), "kg/m");
  write_scalar(out, "/summary/lambda_m0", result.lambda_m0, "1");
  write_scalar(out, "/summary/min_thrust_N", result.min_thrust_N, "N");
  write_scalar(out, "/summary/dual_bound_mps", result.dual_bound_mps, "m/s");
  write_scalar(out, "/summary/dual_bound_error_mps", result.dual_bound_error_mps, "m/s");
  write_scalar(out, "/summary/optimality_gap", result.optimality_gap, "1");
  out.write_int32("/summary/iterations", {result.iterations}, "1");
  write_scalar(out, "/summary/solve_time_s", result.solve_time_s, "s");
  write_flag(out, "/summary/warm_started", result.warm_started);
  out.write_doubles("/summary/reach_direction", to_vector(result.reach_minimiser), "1");
  write_checks(out, result.checks);
  out.write_string("/summary/model", to_string(config.problem.model));
  if (!result.warnings.empty()) out.write_strings("/summary/warnings", result.warnings);
  if (result.truth) write_truth(out, *result.truth);

  const transfer_problem& p = config.problem;
  write_scalar(out, "/problem/semi_major_axis_m", p.chief.semi_major_axis_m, "m");
  write_scalar(out, "/problem/mean_motion_rad_s", p.chief.mean_motion_rad_s, "rad/s");
  write_scalar(out, "/problem/theta0_rad", p.chief.theta0_rad, "rad");
  write_scalar(out, "/problem/mass_kg", p.mass_kg, "kg");
  write_scalar(out, "/problem/thrust_N", p.thrust_N, "N");
  write_scalar(out, "/problem/exhaust_velocity_mps", p.exhaust_velocity_mps, "m/s");
  write_scalar(out, "/problem/duration_s", p.duration_s, "s");
  out.write_int32("/problem/dimension", {p.dimension}, "1");
  out.write_doubles("/problem/roe_initial_m", to_vector(p.roe_initial_m), "m");
  out.write_doubles("/problem/roe_final_m", to_vector(p.roe_final_m), "m");

  out.write_string("/config", config.resolved_yaml);
  out.commit();
}

}  // namespace roeopt
