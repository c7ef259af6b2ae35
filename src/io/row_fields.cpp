#include "io/row_fields.hpp"

#include <limits>

#include "io/result_fields.hpp"
#include "io/row_codes.hpp"

namespace roeopt {

using namespace row_codes;
using sweep::point_row;

namespace {

template <class Enum, std::size_t Count>
Enum checked_enum(const std::array<Enum, Count>& by_code, std::int64_t code, const char* column) {
  const auto value = enum_of(by_code, code);
  if (!value) throw stored_value_error(std::string("unknown ") + column + " code");
  return *value;
}

// A file can hold an int64 where the format has an int32: refused above Int's range, so
// that a foreign 2^32 + 1 is not read as 1.
template <class Int>
void check_fits(std::int64_t value, const char* column) {
  if (value > std::numeric_limits<Int>::max())
    throw stored_value_error(std::string(column) + " of " + std::to_string(value) + " is beyond its type");
}

template <class Int>
std::optional<Int> checked_count(std::int64_t code, const char* column) {
  if (!is_stored_count(code)) throw stored_value_error(std::string("negative ") + column + " other than -1 (missing)");
  check_fits<Int>(code, column);
  return count_or_missing<Int>(code);
}

// A float64 field that may be missing: NaN in the files.
template <std::optional<double> point_row::*member>
void store_number(const point_row& row, stored_value& value) {
  value.number = stored(row.*member);
}
template <std::optional<double> point_row::*member>
void load_number(point_row& row, const stored_value& value) {
  row.*member = double_or_missing(value.number);
}

// The status, the message and the manoeuvre's figures.
void add_outcome_fields(std::vector<row_field>& f) {
  using k = stored_kind;
  f.push_back({"status",
               k::int8,
               "1",
               "solve status",
               {{"codes", codes_of(point_status_by_code)}},
               [](const point_row& r, stored_value& v) { v.integer = code_of(point_status_by_code, r.status); },
               [](point_row& r, const stored_value& v) {
                 r.status = checked_enum(point_status_by_code, v.integer, "status");
               }});
  f.push_back({"message",
               k::text,
               "1",
               "",
               {},
               [](const point_row& r, stored_value& v) { v.text = r.message; },
               [](point_row& r, const stored_value& v) { r.message = v.text; }});
  f.push_back({"delta_v_mps",
               k::float64,
               result_units("delta_v_mps"),
               "delta-v",
               {},
               store_number<&point_row::delta_v_mps>,
               load_number<&point_row::delta_v_mps>});
  f.push_back({"propellant_kg",
               k::float64,
               result_units("propellant_kg"),
               "propellant mass",
               {},
               store_number<&point_row::propellant_kg>,
               load_number<&point_row::propellant_kg>});
  f.push_back({"final_mass_kg",
               k::float64,
               result_units("final_mass_kg"),
               "final mass",
               {},
               store_number<&point_row::final_mass_kg>,
               load_number<&point_row::final_mass_kg>});
  f.push_back({"burn_time_s",
               k::float64,
               result_units("burn_time_s"),
               "total burn time",
               {},
               store_number<&point_row::burn_time_s>,
               load_number<&point_row::burn_time_s>});
  f.push_back({"thrust_N",
               k::float64,
               result_units("thrust_N"),
               "thrust (given, or 2 efficiency power_W / (g0 isp_s))",
               {},
               store_number<&point_row::thrust_N>,
               load_number<&point_row::thrust_N>,
               nullptr,
               nullptr,
               4});
  f.push_back({"isp_s",
               k::float64,
               "s",
               "specific impulse (deputy.isp_s, or the payload-best one with optimal_isp)",
               {},
               store_number<&point_row::isp_s>,
               load_number<&point_row::isp_s>,
               nullptr,
               nullptr,
               4});
  f.push_back({"payload_kg",
               k::float64,
               result_units("payload_kg"),
               "payload m0 - propellant - specific_mass_kg_per_W power_W (NaN: no deputy.power_W)",
               {},
               store_number<&point_row::payload_kg>,
               load_number<&point_row::payload_kg>,
               nullptr,
               nullptr,
               4});
}

// The burn structure, the terminal error, the reach limit and the gap.
void add_shape_fields(std::vector<row_field>& f) {
  using k = stored_kind;
  const auto missing = row_field::attribute{"missing_value", missing_integer};
  f.push_back(
      {"burn_arcs",
       k::int32,
       result_units("burn_arcs"),
       "number of burn arcs",
       {missing},
       [](const point_row& r, stored_value& v) { v.integer = stored(r.burn_arcs); },
       [](point_row& r, const stored_value& v) { r.burn_arcs = checked_count<std::int32_t>(v.integer, "burn_arcs"); }});
  f.push_back({"thrust_on_at_start",
               k::int8,
               "1",
               "thrust on at t = 0 (1) or off (0)",
               {missing},
               [](const point_row& r, stored_value& v) { v.integer = stored(r.thrust_on_at_start); },
               [](point_row& r, const stored_value& v) {
                 if (!is_stored_flag(v.integer)) throw stored_value_error("thrust_on_at_start other than 1, 0, -1");
                 r.thrust_on_at_start = flag_or_missing(v.integer);
               }});
  f.push_back({"terminal_error_m",
               k::float64,
               result_units("terminal_error_m"),
               "terminal error (max over ROE components)",
               {},
               store_number<&point_row::terminal_error_m>,
               load_number<&point_row::terminal_error_m>});
  f.push_back({"min_thrust_N",
               k::float64,
               result_units("min_thrust_N"),
               "minimum feasible thrust",
               {},
               store_number<&point_row::min_thrust_N>,
               load_number<&point_row::min_thrust_N>});
  f.push_back({"optimality_gap",
               k::float64,
               result_units("optimality_gap"),
               "optimality gap (delta-v - dual bound) / delta-v",
               {},
               store_number<&point_row::optimality_gap>,
               load_number<&point_row::optimality_gap>});
}

// How the answer was reached: iterations, warm start, route.
void add_route_fields(std::vector<row_field>& f) {
  using k = stored_kind;
  f.push_back({"iterations",
               k::int32,
               result_units("iterations"),
               "Newton iterations",
               {},
               [](const point_row& r, stored_value& v) { v.integer = r.iterations; },
               [](point_row& r, const stored_value& v) {
                 if (v.integer < 0) throw stored_value_error("negative iterations");
                 check_fits<std::int32_t>(v.integer, "iterations");
                 r.iterations = static_cast<std::int32_t>(v.integer);
               }});
  f.push_back({"warm_start_from",
               k::int64,
               "1",
               "point id of the warm start (-1: cold start)",
               {{"cold_start", missing_integer}},
               [](const point_row& r, stored_value& v) { v.integer = stored(r.warm_start_from); },
               [](point_row& r, const stored_value& v) {
                 r.warm_start_from = checked_count<std::int64_t>(v.integer, "warm_start_from");
               }});
  f.push_back(
      {"warm_start_kind",
       k::int8,
       "1",
       "start the answer came from: " + codes_of(warm_start_kind_by_code, " ", ", "),
       {{"codes", codes_of(warm_start_kind_by_code)}},
       [](const point_row& r, stored_value& v) { v.integer = code_of(warm_start_kind_by_code, r.warm_start_kind); },
       [](point_row& r, const stored_value& v) {
         r.warm_start_kind = checked_enum(warm_start_kind_by_code, v.integer, "warm_start_kind");
       }});
  f.push_back({"solve_path",
               k::int8,
               "1",
               "route of the solve (codes attribute)",
               {{"codes", codes_of(solve_path_by_code)}},
               [](const point_row& r, stored_value& v) { v.integer = code_of(solve_path_by_code, r.solve_path); },
               [](point_row& r, const stored_value& v) {
                 r.solve_path = checked_enum(solve_path_by_code, v.integer, "solve_path");
               }});
}

// The solve time, the costates, the reach minimiser and the switch times.
void add_costate_fields(std::vector<row_field>& f) {
  using k = stored_kind;
  f.push_back({"solve_time_s",
               k::float64,
               result_units("solve_time_s"),
               "solve time",
               {},
               [](const point_row& r, stored_value& v) { v.number = r.solve_time_s; },
               [](point_row& r, const stored_value& v) { r.solve_time_s = v.number; }});
  f.push_back({"lambda0",
               k::float64x6,
               result_units("lambda0"),
               "initial ROE costates (model.md sec. 4 normalisation)",
               {},
               [](const point_row& r, stored_value& v) { v.six = stored(r.lambda0); },
               [](point_row& r, const stored_value& v) { r.lambda0 = costates_or_missing(v.six); }});
  f.push_back({"lambda_m0",
               k::float64,
               result_units("lambda_m0"),
               "initial mass costate",
               {},
               store_number<&point_row::lambda_m0>,
               load_number<&point_row::lambda_m0>});
  // The contract's name is reach_direction; it holds the reach problem's minimiser.
  f.push_back({"reach_direction",
               k::float64x6,
               result_units("reach_direction"),
               "minimiser of the reach problem behind min_thrust_N (warm-start data)",
               {},
               [](const point_row& r, stored_value& v) { v.six = r.reach_minimiser; },
               [](point_row& r, const stored_value& v) { r.reach_minimiser = v.six; }});
  f.push_back({"switch_times_s",
               k::float64_list,
               result_units("switch_times_s"),
               "switching times (NaN past switch_count)",
               {},
               [](const point_row& r, stored_value& v) { v.list = r.switch_times_s; },
               [](point_row& r, const stored_value& v) { r.switch_times_s = v.list; },
               "switch_count",
               "number of switching times"});
}

// The truth check: missing where the sweep did not fly its answers.
void add_truth_fields(std::vector<row_field>& f) {
  using k = stored_kind;
  const auto missing = row_field::attribute{"missing_value", missing_integer};
  f.push_back({"truth_terminal_error_m",
               k::float64,
               "m",
               "terminal error of the truth flight (NaN: not flown)",
               {},
               store_number<&point_row::truth_terminal_error_m>,
               load_number<&point_row::truth_terminal_error_m>});
  f.push_back({"truth_refine_iterations",
               k::int32,
               "1",
               "target-shifting refinement rounds of the truth check",
               {missing},
               [](const point_row& r, stored_value& v) { v.integer = stored(r.truth_refine_iterations); },
               [](point_row& r, const stored_value& v) {
                 r.truth_refine_iterations = checked_count<std::int32_t>(v.integer, "truth_refine_iterations");
               }});
  f.push_back({"truth_delta_v_change_mps",
               k::float64,
               "m/s",
               "delta-v change from the truth refinement",
               {},
               store_number<&point_row::truth_delta_v_change_mps>,
               load_number<&point_row::truth_delta_v_change_mps>});
  f.push_back({"truth_refine_termination",
               k::int8,
               "1",
               "how the truth refinement ended: " + codes_of(refine_termination_by_code, " ", ", "),
               {{"codes", codes_of(refine_termination_by_code)}},
               [](const point_row& r, stored_value& v) {
                 v.integer = code_of(refine_termination_by_code, r.truth_refine_termination);
               },
               [](point_row& r, const stored_value& v) {
                 r.truth_refine_termination =
                     checked_enum(refine_termination_by_code, v.integer, "truth_refine_termination");
               },
               nullptr,
               nullptr,
               4});
}

// Passive safety (solve/passive_safety.hpp): missing for points that did not converge;
// passively_safe also where the sweep sets no safety.min_rn_distance_m.
void add_safety_fields(std::vector<row_field>& f) {
  using k = stored_kind;
  const auto missing = row_field::attribute{"missing_value", missing_integer};
  f.push_back({"min_rn_distance_m",
               k::float64,
               "m",
               "closed-form minimum radial-normal distance of the relative orbit at tf",
               {},
               store_number<&point_row::min_rn_distance_m>,
               load_number<&point_row::min_rn_distance_m>,
               nullptr,
               nullptr,
               4});
  f.push_back({"ei_angle_deg",
               k::float64,
               "deg",
               "angle between the relative e and i vectors at tf (NaN: one is zero)",
               {},
               store_number<&point_row::ei_angle_deg>,
               load_number<&point_row::ei_angle_deg>,
               nullptr,
               nullptr,
               4});
  f.push_back({"path_min_rn_distance_m",
               k::float64,
               "m",
               "worst minimum radial-normal distance along the transfer",
               {},
               store_number<&point_row::path_min_rn_distance_m>,
               load_number<&point_row::path_min_rn_distance_m>,
               nullptr,
               nullptr,
               4});
  f.push_back({"passively_safe",
               k::int8,
               "1",
               "path_min_rn_distance_m >= safety.min_rn_distance_m (1) or not (0); -1 without a requirement",
               {missing},
               [](const point_row& r, stored_value& v) { v.integer = stored(r.passively_safe); },
               [](point_row& r, const stored_value& v) {
                 if (!is_stored_flag(v.integer)) throw stored_value_error("passively_safe other than 1, 0, -1");
                 r.passively_safe = flag_or_missing(v.integer);
               },
               nullptr,
               nullptr,
               4});
}

// Operations constraints: missing where the base config has no operations: block.
void add_operations_fields(std::vector<row_field>& f) {
  using k = stored_kind;
  f.push_back({"delta_v_unconstrained_mps",
               k::float64,
               "m/s",
               "delta-v of the unconstrained optimum (NaN: no operations constraints)",
               {},
               store_number<&point_row::delta_v_unconstrained_mps>,
               load_number<&point_row::delta_v_unconstrained_mps>,
               nullptr,
               nullptr,
               4});
  f.push_back({"penalty_mps",
               k::float64,
               "m/s",
               "delta-v penalty of the operations constraints",
               {},
               store_number<&point_row::penalty_mps>,
               load_number<&point_row::penalty_mps>,
               nullptr,
               nullptr,
               4});
}

// The eclipse (dynamics/eclipse.hpp): missing where the base config has none.
void add_eclipse_fields(std::vector<row_field>& f) {
  f.push_back({"delta_v_without_eclipse_mps",
               stored_kind::float64,
               "m/s",
               "delta-v of the same point with the eclipse off (NaN: no eclipse, or that solve failed)",
               {},
               store_number<&point_row::delta_v_without_eclipse_mps>,
               load_number<&point_row::delta_v_without_eclipse_mps>,
               nullptr,
               nullptr,
               5});
}

}  // namespace

// The fields in file order, in eight groups.
const std::vector<row_field>& row_fields() {
  static const std::vector<row_field> fields = [] {
    std::vector<row_field> f;
    add_outcome_fields(f);
    add_shape_fields(f);
    add_route_fields(f);
    add_costate_fields(f);
    add_truth_fields(f);
    add_safety_fields(f);
    add_operations_fields(f);
    add_eclipse_fields(f);
    return f;
  }();
  return fields;
}

}  // namespace roeopt
