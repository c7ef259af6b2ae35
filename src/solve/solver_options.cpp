#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

#include "solve/solver.hpp"
#include "solve/truth_report.hpp"
#include "dynamics/thrust_availability.hpp"

#include "core/enum_names.hpp"

namespace roeopt {

namespace {

constexpr auto solve_status_names =
    make_enum_names(std::pair{solve_status::failed, "failed"}, std::pair{solve_status::converged, "converged"},
                    std::pair{solve_status::infeasible, "infeasible"});
constexpr auto jacobian_method_names =
    make_enum_names(std::pair{jacobian_method::variational, "variational"},
                    std::pair{jacobian_method::finite_difference, "finite_difference"});
constexpr auto solve_path_names = make_enum_names(
    std::pair{solve_path::none, "none"}, std::pair{solve_path::free_drift, "free_drift"},
    std::pair{solve_path::warm, "warm"}, std::pair{solve_path::warm_fallback, "warm_fallback"},
    std::pair{solve_path::warm_structure, "warm_structure"}, std::pair{solve_path::cold, "cold"},
    std::pair{solve_path::monotone, "monotone"}, std::pair{solve_path::levenberg_marquardt, "levenberg_marquardt"},
    std::pair{solve_path::smoothing, "smoothing"}, std::pair{solve_path::thrust_ramp, "thrust_ramp"},
    std::pair{solve_path::impulsive_seed, "impulsive_seed"}, std::pair{solve_path::singular_arc, "singular_arc"});
constexpr auto termination_names = make_enum_names(
    std::pair{termination_type::not_converged, "not_converged"}, std::pair{termination_type::converged, "converged"},
    std::pair{termination_type::infeasible, "infeasible"}, std::pair{termination_type::reach_limit, "reach_limit"},
    std::pair{termination_type::minimum_thrust_failed, "minimum_thrust_failed"},
    std::pair{termination_type::no_initial_guess, "no_initial_guess"},
    std::pair{termination_type::propagation_failed, "propagation_failed"},
    std::pair{termination_type::verification_failed, "verification_failed"});

}  // namespace

const char* to_string(solve_status status) { return solve_status_names.name(status); }
std::optional<solve_status> solve_status_from_string(const std::string& text) { return solve_status_names.parse(text); }
const char* to_string(jacobian_method method) { return jacobian_method_names.name(method); }
std::optional<jacobian_method> jacobian_method_from_string(const std::string& text) {
  return jacobian_method_names.parse(text);
}
const char* to_string(solve_path path) { return solve_path_names.name(path); }
std::optional<solve_path> solve_path_from_string(const std::string& text) { return solve_path_names.parse(text); }
const char* to_string(termination_type type) { return termination_names.name(type); }
std::optional<termination_type> termination_type_from_string(const std::string& text) {
  return termination_names.parse(text);
}

const std::vector<solver_option_spec>& solver_option_table() {
  using type = solver_option_spec::value_type;
  using o = solver_options;
  constexpr double inf = INFINITY;
  static const std::vector<solver_option_spec> table = {
      // Thesis eq. 143 quotes 0.1 < K1 < 1; K1 = 1 (a full step) keeps Newton quadratic
      // near the solution, so the closed upper end is allowed.
      {"step_fraction_k1", type::number, &o::step_fraction_k1, nullptr, nullptr, 0, 1, false, true, "1",
       "K1 of eq. 143: fraction of the Newton step"},
      // Thesis eq. 144 quotes 2 < K2 < 3; K2 < 1 would reject every step that does not
      // shrink the error at once, K2 = 1 demands monotone decrease.
      {"error_growth_k2", type::number, &o::error_growth_k2, nullptr, nullptr, 1, inf, true, false, "1",
       "K2 of eq. 144: accept a step if E_max(new) < K2 E_max(old)"},
      {"max_bisections", type::integer, nullptr, &o::max_bisections, nullptr, 0, 60, true, true, "1",
       "step halvings before giving up (eq. 145)"},
      {"max_iterations", type::integer, nullptr, &o::max_iterations, nullptr, 1, 10000, true, true, "1",
       "Newton iterations"},
      {"jacobian", type::word, nullptr, nullptr, &o::jacobian, 0, 0, false, false, "",
       "the Newton Jacobian: `finite_difference` (eq. 142) is for comparison"},
      {"position_tolerance_m", type::number, &o::position_tolerance_m, nullptr, nullptr, 0, inf, false, false, "m",
       "Newton stops when every ROE residual is below this..."},
      {"mass_costate_tolerance", type::number, &o::mass_costate_tolerance, nullptr, nullptr, 0, inf, false, false, "1",
       "...and the error of λ_m(tf) = 1 below this"},
      {"integration_rel_tol", type::number, &o::integration_rel_tol, nullptr, nullptr, 0, inf, false, false, "1",
       "Dormand-Prince 5(4) relative tolerance of the Odeint propagation (the smoothing homotopy's; the "
       "semi-analytic shooting map has none: its quadrature is at rounding level, method.md, step 3)"},
      {"integration_abs_tol", type::number, &o::integration_abs_tol, nullptr, nullptr, 0, inf, false, false, "1",
       "its absolute tolerance, on the non-dimensional state"},
      {"max_step_fraction", type::number, &o::max_step_fraction, nullptr, nullptr, 0, 1, false, true, "1",
       "the semi-analytic map's panel length (at most 1/16 of the period) and the Odeint propagation's largest "
       "step, as a fraction of the orbit period"},
      {"dual_quadrature_nodes_per_rev", type::integer, nullptr, &o::dual_quadrature_nodes_per_rev, nullptr, 64, 1000000,
       true, true, "1/rev", "Simpson nodes of the convex companion per revolution"},
      {"dual_smoothing_start", type::number, &o::dual_smoothing_start, nullptr, nullptr, 0, inf, false, false, "1",
       "first softplus width of the companion's continuation"},
      {"dual_smoothing_end", type::number, &o::dual_smoothing_end, nullptr, nullptr, 0, inf, false, false, "1",
       "its last width (at most the first)"},
      {"smoothing_work_limit", type::integer, nullptr, &o::smoothing_work_limit, nullptr, 1000, 1000000000, true, true,
       "steps",
       "the smoothing homotopy's budget in Odeint steps of the variational system (one without the Jacobian "
       "counts 1/8): past it the rescue stops"},
      {"accept_terminal_error_m", type::number, &o::accept_terminal_error_m, nullptr, nullptr, 0, inf, false, false,
       "m", "verification: max terminal error"},
      {"accept_mass_costate_error", type::number, &o::accept_mass_costate_error, nullptr, nullptr, 0, inf, false, false,
       "1", "verification: the error of λ_m(tf) = 1"},
      {"accept_primer_angle_rad", type::number, &o::accept_primer_angle_rad, nullptr, nullptr, 0, inf, false, false,
       "rad", "verification: angle between thrust and primer"},
      {"accept_optimality_gap", type::number, &o::accept_optimality_gap, nullptr, nullptr, 0, inf, false, false, "1",
       "verification: the optimality gap (method.md, step 6)"},
      {"verification_grid_per_rev", type::integer, nullptr, &o::verification_grid_per_rev, nullptr, 16, 10000000, true,
       true, "1/rev", "switching-function samples per revolution (plus 20 inside every arc)"},
  };
  return table;
}

double solver_option_spec::value(const solver_options& options) const {
  if (number) return options.*number;
  if (integer) return options.*integer;
  return NAN;
}

double solver_option_spec::default_value() const { return value(solver_options{}); }

namespace {

// A bound as the rules print it: integers without a decimal point ("1000000").
std::string bound_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  std::ostringstream out;
  out << std::setprecision(17) << v;
  return out.str();
}

}  // namespace

