#include "io/json_report.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "core/constants.hpp"
#include "io/json_writer.hpp"
#include "io/result_fields.hpp"
#include "io/yaml_reader.hpp"
#include "roeopt_version.hpp"

namespace roeopt {

namespace {

std::string yes_no(bool ok) { return ok ? "ok" : "FAILED"; }

// A number of the human report to `digits` significant digits, "—" where it has no value
// (NaN: the JSON's null, the table's NaN).
std::string figure(double value, int digits = 6) {
  if (std::isnan(value)) return "\u2014";
  std::ostringstream out;
  out << std::setprecision(digits) << value;
  return out.str();
}

// One field of result_fields() (or a part's) into `out`.
void add_field(json_object& out, const std::string& name, const result_value& field) {
  std::visit(
      [&](const auto& value) {
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, double>)
          out.number(name, value);
        else if constexpr (std::is_same_v<T, int>)
          out.integer(name, value);
        else if constexpr (std::is_same_v<T, bool>)
          out.boolean(name, value);
        else if constexpr (std::is_same_v<T, std::string>)
          out.string(name, value);
        else if constexpr (std::is_same_v<T, std::vector<double>>)
          out.raw(name, json_array(value.data(), value.size()));
        else if constexpr (std::is_same_v<T, interval_list>) {
          std::vector<std::string> pairs;
          for (const auto& interval : value) pairs.push_back(json_array(interval.data(), interval.size()));
          out.raw(name, json_list(pairs));
        } else
          out.raw(name, json_strings(value));
      },
      field);
}

template <class Part>
std::string part_json(const std::vector<part_field<Part>>& fields, const Part& part) {
  json_object out;
  for (const auto& field : fields) add_field(out, field.name, field.value(part));
  return out.str();
}

}  // namespace

std::string eclipse_json(const eclipse_timeline& eclipse) { return part_json(eclipse_fields(), eclipse); }

std::string to_json(const case_config& config, const solve_result& result) {
  json_object out;
  for (const result_field& field : result_fields()) {
    const std::string name = field.name;
    if (!field.shown(config)) continue;
    if (!field.value) {  // a group of its own
      if (name == "phase_iterations")
        out.raw(name, part_json(phase_fields(), result.phases));
      else if (name == "checks")
        out.raw(name, part_json(check_fields(), result.checks));
      else if (name == "operations") {
        if (!result.operations) {
          out.raw(name, "null");
          continue;
        }
        json_object ops;
        for (const auto& f : operations_fields()) add_field(ops, f.name, f.value(*result.operations));
        std::ostringstream active;
        active << '[';
        for (std::size_t i = 0; i < result.operations->active.size(); ++i)
          active << (i ? "," : "") << part_json(active_constraint_fields(), result.operations->active[i]);
        active << ']';
        ops.raw("active", active.str());
        out.raw(name, ops.str());
      } else if (name == "safety")
        out.raw(name, result.safety ? part_json(safety_fields(), *result.safety) : std::string("null"));
      else if (name == "truth")
        out.raw(name, result.truth ? part_json(truth_fields(), *result.truth) : std::string("null"));
      else if (name == "eclipse")
        out.raw(name, eclipse_json(planned_eclipse(config, result)));
      else
        throw std::logic_error("to_json: no rendering of the group '" + name + "'");
      continue;
    }
    add_field(out, name, field.value(config, result));
  }
  return out.str();
}

