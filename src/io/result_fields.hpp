#pragma once
// The fields of a solve result, one list for the JSON report (io/json_report.cpp) and the
// solution file's /summary (io/solution_file.cpp): a JSON key and its /summary dataset
// share the name, and each field's units and value are stated once.
#include <array>
#include <string>
#include <variant>
#include <vector>

#include "io/case_config.hpp"
#include "solve/solver.hpp"
#include "solve/truth_check.hpp"

namespace roeopt {

// Intervals [[start, end], ...], such as the burns: a JSON list of pairs, an n x 2 dataset.
using interval_list = std::vector<std::array<double, 2>>;
// A number (NaN: JSON null), an integer, a flag, a text, a list of numbers or of texts, or
// a list of intervals.
using result_value =
    std::variant<double, int, bool, std::string, std::vector<double>, std::vector<std::string>, interval_list>;

struct result_field {
  const char* name;
  const char* units;  // of numbers and lists of numbers ("1": dimensionless)
  bool in_summary;    // also a /summary dataset (the JSON has every field)
  // nullptr for a group the JSON renders as an object of its own (phase_iterations,
  // checks, truth: json_report.cpp).
  result_value (*value)(const case_config& config, const solve_result& result);
  // Only where the thrust comes from a power supply (deputy.power_W): absent otherwise.
  bool power_only = false;
  // Also a /summary dataset where the thrust comes from a power supply.
  bool in_summary_with_power = false;
  bool shown(const case_config& config) const { return !power_only || config.problem.power.has_value(); }
  bool in_file_summary(const case_config& config) const {
    return shown(config) && (in_summary || (in_summary_with_power && config.problem.power.has_value()));
  }
};

// A figure of the answer (delta-v, propellant, final mass, burn time, dual bound, gap):
// `value` when the status has an answer (converged), NaN otherwise, as the sweep table
// leaves them missing on a failed or infeasible row (sweep/point_row.cpp). A failed
// solve's last iterate is no answer: its costates, switches and terminal error stay, for
// diagnosis. The JSON writes NaN as null, the human report as "—".
double answer_figure(const solve_result& result, double value);

// The result's fields in the JSON object's order.
const std::vector<result_field>& result_fields();
// The units of result field `name` (the sweep table's columns of the same quantities use
// them); throws std::logic_error for a name that is not a field.
const char* result_units(const std::string& name);

// The fields of a part of the result, `Part`, in the JSON object's order: the verification
// (the JSON's `checks` and /summary/checks) and the truth check (its `truth` and /truth).
template <class Part>
struct part_field {
  const char* name;
  const char* units;  // of numbers and lists of numbers ("1": dimensionless)
  bool in_file;       // also a dataset of the solution file's group
  result_value (*value)(const Part& part);
};
const std::vector<part_field<verification_report>>& check_fields();
const std::vector<part_field<truth_report>>& truth_fields();
const std::vector<part_field<safety_report>>& safety_fields();
const std::vector<part_field<operations_report>>& operations_fields();
const std::vector<part_field<active_constraint>>& active_constraint_fields();
// The eclipse along the chief's orbit (the JSON's `eclipse` and the solution file's /eclipse).
const std::vector<part_field<eclipse_timeline>>& eclipse_fields();
// The Newton iterations of each phase (the JSON's `phase_iterations`, /summary/phase_iterations).
const std::vector<part_field<phase_iterations>>& phase_fields();

// Where the solution file keeps a result field that is not a /summary dataset (its
// group or root attribute), or nullptr for one that is: the file holds every field.
const char* stored_outside_summary(const std::string& name);

}  // namespace roeopt
