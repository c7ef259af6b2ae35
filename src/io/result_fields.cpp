#include "io/result_fields.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "core/constants.hpp"
#include "core/enum_names.hpp"
#include "ocp/shooting_detail.hpp"
#include "roeopt_version.hpp"

namespace roeopt {

namespace {

std::vector<double> to_vector(const vec6& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

double answer_figure(const solve_result& result, double value) {
  return result.status == solve_status::converged ? value : NAN;
}

const std::vector<result_field>& result_fields() {
  using cc = const case_config&;
  using sr = const solve_result&;
  static const std::vector<result_field> fields = {
      {"status", "", true, [](cc, sr r) -> result_value { return std::string(to_string(r.status)); }},
      {"message", "", true, [](cc, sr r) -> result_value { return r.message; }},
      {"delta_v_mps", "m/s", true, [](cc, sr r) -> result_value { return answer_figure(r, r.delta_v_mps); }},
      {"propellant_kg", "kg", true, [](cc, sr r) -> result_value { return answer_figure(r, r.propellant_kg); }},
      {"final_mass_kg", "kg", true, [](cc, sr r) -> result_value { return answer_figure(r, r.final_mass_kg); }},
      {"burn_time_s", "s", true, [](cc, sr r) -> result_value { return answer_figure(r, r.burn_time_s); }},
      {"burn_arcs", "1", true, [](cc, sr r) -> result_value { return r.burn_arcs; }},
      // (the solution file keeps the switches at its root, /switch_times_s)
      {"switch_times_s", "s", false, [](cc, sr r) -> result_value { return r.switch_times_s; }},
      // The thrust arcs (solve/solver.hpp, burn_intervals_s): what an operator flies.
      {"burns_s", "s", true,
       [](cc c, sr r) -> result_value {
         return burn_intervals_s(r, c.problem.duration_s, as_planned(c.problem, r).availability.get());
       }},
      {"terminal_error_m", "m", true, [](cc, sr r) -> result_value { return r.terminal_error_m; }},
      // Costates in the normalisation of model.md sec. 4 (lambda_m(tf) = 1, objective
      // m(tf) in kg); zeros out of plane for a planar problem.
      {"lambda0", "kg/m", true,
       [](cc c, sr r) -> result_value {
         vec6 lambda0 = r.lambda0;
         if (c.problem.planar()) lambda0.tail<2>().setZero();
         return to_vector(lambda0);
       }},
      {"lambda_m0", "1", true, [](cc, sr r) -> result_value { return r.lambda_m0; }},
      {"min_thrust_N", "N", true, [](cc, sr r) -> result_value { return r.min_thrust_N; }},
      {"min_thrust_bracket_N", "N", true,
       [](cc, sr r) -> result_value {
         return std::vector<double>{r.min_thrust_bracket_N[0], r.min_thrust_bracket_N[1]};
       }},
      {"dual_bound_mps", "m/s", true, [](cc, sr r) -> result_value { return answer_figure(r, r.dual_bound_mps); }},
      {"dual_bound_error_mps", "m/s", true,
       [](cc, sr r) -> result_value { return answer_figure(r, r.dual_bound_error_mps); }},
      {"optimality_gap", "1", true, [](cc, sr r) -> result_value { return answer_figure(r, r.optimality_gap); }},
      {"iterations", "1", true, [](cc, sr r) -> result_value { return r.iterations; }},
      {"solve_time_s", "s", true, [](cc, sr r) -> result_value { return r.solve_time_s; }},
      // (the solution file keeps the problem in /problem)
      // (derived from the power where that is given: T = 2 eta_e P / c, thesis eq. 86)
      {"thrust_N", "N", false, [](cc c, sr) -> result_value { return c.problem.thrust_N; }, false, true},
      {"power_W", "W", true, [](cc c, sr) -> result_value { return c.problem.power->power_W; }, true},
      {"efficiency", "1", true, [](cc c, sr) -> result_value { return c.problem.power->efficiency; }, true},
      {"specific_mass_kg_per_W", "kg/W", true,
       [](cc c, sr) -> result_value { return c.problem.power->specific_mass_kg_per_W; }, true},
      {"generator_mass_kg", "kg", true, [](cc, sr r) -> result_value { return r.generator_mass_kg; }, true},
      {"payload_kg", "kg", true, [](cc, sr r) -> result_value { return r.payload_kg; }, true},
      {"power_limited_bound_kg", "kg", true, [](cc, sr r) -> result_value { return r.power_limited_bound_kg; }, true},
      {"min_energy_m2_s3", "m^2/s^3", true, [](cc, sr r) -> result_value { return r.min_energy_m2_s3; }, true},
      {"mass_kg", "kg", false, [](cc c, sr) -> result_value { return c.problem.mass_kg; }},
      {"duration_s", "s", false, [](cc c, sr) -> result_value { return c.problem.duration_s; }},
      {"dimension", "1", false, [](cc c, sr) -> result_value { return c.problem.dimension; }},
      {"thrust_on_at_start", "", true, [](cc, sr r) -> result_value { return r.thrust_on_at_start; }},
      {"singular_arc", "", true, [](cc, sr r) -> result_value { return r.singular_arc; }},
      {"terminal_error_vector_m", "m", true,
       [](cc, sr r) -> result_value { return to_vector(r.terminal_error_vector_m); }},
      {"warm_started", "", true, [](cc, sr r) -> result_value { return r.warm_started; }},
      {"path", "", true, [](cc, sr r) -> result_value { return std::string(to_string(r.path)); }},
      {"phase_iterations", "", true, nullptr},  // /summary/phase_iterations: phase_fields()
      {"termination", "", true, [](cc, sr r) -> result_value { return std::string(to_string(r.termination)); }},
      {"reach_direction", "1", true, [](cc, sr r) -> result_value { return to_vector(r.reach_minimiser); }},
      {"checks", "", false, nullptr},  // /summary/checks: check_fields()
      {"model", "", true, [](cc c, sr) -> result_value { return std::string(to_string(c.problem.model)); }},
      // The Earth's shadow along the chief's orbit (README, "Eclipses"): {model, intervals_s,
      // shadow_fraction}, the solution file's /eclipse group.
      {"eclipse", "", false, nullptr},
      // The same transfer with the eclipse off: the price of the dark (null when off).
      {"delta_v_without_eclipse_mps", "m/s", true, [](cc, sr r) -> result_value { return r.delta_v_unrestricted_mps; }},
      {"warnings", "", true, [](cc, sr r) -> result_value { return r.warnings; }},
      // The switch search's resolution (ocp/shooting_detail.hpp): no burn or coast arc
      // longer than this is missed by it, whatever the problem.
      {"min_detectable_burn_s", "s", true,
       [](cc c, sr) -> result_value {
         return shooting_detail::switch_search_resolution_rad / c.problem.chief.mean_motion_rad_s;
       }},
      {"truth", "", false, nullptr},   // the solution file's /truth group
      {"safety", "", false, nullptr},  // /summary/safety: safety_fields()
      // Operations constraints (solve/burn_constraints.hpp): NaN (null) without them.
      {"delta_v_unconstrained_mps", "m/s", true,
       [](cc, sr r) -> result_value { return r.operations ? r.operations->delta_v_unconstrained_mps : NAN; }},
      {"penalty_mps", "m/s", true,
       [](cc, sr r) -> result_value { return r.operations ? r.operations->penalty_mps : NAN; }},
      {"operations", "", false, nullptr},  // /summary/operations: operations_fields() and `active`
      {"config_file", "", false, [](cc c, sr) -> result_value { return c.source_name; }},
      {"roeopt_version", "", false,
       [](cc, sr) -> result_value { return std::string(version_string) + " (" + git_commit + ")"; }},
  };
  return fields;
}

const char* stored_outside_summary(const std::string& name) {
  static const std::vector<std::pair<std::string, const char*>> elsewhere = {
      {"switch_times_s", "/switch_times_s"},
      {"thrust_N", "/problem"},
      {"mass_kg", "/problem"},
      {"duration_s", "/problem"},
      {"dimension", "/problem"},
      {"checks", "/summary/checks"},
      {"truth", "/truth"},
      {"eclipse", "/eclipse"},
      {"safety", "/summary/safety"},
      {"operations", "/summary/operations"},
      {"config_file", "/ config_source"},
      {"roeopt_version", "/ roeopt_version"},
  };
  for (const auto& [field, where] : elsewhere)
    if (field == name) return where;
  return nullptr;
}

const std::vector<part_field<phase_iterations>>& phase_fields() {
  using pi = const phase_iterations&;
  static const std::vector<part_field<phase_iterations>> fields = {
      {"warm", "1", true, [](pi p) -> result_value { return p.warm; }},
      {"structure", "1", true, [](pi p) -> result_value { return p.structure; }},
      {"cold", "1", true, [](pi p) -> result_value { return p.cold; }},
      {"monotone", "1", true, [](pi p) -> result_value { return p.monotone; }},
      {"levenberg_marquardt", "1", true, [](pi p) -> result_value { return p.levenberg_marquardt; }},
      {"smoothing", "1", true, [](pi p) -> result_value { return p.smoothing; }},
      {"thrust_ramp", "1", true, [](pi p) -> result_value { return p.thrust_ramp; }},
      {"impulsive_seed", "1", true, [](pi p) -> result_value { return p.impulsive_seed; }},
      {"singular_arc", "1", true, [](pi p) -> result_value { return p.singular_arc; }},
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

// The truth check: the real miss of the reported plan against the original target.
const std::vector<part_field<truth_report>>& truth_fields() {
  using tr = const truth_report&;
  static const std::vector<part_field<truth_report>> fields = {
      {"model", "", true, [](tr t) -> result_value { return std::string(to_string(t.model)); }},
      // Flown and every miss component within tolerance_m (truth_report::ok).
      {"ok", "", true, [](tr t) -> result_value { return t.ok(); }},
      {"tolerance_m", "m", true, [](tr t) -> result_value { return t.tolerance_m; }},
      {"message", "", true, [](tr t) -> result_value { return t.message; }},
      {"terminal_error_m", "m", true, [](tr t) -> result_value { return t.terminal_error_m; }},
      {"terminal_error_vector_m", "m", true, [](tr t) -> result_value { return to_vector(t.terminal_error_vector_m); }},
      {"final_mass_kg", "kg", true, [](tr t) -> result_value { return t.final_mass_kg; }},
      {"delta_v_mps", "m/s", true, [](tr t) -> result_value { return t.delta_v_mps; }},
      {"refine_iterations", "1", true, [](tr t) -> result_value { return t.refine_iterations; }},
      {"delta_v_change_mps", "m/s", true, [](tr t) -> result_value { return t.delta_v_change_mps; }},
      {"target_shift_m", "m", true, [](tr t) -> result_value { return to_vector(t.target_shift_m); }},
      {"refine_termination", "", true, [](tr t) -> result_value { return std::string(to_string(t.refine_end)); }},
      {"refine_history_m", "m", true, [](tr t) -> result_value { return t.refine_history_m; }},
      {"diverged", "", true, [](tr t) -> result_value { return t.diverged; }},
      {"requested_target_dual_bound_mps", "m/s", true,
       [](tr t) -> result_value { return t.requested_target_dual_bound_mps; }},
      {"elapsed_s", "s", false, [](tr t) -> result_value { return t.elapsed_s; }},
      {"thrust_in_own_shadow_s", "s", true, [](tr t) -> result_value { return t.thrust_in_own_shadow_s; }},
  };
  return fields;
}

const std::vector<part_field<eclipse_timeline>>& eclipse_fields() {
  using et = const eclipse_timeline&;
  static const std::vector<part_field<eclipse_timeline>> fields = {
      {"model", "", true, [](et e) -> result_value { return std::string(to_string(e.model)); }},
      // Whose path the plan's shadow is taken along (eclipse.shadow_of), and how many
      // re-plans the deputy's took before its edges settled (0 for the chief's).
      {"shadow_of", "", true, [](et e) -> result_value { return std::string(to_string(e.shadow_of)); }},
      {"shadow_rounds", "1", true, [](et e) -> result_value { return e.shadow_rounds; }},
      // Each passage through the shadow (nu < 1), penumbra included [s from the epoch].
      {"intervals_s", "s", true, [](et e) -> result_value { return e.intervals_s; }},
      // The umbra's part of each (nu = 0): no thrust at all.
      {"umbra_s", "s", true, [](et e) -> result_value { return e.umbra_s; }},
      // 1 - (1/tf) integral of nu: the fraction of the thrust the dark takes.
      {"shadow_fraction", "1", true, [](et e) -> result_value { return e.shadow_fraction; }},
  };
  return fields;
}

// The operations report's figures (the JSON adds `active`, a list of objects).
const std::vector<part_field<operations_report>>& operations_fields() {
  using op = const operations_report&;
  static const std::vector<part_field<operations_report>> fields = {
      {"unconstrained_flyable", "", true, [](op o) -> result_value { return o.unconstrained_flyable; }},
      {"solved", "", true, [](op o) -> result_value { return o.solved; }},
      {"delta_v_unconstrained_mps", "m/s", true, [](op o) -> result_value { return o.delta_v_unconstrained_mps; }},
      {"penalty_mps", "m/s", true, [](op o) -> result_value { return o.penalty_mps; }},
      {"decisions", "", true, [](op o) -> result_value { return o.decisions; }},
      {"candidates", "1", true, [](op o) -> result_value { return o.candidates; }},
      {"max_free_switching", "1", true, [](op o) -> result_value { return o.max_free_switching; }},
      {"max_limit_violation_s", "s", true, [](op o) -> result_value { return o.max_limit_violation_s; }},
      {"max_window_on_s", "s", true, [](op o) -> result_value { return o.max_window_on_s; }},
      {"duty_reach_bound_mps", "m/s", true, [](op o) -> result_value { return o.duty_reach_bound_mps; }},
      {"duty_target_mps", "m/s", true, [](op o) -> result_value { return o.duty_target_mps; }},
      {"message", "", true, [](op o) -> result_value { return o.message; }},
      // How the burns are steered, and a fixed-steered plan's burn length, angles (one per
      // burn, in burn order; empty lists for the primer) and checks.
      {"steering", "", true, [](op o) -> result_value { return o.steering; }},
      {"fixed_burn_s", "s", true, [](op o) -> result_value { return o.fixed_burn_s; }},
      {"fixed_alpha_deg", "deg", true,
       [](op o) -> result_value {
         std::vector<double> deg;
         for (double a : o.fixed_alpha_rad) deg.push_back(a / constants::deg);
         return deg;
       }},
      {"fixed_beta_deg", "deg", true,
       [](op o) -> result_value {
         std::vector<double> deg;
         for (double b : o.fixed_beta_rad) deg.push_back(b / constants::deg);
         return deg;
       }},
      {"fixed_steering_checks", "", true, [](op o) -> result_value { return o.fixed_steering_checks; }},
  };
  return fields;
}

const std::vector<part_field<active_constraint>>& active_constraint_fields() {
  using ac = const active_constraint&;
  static const std::vector<part_field<active_constraint>> fields = {
      {"kind", "", true, [](ac a) -> result_value { return a.kind; }},
      {"arc", "1", true, [](ac a) -> result_value { return a.arc; }},
      {"start_s", "s", true, [](ac a) -> result_value { return a.start_s; }},
      {"end_s", "s", true, [](ac a) -> result_value { return a.end_s; }},
      {"limit_s", "s", true, [](ac a) -> result_value { return a.limit_s; }},
      {"multiplier_kg_per_s", "kg/s", true, [](ac a) -> result_value { return a.multiplier_kg_per_s; }},
      {"sign_ok", "", true, [](ac a) -> result_value { return a.sign_ok; }},
  };
  return fields;
}

// The passive-safety figures (solve/passive_safety.hpp); passively_safe is null without
// a safety.min_rn_distance_m requirement.
const std::vector<part_field<safety_report>>& safety_fields() {
  using sf = const safety_report&;
  static const std::vector<part_field<safety_report>> fields = {
      {"ei_angle_deg", "deg", true, [](sf s) -> result_value { return s.ei_angle_deg; }},
      {"min_rn_distance_m", "m", true, [](sf s) -> result_value { return s.min_rn_distance_m; }},
      {"path_min_rn_distance_m", "m", true, [](sf s) -> result_value { return s.path_min_rn_distance_m; }},
      {"path_min_time_s", "s", true, [](sf s) -> result_value { return s.path_min_time_s; }},
      {"path_time_resolution_s", "s", true, [](sf s) -> result_value { return s.path_time_resolution_s; }},
      {"required_min_rn_distance_m", "m", true, [](sf s) -> result_value { return s.required_min_rn_distance_m; }},
      {"passively_safe", "", false,
       [](sf s) -> result_value { return s.passively_safe ? result_value(*s.passively_safe) : result_value(NAN); }},
  };
  return fields;
}

}  // namespace roeopt