std::string to_human_report(const case_config& config, const solve_result& r) {
  const transfer_problem& p = config.problem;
  std::ostringstream out;
  out << std::setprecision(6);
  out << config.source_name << ": " << to_string(r.status);
  if (!r.message.empty()) out << " (" << r.message << ")";
  out << "\n";
  out << "  thrust           " << p.thrust_N << " N (" << p.initial_accel_mps2() << " m/s^2 at " << p.mass_kg
      << " kg), minimum feasible " << figure(r.min_thrust_N) << " N";
  if (std::isfinite(r.min_thrust_bracket_N[0]) && std::isfinite(r.min_thrust_bracket_N[1]))
    out << " (in [" << std::setprecision(12) << r.min_thrust_bracket_N[0] << ", " << r.min_thrust_bracket_N[1] << "])"
        << std::setprecision(6);
  out << "\n";
  if (p.power) {
    const power_supply& power = *p.power;
    out << "  power            " << power.power_W << " W at efficiency " << power.efficiency << " (thrust 2 eta P / c)"
        << ", generator " << r.generator_mass_kg << " kg (" << power.specific_mass_kg_per_W << " kg/W)\n";
    out << "  power bound      propellant >= " << r.power_limited_bound_kg << " kg at any Isp (J* "
        << r.min_energy_m2_s3 << " m^2/s^3)";
    if (std::isfinite(r.payload_kg))
      out << "   payload " << std::setprecision(9) << r.payload_kg << std::setprecision(6) << " kg";
    out << "\n";
  }
  if (r.status != solve_status::infeasible) {
    // The answer's figures exist for a converged status only (answer_figure).
    out << "  delta-v          " << figure(answer_figure(r, r.delta_v_mps), 7) << " m/s   dual bound "
        << figure(answer_figure(r, r.dual_bound_mps)) << " m/s   gap " << figure(answer_figure(r, r.optimality_gap))
        << "\n";
    out << "  propellant       " << figure(answer_figure(r, r.propellant_kg)) << " kg   final mass "
        << figure(answer_figure(r, r.final_mass_kg), 9) << " kg\n";
    out << "  burn             " << r.burn_arcs << (r.burn_arcs == 1 ? " arc, " : " arcs, ")
        << figure(answer_figure(r, r.burn_time_s)) << " s of " << p.duration_s << " s; thrust "
        << (r.thrust_on_at_start ? "on" : "off") << " at start\n";
    if (r.singular_arc)
      out << "  singular arc     |primer| is constant and S = 0 throughout: every schedule along the primer\n"
          << "                   that reaches the target is optimal; this is one of them\n";
    out << "  switch times     ";
    if (r.switch_times_s.empty()) out << "none";
    for (std::size_t i = 0; i < r.switch_times_s.size(); ++i)
      out << (i ? ", " : "") << std::fixed << std::setprecision(3) << r.switch_times_s[i];
    out << std::defaultfloat << std::setprecision(6) << (r.switch_times_s.empty() ? "\n" : " s\n");
    out << "  terminal error   " << figure(r.terminal_error_m) << " m (max over ROE components)\n";
    const verification_report& c = r.checks;
    if (r.operations && r.operations->steering == "fixed_per_burn") {
      // Fixed steering (solve/fixed_steering.hpp): no costates, so no primer law to check.
      out << "  checks           terminal " << yes_no(c.terminal_ok) << ", limits and fixed directions "
          << yes_no(c.switching_ok) << ", gap " << yes_no(c.gap_ok)
          << "; lambda_m(tf), switching function and primer: not applicable (fixed steering)\n";
      out << "  steering         fixed per burn (alpha, beta) =";
      for (std::size_t j = 0; j < r.operations->fixed_alpha_rad.size(); ++j)
        out << (j ? "," : "") << " (" << figure(r.operations->fixed_alpha_rad[j] / constants::deg) << ", "
            << figure(r.operations->fixed_beta_rad[j] / constants::deg) << ") deg";
      out << "\n";
    } else {
      out << "  checks           terminal " << yes_no(c.terminal_ok) << ", lambda_m(tf) " << yes_no(c.mass_costate_ok)
          << " (" << figure(c.mass_costate_error) << "), switching " << yes_no(c.switching_ok) << ", primer "
          << yes_no(c.primer_ok) << " (" << figure(c.max_primer_angle_rad) << " rad), gap " << yes_no(c.gap_ok) << "\n";
    }
    out << "  costates         lambda0 = [";
    const int dim = p.dimension;
    for (int i = 0; i < dim; ++i) out << (i ? ", " : "") << figure(r.lambda0[i]);
    out << "], lambda_m0 = " << figure(r.lambda_m0, 12) << "\n";
  }
  out << "  iterations       " << r.iterations << " in " << r.solve_time_s << " s ("
      << (r.warm_started ? "warm start" : "cold start") << "), planner model " << to_string(p.model) << "\n";
  out << "  path             " << to_string(r.path) << ", termination " << to_string(r.termination) << "\n";
  if (r.truth) {
    const truth_report& t = *r.truth;
    out << "  truth (" << to_string(t.model) << ")   ";
    if (!t.flown) {
      out << "not flown or failed: " << t.message << "\n";
    } else {
      out << "miss " << figure(t.terminal_error_m) << " m against the target (" << (t.ok() ? "within" : "ABOVE")
          << " truth.tolerance_m = " << t.tolerance_m << " m), delta-v " << std::setprecision(7) << t.delta_v_mps
          << std::setprecision(6) << " m/s\n";
      if (t.refine_iterations > 0 || config.truth.refine)
        out << "  refinement       " << t.refine_iterations << (t.refine_iterations == 1 ? " round" : " rounds")
            << ", delta-v change " << t.delta_v_change_mps << " m/s, target shift "
            << t.target_shift_m.head(p.dimension).lpNorm<Eigen::Infinity>() << " m (max)\n";
    }
  }
  for (const auto& w : r.warnings) out << "  warning          " << w << "\n";
  return out.str();
}

