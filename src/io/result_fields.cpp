#include "io/result_fields.hpp"

#include <stdexcept>

#include "core/enum_names.hpp"
#include "ocp/shooting_detail.hpp"
#include "roeopt_version.hpp"

namespace roeopt {

namespace {

std::vector<double> to_vector(const vec6& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

const std::vector<result_field>& result_fields() {
  using cc = const case_config&;
  using sr = const solve_result&;
  static const std::vector<result_field> fields = {
      {"status", "", true, [](cc, sr r) -> result_value { return std::string(to_string(r.status)); }},
      {"message", "", true, [](cc, sr r) -> result_value { return r.message; }},
      {"delta_v_mps", "m/s", true, [](cc, sr r) -> result_value { return r.delta_v_mps; }},
      {"propellant_kg", "kg", true, [](cc, sr r) -> result_value { return r.propellant_kg; }},
      {"final_mass_kg", "kg", true, [](cc, sr r) -> result_value { return r.final_mass_kg; }},
      {"burn_time_s", "s", true, [](cc, sr r) -> result_value { return r.burn_time_s; }},
      {"burn_arcs", "1", true, [](cc, sr r) -> result_value { return r.burn_arcs; }},
      // (the solution file keeps the switches at its root, /switch_times_s)
      {"switch_times_s", "s", false, [](cc, sr r) -> result_value { return r.switch_times_s; }},
      {"terminal_error_m", "m", true, [](cc, sr r) -> result_value { return r.terminal_error_m; }},
      // Costates in the normalisation of model.md sec. 4 (lambda_m(tf) = 1, objective
      // m(tf) in kg); issue 2: zeros out of plane for a planar problem.
      {"lambda0", "kg/m", true,
       [](cc c, sr r) -> result_value {
         vec6 lambda0 = r.lambda0;
         if (c.problem.planar()) lambda0.tail<2>().setZero();
         return to_vector(lambda0);
       }},
      {"lambda_m0", "1", true, [](cc, sr r) -> result_value { return r.lambda_m0; }},
      {"min_thrust_N", "N", true, [](cc, sr r) -> result_value { return r.min_thrust_N; }},
      {"min_thrust_bracket_N", "N", false,
       [](cc, sr r) -> result_value {
         return std::vector<double>{r.min_thrust_bracket_N[0], r.min_thrust_bracket_N[1]};
       }},
      {"dual_bound_mps", "m/s", true, [](cc, sr r) -> result_value { return r.dual_bound_mps; }},
      {"dual_bound_error_mps", "m/s", true, [](cc, sr r) -> result_value { return r.dual_bound_error_mps; }},
      {"optimality_gap", "1", true, [](cc, sr r) -> result_value { return r.optimality_gap; }},
      {"iterations", "1", true, [](cc, sr r) -> result_value { return r.iterations; }},
      {"solve_time_s", "s", true, [](cc, sr r) -> result_value { return r.solve_time_s; }},
      // (the solution file keeps the problem in /problem)
      {"thrust_N", "N", false, [](cc c, sr) -> result_value { return c.problem.thrust_N; }},
      {"mass_kg", "kg", false, [](cc c, sr) -> result_value { return c.problem.mass_kg; }},
      {"duration_s", "s", false, [](cc c, sr) -> result_value { return c.problem.duration_s; }},
      {"dimension", "1", false, [](cc c, sr) -> result_value { return c.problem.dimension; }},
      {"thrust_on_at_start", "", true, [](cc, sr r) -> result_value { return r.thrust_on_at_start; }},
      {"singular_arc", "", true, [](cc, sr r) -> result_value { return r.singular_arc; }},
      {"terminal_error_vector_m", "m", true,
       [](cc, sr r) -> result_value { return to_vector(r.terminal_error_vector_m); }},
      {"warm_started", "", true, [](cc, sr r) -> result_value { return r.warm_started; }},
      {"path", "", false, [](cc, sr r) -> result_value { return std::string(to_string(r.path)); }},
      {"phase_iterations", "", false, nullptr},
      {"termination", "", false, [](cc, sr r) -> result_value { return std::string(to_string(r.termination)); }},
      {"reach_direction", "1", true, [](cc, sr r) -> result_value { return to_vector(r.reach_minimiser); }},
      {"checks", "", false, nullptr},  // /summary/checks: check_fields()
      {"model", "", true, [](cc c, sr) -> result_value { return std::string(to_string(c.problem.model)); }},
      {"warnings", "", true, [](cc, sr r) -> result_value { return r.warnings; }},
      // The switch search's resolution (ocp/shooting_detail.hpp): no burn or coast arc
      // longer than this is missed by it, whatever the problem.
      {"min_detectable_burn_s", "s", true,
       [](cc c, sr) -> result_value {
         return shooting_detail::switch_search_resolution_rad / c.problem.chief.mean_motion_rad_s;
       }},
      {"truth", "", false, nullptr},  // the solution file's /truth group
      {"config_file", "", false, [](cc c, sr) -> result_value { return c.source_name; }},
      {"roeopt_version", "", false,
       [](cc, sr) -> result_value { return std::string(version_string) + " (" + git_commit + ")"; }},
  };
  return fields;
}

const char* result_units(const std::string& name) {
  for (const result_field& field : result_fields())
    if (name == field.name) return field.units;
  throw std::logic_error("result_units: no result field '" + name + "'");
}

const std::vector<part_field<verification_report>>& check_fields() {
  using vr = const verification_report&;
  static const std::vector<part_field<verification_report>> fields = {
      {"terminal_error_m", "m", true, [](vr c) -> result_value { return c.terminal_error_m; }},
      {"mass_costate_error", "1", true, [](vr c) -> result_value { return c.mass_costate_error; }},
      {"min_switching_on_burn", "1", true, [](vr c) -> result_value { return c.min_switching_on_burn; }},
      {"max_switching_on_coast", "1", true, [](vr c) -> result_value { return c.max_switching_on_coast; }},
      {"switching_scale", "s/m", true, [](vr c) -> result_value { return c.switching_scale; }},
      {"max_primer_angle_rad", "rad", true, [](vr c) -> result_value { return c.max_primer_angle_rad; }},
      {"max_switch_residual_s", "s", true, [](vr c) -> result_value { return c.max_switch_residual_s; }},
      {"switch_residual_limit_s", "s", true, [](vr c) -> result_value { return c.switch_residual_limit_s; }},
      {"independent_terminal_error_m", "m", true, [](vr c) -> result_value { return c.independent_terminal_error_m; }},
      {"independent_terminal_allowance_m", "m", true,
       [](vr c) -> result_value { return c.independent_terminal_allowance_m; }},
      {"independent_mass_costate_error", "1", true,
       [](vr c) -> result_value { return c.independent_mass_costate_error; }},
      {"independent_switch_count", "1", true, [](vr c) -> result_value { return c.independent_switch_count; }},
      {"independent_switch_shift_s", "s", true, [](vr c) -> result_value { return c.independent_switch_shift_s; }},
      {"independent_primer_angle_rad", "rad", true,
       [](vr c) -> result_value { return c.independent_primer_angle_rad; }},
      {"terminal_ok", "1", true, [](vr c) -> result_value { return c.terminal_ok; }},
      {"mass_costate_ok", "1", true, [](vr c) -> result_value { return c.mass_costate_ok; }},
      {"switching_ok", "1", true, [](vr c) -> result_value { return c.switching_ok; }},
      {"primer_ok", "1", true, [](vr c) -> result_value { return c.primer_ok; }},
      {"gap_ok", "1", true, [](vr c) -> result_value { return c.gap_ok; }},
      {"all_ok", "1", true, [](vr c) -> result_value { return c.all_ok(); }},
  };
  return fields;
}

// The issue 9 truth check: the real miss of the reported plan against the original target.
const std::vector<part_field<truth_report>>& truth_fields() {
  using tr = const truth_report&;
  static const std::vector<part_field<truth_report>> fields = {
      {"model", "", true, [](tr t) -> result_value { return std::string(to_string(t.model)); }},
      {"ok", "", true, [](tr t) -> result_value { return t.ok; }},
      {"message", "", true, [](tr t) -> result_value { return t.message; }},
      {"terminal_error_m", "m", true, [](tr t) -> result_value { return t.terminal_error_m; }},
      {"terminal_error_vector_m", "m", true, [](tr t) -> result_value { return to_vector(t.terminal_error_vector_m); }},
      {"final_mass_kg", "kg", true, [](tr t) -> result_value { return t.final_mass_kg; }},
      {"delta_v_mps", "m/s", true, [](tr t) -> result_value { return t.delta_v_mps; }},
      {"refine_iterations", "1", true, [](tr t) -> result_value { return t.refine_iterations; }},
      {"delta_v_change_mps", "m/s", true, [](tr t) -> result_value { return t.delta_v_change_mps; }},
      {"target_shift_m", "m", true, [](tr t) -> result_value { return to_vector(t.target_shift_m); }},
      {"requested_target_dual_bound_mps", "m/s", true,
       [](tr t) -> result_value { return t.requested_target_dual_bound_mps; }},
      {"elapsed_s", "s", false, [](tr t) -> result_value { return t.elapsed_s; }},
  };
  return fields;
}

}  // namespace roeopt
