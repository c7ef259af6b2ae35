#include "io/solution_file.hpp"

#include <ctime>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "io/hdf5_file.hpp"
#include "io/result_fields.hpp"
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

// One field of result_fields() (or a part's) as the dataset `path`: numbers and lists with
// their units, integers as int32, flags as int8 0/1, texts as strings.
void write_field(hdf5_writer& out, const std::string& path, const char* units, const result_value& field) {
  std::visit(
      [&](const auto& value) {
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, double>)
          write_scalar(out, path, value, units);
        else if constexpr (std::is_same_v<T, int>)
          out.write_int32(path, {value}, units);
        else if constexpr (std::is_same_v<T, bool>)
          write_flag(out, path, value);
        else if constexpr (std::is_same_v<T, std::string>)
          out.write_string(path, value);
        else if constexpr (std::is_same_v<T, std::vector<double>>)
          out.write_doubles(path, value, units);
        else if constexpr (std::is_same_v<T, interval_list>) {
          std::vector<double> flat;  // row-major n x 2: [start, end] per row
          for (const auto& interval : value) flat.insert(flat.end(), interval.begin(), interval.end());
          out.write_doubles_2d(path, flat, value.size(), 2, units);
        } else
          out.write_strings(path, value);  // (an empty list: a dataset of 0 texts)
      },
      field);
}

template <class Part>
void write_part(hdf5_writer& out, const std::string& group, const std::vector<part_field<Part>>& fields,
                const Part& part) {
  for (const auto& field : fields)
    if (field.in_file) write_field(out, group + "/" + field.name, field.units, field.value(part));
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
  // The thrust direction's angles in the deputy's RTN frame (model.md sec. 1, eq. 104).
  out.set_attribute("/trajectory/alpha_rad", "frame",
                    std::string("deputy RTN: in-plane angle from along-track (t) towards radial (r), "
                                "alpha = atan2(u_r, u_t)"));
  out.set_attribute("/trajectory/beta_rad", "frame",
                    std::string("deputy RTN: out-of-plane angle towards normal (n), beta = asin(u_n)"));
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

// The /truth/ group: the flown manoeuvre's sampled states and its summary.
void write_truth(hdf5_writer& out, const truth_report& t) {
  write_part(out, "/truth", truth_fields(), t);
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

// The result's fields that /summary holds (result_fields(): the JSON report's, by name;
// the rest are elsewhere in the file, stored_outside_summary).
void write_summary(hdf5_writer& out, const case_config& config, const solve_result& result) {
  for (const result_field& field : result_fields()) {
    if (!field.in_file_summary(config)) continue;
    if (field.value)
      write_field(out, std::string("/summary/") + field.name, field.units, field.value(config, result));
    else if (std::string(field.name) == "phase_iterations")
      write_part(out, "/summary/phase_iterations", phase_fields(), result.phases);
    else
      throw std::logic_error(std::string("write_summary: no dataset for the group '") + field.name + "'");
  }
  write_part(out, "/summary/checks", check_fields(), result.checks);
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

  write_summary(out, config, result);
  if (result.truth) write_truth(out, *result.truth);
  if (result.operations) write_part(out, "/summary/operations", operations_fields(), *result.operations);
  if (result.safety) {
    write_part(out, "/summary/safety", safety_fields(), *result.safety);
    // (a flag dataset only where there is a verdict: no requirement, no flag)
    if (result.safety->passively_safe)
      write_flag(out, "/summary/safety/passively_safe", *result.safety->passively_safe);
  }
  write_part(out, "/eclipse", eclipse_fields(), planned_eclipse(config, result));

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