// The guess file is read as the configs are (io/yaml_reader.hpp; JSON is YAML): the
// same size and nesting bounds before yaml-cpp sees it, and the same wording. Only the
// three keys below are read; the rest of the `solve --json` object is not checked.
costate_guess read_guess_json(const std::string& path) {
  const YAML::Node root = load_yaml(read_yaml_file(path), path);
  const yaml_reader reader(path, "the guess file");
  if (!root.IsMap()) reader.fail_at_line("", 1, "expected the JSON object of `roeopt solve --json`");
  const YAML::Node lambda = root["lambda0"];
  if (!lambda.IsDefined()) reader.fail_at_line("lambda0", 1, "missing (is this a `roeopt solve --json` output?)");
  if (!lambda.IsSequence() || (lambda.size() != 4 && lambda.size() != 6))
    reader.fail("lambda0", lambda, "must be a list of 4 or 6 numbers");
  costate_guess guess;
  guess.lambda0 = vec6::Zero();
  for (std::size_t i = 0; i < lambda.size(); ++i)
    guess.lambda0[static_cast<Eigen::Index>(i)] =
        reader.number(lambda[i], lambda, "lambda0[" + std::to_string(i) + "]");
  const YAML::Node lambda_m = root["lambda_m0"];
  if (!lambda_m.IsDefined()) reader.fail_at_line("lambda_m0", 1, "missing");
  guess.lambda_m0 = reader.number(lambda_m, lambda_m, "lambda_m0");
  // Optional: speeds up the minimum-thrust computation of the warm-started solve. The
  // JSON writes a minimiser that is not finite as nulls: then there is none to reuse.
  const YAML::Node reach = root["reach_direction"];
  if (!reach.IsDefined()) return guess;
  if (!reach.IsSequence() || reach.size() != 6) reader.fail("reach_direction", reach, "must be a list of 6 numbers");
  vec6 direction;
  bool complete = true;
  for (std::size_t i = 0; i < 6; ++i) {
    const YAML::Node value = reach[i];
    if (value.IsNull()) {
      complete = false;
      continue;
    }
    direction[static_cast<Eigen::Index>(i)] = reader.number(value, reach, "reach_direction[" + std::to_string(i) + "]");
  }
  if (complete) guess.reach_minimiser = direction;
  return guess;
}

}  // namespace roeopt
