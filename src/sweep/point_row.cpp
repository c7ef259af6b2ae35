#include "sweep/point_row.hpp"

#include <cmath>
#include <stdexcept>

#include "core/constants.hpp"
#include "core/enum_names.hpp"

namespace roeopt::sweep {

namespace {

constexpr auto point_status_names =
    make_enum_names(std::pair{point_status::failed, "failed"}, std::pair{point_status::converged, "converged"},
                    std::pair{point_status::infeasible, "infeasible"});
constexpr auto warm_start_kind_names =
    make_enum_names(std::pair{warm_start_kind::cold, "cold"}, std::pair{warm_start_kind::extrapolated, "extrapolated"},
                    std::pair{warm_start_kind::parent, "parent"}, std::pair{warm_start_kind::structure, "structure"});

}  // namespace

const char* to_string(point_status status) { return point_status_names.name(status); }
std::optional<point_status> point_status_from_string(const std::string& text) { return point_status_names.parse(text); }

point_status to_point_status(solve_status status) {
  switch (status) {
    case solve_status::converged: return point_status::converged;
    case solve_status::infeasible: return point_status::infeasible;
    case solve_status::failed: return point_status::failed;
  }
  return point_status::failed;
}

const char* to_string(warm_start_kind kind) { return warm_start_kind_names.name(kind); }
std::optional<warm_start_kind> warm_start_kind_from_string(const std::string& text) {
  return warm_start_kind_names.parse(text);
}

namespace {

// A value of the result, or empty where the solve reports none (NaN).
std::optional<double> known(double value) {
  if (std::isnan(value)) return std::nullopt;
  return value;
}

std::array<double, 6> to_array(const vec6& v) {
  std::array<double, 6> out{};
  for (int i = 0; i < 6; ++i) out[static_cast<std::size_t>(i)] = v[i];
  return out;
}

// The costates, or empty where the solve reports none (all NaN, e.g. a free drift).
std::optional<std::array<double, 6>> known(const vec6& costates) {
  if (costates.array().isNaN().all()) return std::nullopt;
  return to_array(costates);
}

// A warm start comes from a point: its id, never a code for "none".
void check_warm_start_from(const std::optional<std::int64_t>& warm_start_from) {
  if (warm_start_from && *warm_start_from < 0)
    throw std::logic_error("warm_start_from " + std::to_string(*warm_start_from) +
                           " is not a point id (a cold start has none)");
}

}  // namespace

point_row make_row(std::int64_t point_id, const solve_result& result, std::optional<std::int64_t> warm_start_from,
                   double wall_time_s) {
  check_warm_start_from(warm_start_from);
  point_row row;
  row.point_id = point_id;
  row.status = to_point_status(result.status);
  row.message = result.message;
  row.min_thrust_N = known(result.min_thrust_N);
  row.delta_v_without_eclipse_mps = known(result.delta_v_unrestricted_mps);
  // A converged answer that did not come from the neighbour's guess (Newton failed from
  // it and the cold path found the answer) is recorded as a cold start: the row says
  // where the answer came from, so the warm/cold iteration statistics are not mixed.
  const bool cold_answer = row.status == point_status::converged && !result.warm_started;
  if (!cold_answer) row.warm_start_from = warm_start_from;
  row.solve_time_s = wall_time_s;
  row.iterations = result.iterations;
  row.solve_path = result.path;
  row.reach_minimiser = to_array(result.reach_minimiser);
  row.thrust_N = known(result.thrust_N);
  row.isp_s = known(result.exhaust_velocity_mps / constants::g0);
  if (result.truth && result.truth->flown) {
    row.truth_terminal_error_m = known(result.truth->terminal_error_m);
    row.truth_refine_iterations = result.truth->refine_iterations;
    row.truth_delta_v_change_mps = known(result.truth->delta_v_change_mps);
    row.truth_refine_termination = result.truth->refine_end;
  }
  if (row.status == point_status::infeasible) {
    row.iterations = 0;  // nothing was shot
    return row;
  }
  row.terminal_error_m = known(result.terminal_error_m);
  if (row.status == point_status::failed) return row;
  row.delta_v_mps = known(result.delta_v_mps);
  row.propellant_kg = known(result.propellant_kg);
  row.final_mass_kg = known(result.final_mass_kg);
  row.burn_time_s = known(result.burn_time_s);
  row.payload_kg = known(result.payload_kg);
  row.burn_arcs = result.burn_arcs;
  row.thrust_on_at_start = result.thrust_on_at_start;
  row.optimality_gap = known(result.optimality_gap);
  row.lambda0 = known(result.lambda0);
  row.lambda_m0 = known(result.lambda_m0);
  row.switch_times_s = result.switch_times_s;
  if (result.operations) {
    row.delta_v_unconstrained_mps = known(result.operations->delta_v_unconstrained_mps);
    row.penalty_mps = known(result.operations->penalty_mps);
  }
  if (result.safety) {
    row.min_rn_distance_m = known(result.safety->min_rn_distance_m);
    row.ei_angle_deg = known(result.safety->ei_angle_deg);
    row.path_min_rn_distance_m = known(result.safety->path_min_rn_distance_m);
    row.passively_safe = result.safety->passively_safe;
  }
  return row;
}

point_row failed_row(std::int64_t point_id, const std::string& message, std::optional<std::int64_t> warm_start_from,
                     double wall_time_s) {
  check_warm_start_from(warm_start_from);
  point_row row;
  row.point_id = point_id;
  row.status = point_status::failed;
  row.message = message;
  row.warm_start_from = warm_start_from;
  row.solve_time_s = wall_time_s;
  return row;
}

bool usable_for_warm_start(const point_row& row) {
  if (row.status != point_status::converged || row.burn_arcs.value_or(0) <= 0) return false;
  if (!row.lambda0 || !row.lambda_m0) return false;
  for (double v : *row.lambda0)
    if (!std::isfinite(v)) return false;
  return std::isfinite(*row.lambda_m0);
}

costate_guess guess_of(const point_row& row) {
  costate_guess guess;
  // Only a usable row's costates are read (usable_for_warm_start: both are present).
  for (int i = 0; i < 6; ++i) guess.lambda0[i] = row.lambda0.value()[static_cast<std::size_t>(i)];
  guess.lambda_m0 = row.lambda_m0.value();
  for (int i = 0; i < 6; ++i) guess.reach_minimiser[i] = row.reach_minimiser[static_cast<std::size_t>(i)];
  guess.thrust_on_at_start = row.thrust_on_at_start.value_or(false);
  guess.switch_times_s = row.switch_times_s;
  return guess;
}

}  // namespace roeopt::sweep