std::string solver_option_spec::valid_values() const {
  if (type == value_type::word) {
    std::string names;
    const auto& entries = jacobian_method_names.entries;
    for (std::size_t k = 0; k < entries.size(); ++k) {
      if (k > 0) names += k + 1 == entries.size() ? " or " : ", ";
      names += entries[k].second;
    }
    return names;
  }
  if (lower == 0 && !lower_included && upper == INFINITY) return "a positive number";
  if (upper == INFINITY) return std::string(lower_included ? ">= " : "> ") + bound_text(lower);
  return std::string("in ") + (lower_included ? "[" : "(") + bound_text(lower) + ", " + bound_text(upper) +
         (upper_included ? "]" : ")");
}

const char* solver_option_spec::word_value(const solver_options& options) const {
  return method ? to_string(options.*method) : "";
}

bool solver_option_spec::set_word(solver_options& options, const std::string& text) const {
  const auto parsed = method ? jacobian_method_from_string(text) : std::nullopt;
  if (parsed) options.*method = *parsed;
  return parsed.has_value();
}

bool solver_option_spec::within_bounds(double v) const {
  if (!std::isfinite(v)) return false;
  const bool above = lower_included ? v >= lower : v > lower;
  const bool below = upper_included ? v <= upper : v < upper;
  return above && below;
}

