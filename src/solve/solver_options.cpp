#include <cmath>
#include <stdexcept>
#include <string>

#include "solve/solver.hpp"

#include "core/enum_names.hpp"

namespace roeopt {

namespace {

constexpr auto solve_status_names =
    make_enum_names(std::pair{solve_status::failed, "failed"}, std::pair{solve_status::converged, "converged"},
                    std::pair{solve_status::infeasible, "infeasible"});
constexpr auto jacobian_method_names = make_enum_names(std::pair{jacobian_method::variational, "variational"},
                                                       std::pair{jacobian_method::finite_difference, "finite_difference"});
constexpr auto solve_path_names = make_enum_names(
    std::pair{solve_path::none, "none"}, std::pair{solve_path::free_drift, "free_drift"},
    std::pair{solve_path::warm, "warm"}, std::pair{solve_path::warm_fallback, "warm_fallback"},
    std::pair{solve_path::warm_structure, "warm_structure"}, std::pair{solve_path::cold, "cold"},
    std::pair{solve_path::monotone, "monotone"}, std::pair{solve_path::levenberg_marquardt, "levenberg_marquardt"},
    std::pair{solve_path::smoothing, "smoothing"}, std::pair{solve_path::thrust_ramp, "thrust_ramp"},
    std::pair{solve_path::impulsive_seed, "impulsive_seed"});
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

void solver_options::validate_sizes(double revolutions) const {
  if (!(dual_quadrature_nodes_per_rev * revolutions <= 2e6))
    throw std::invalid_argument(
        "solver.dual_quadrature_nodes_per_rev: times the transfer's revolutions must be at most 2e6 (got " +
        std::to_string(dual_quadrature_nodes_per_rev * revolutions) + ")");
  if (!(verification_grid_per_rev * revolutions <= 1e7))
    throw std::invalid_argument("solver.verification_grid_per_rev: times the transfer's revolutions must be at most 1e7 (got " +
                                std::to_string(verification_grid_per_rev * revolutions) + ")");
}

void solver_options::validate() const {
  auto require = [](bool ok, const std::string& field, const std::string& rule) {
    if (!ok) throw std::invalid_argument("solver." + field + ": " + rule);
  };
  auto positive = [&](double v, const char* field) { require(std::isfinite(v) && v > 0, field, "must be a positive number"); };
  // Thesis eq. 143 quotes 0.1 < K1 < 1; K1 = 1 (a full step) keeps Newton quadratic
  // near the solution, so the closed upper end is allowed.
  require(std::isfinite(step_fraction_k1) && step_fraction_k1 > 0 && step_fraction_k1 <= 1, "step_fraction_k1",
          "must be in (0, 1]");
  // Thesis eq. 144 quotes 2 < K2 < 3; K2 < 1 would reject every step that does not shrink
  // the error at once, K2 = 1 demands monotone decrease.
  require(std::isfinite(error_growth_k2) && error_growth_k2 >= 1, "error_growth_k2", "must be >= 1");
  require(max_bisections >= 0 && max_bisections <= 60, "max_bisections", "must be in [0, 60]");
  require(max_iterations >= 1 && max_iterations <= 10000, "max_iterations", "must be in [1, 10000]");
  positive(position_tolerance_m, "position_tolerance_m");
  positive(mass_costate_tolerance, "mass_costate_tolerance");
  positive(integration_rel_tol, "integration_rel_tol");
  positive(integration_abs_tol, "integration_abs_tol");
  require(std::isfinite(max_step_fraction) && max_step_fraction > 0 && max_step_fraction <= 1, "max_step_fraction",
          "must be in (0, 1]");
  require(dual_quadrature_nodes_per_rev >= 64 && dual_quadrature_nodes_per_rev <= 1000000,
          "dual_quadrature_nodes_per_rev", "must be in [64, 1000000]");
  positive(dual_smoothing_start, "dual_smoothing_start");
  positive(dual_smoothing_end, "dual_smoothing_end");
  require(dual_smoothing_end <= dual_smoothing_start, "dual_smoothing_end", "must be <= dual_smoothing_start");
  positive(accept_terminal_error_m, "accept_terminal_error_m");
  positive(accept_mass_costate_error, "accept_mass_costate_error");
  positive(accept_primer_angle_rad, "accept_primer_angle_rad");
  positive(accept_optimality_gap, "accept_optimality_gap");
  require(verification_grid_per_rev >= 16 && verification_grid_per_rev <= 10000000, "verification_grid_per_rev",
          "must be in [16, 10000000]");
  // Converging tighter than the acceptance thresholds is what makes the checks meaningful.
  require(position_tolerance_m <= accept_terminal_error_m, "position_tolerance_m",
          "must be <= accept_terminal_error_m");
  require(mass_costate_tolerance <= accept_mass_costate_error, "mass_costate_tolerance",
          "must be <= accept_mass_costate_error");
}

}  // namespace roeopt