void solver_options::validate_sizes(double revolutions) const {
  if (!(dual_quadrature_nodes_per_rev * revolutions <= 2e6))
    throw solver_option_error("dual_quadrature_nodes_per_rev",
                              "times the transfer's revolutions must be at most 2e6 (got " +
                                  std::to_string(dual_quadrature_nodes_per_rev * revolutions) + ")");
  if (!(verification_grid_per_rev * revolutions <= 1e7))
    throw solver_option_error("verification_grid_per_rev",
                              "times the transfer's revolutions must be at most 1e7 (got " +
                                  std::to_string(verification_grid_per_rev * revolutions) + ")");
}

void solver_options::validate() const {
  for (const auto& option : solver_option_table())
    if (option.type != solver_option_spec::value_type::word && !option.within_bounds(option.value(*this)))
      throw solver_option_error(option.name, option.rule());
  // Rules between options. Converging tighter than the acceptance thresholds is what
  // makes the checks meaningful.
  const auto require = [](bool ok, const char* field, const char* rule) {
    if (!ok) throw solver_option_error(field, rule);
  };
  require(dual_smoothing_end <= dual_smoothing_start, "dual_smoothing_end", "must be <= dual_smoothing_start");
  require(position_tolerance_m <= accept_terminal_error_m, "position_tolerance_m",
          "must be <= accept_terminal_error_m");
  require(mass_costate_tolerance <= accept_mass_costate_error, "mass_costate_tolerance",
          "must be <= accept_mass_costate_error");
}

// The result's readers below live here, beside the result enums' names, because the
// parsers' light library (CMakeLists.txt: the fuzzers and the TSan runner tests) links
// this file and not the solver: io's field tables call them.
const char* to_string(refine_termination termination) {
  switch (termination) {
    case refine_termination::not_refined: return "not_refined";
    case refine_termination::landed: return "landed";
    case refine_termination::diverged: return "diverged";
    case refine_termination::max_rounds: return "max_rounds";
    case refine_termination::solve_failed: return "solve_failed";
    case refine_termination::flight_failed: return "flight_failed";
  }
  return "unknown";
}

// (Here, beside burn_intervals_s, in the light library: the io reports use both.)
transfer_problem as_planned(const transfer_problem& problem, const solve_result& result) {
  transfer_problem planned = problem;
  if (result.planned_shadow)
    planned.availability =
        std::shared_ptr<const thrust_availability>(result.planned_shadow, &result.planned_shadow->availability);
  return planned;
}

std::vector<std::array<double, 2>> burn_intervals_s(const solve_result& result, double duration_s,
                                                    const thrust_availability* availability) {
  std::vector<std::array<double, 2>> burns;
  if (result.status != solve_status::converged) return burns;
  bool on = result.thrust_on_at_start;
  double start = 0;
  for (const double t : result.switch_times_s) {
    if (on) burns.push_back({start, t});
    start = t;
    on = !on;
  }
  if (on) burns.push_back({start, duration_s});
  if (availability && !availability->always_full()) return availability->clip(burns);
  return burns;
}

}  // namespace roeopt
