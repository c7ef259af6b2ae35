#pragma once
// One row of a sweep's result table: what a point's solve produced. A value the status
// does not define is an empty optional; how the files store it (NaN, -1) and the codes of
// the enums are the file formats', in io (io/row_codes.hpp, io/sweep_table.hpp).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "solve/solver.hpp"

namespace roeopt::sweep {

enum class point_status { converged, infeasible, failed };
const char* to_string(point_status status);
std::optional<point_status> point_status_from_string(const std::string& text);
point_status to_point_status(solve_status status);

// The start a point's answer came from. The runner offers the extrapolation through the
// parent's line first (when it has one), then the parent's own solution, then the
// parent's burn structure by the multiple-arc Newton, then the cold path.
enum class warm_start_kind { cold, extrapolated, parent, structure };
const char* to_string(warm_start_kind kind);
std::optional<warm_start_kind> warm_start_kind_from_string(const std::string& text);

struct point_row {
  std::int64_t point_id = -1;  // no point: every reader and the runner refuse a negative id
  point_status status = point_status::failed;
  std::string message;
  // Empty where the status has no value: all but min_thrust_N for infeasible points;
  // those and terminal_error_m for failed ones.
  std::optional<double> delta_v_mps;    // [m/s]
  std::optional<double> propellant_kg;  // [kg]
  std::optional<double> final_mass_kg;  // [kg]
  std::optional<double> burn_time_s;    // [s]
  // The thrust the point was solved at [N] (given, or 2 eta_e P / c from deputy.power_W);
  // empty for a point whose solve threw.
  std::optional<double> thrust_N;
  // The Isp the point was solved at [s]: deputy.isp_s, or with optimal_isp the optimum's.
  std::optional<double> isp_s;
  // m0 - m_p - alpha P (thesis eq. 87) [kg]: only with deputy.power_W, where solved.
  std::optional<double> payload_kg;
  std::optional<std::int32_t> burn_arcs;
  std::optional<bool> thrust_on_at_start;
  std::optional<double> terminal_error_m;  // [m]
  std::optional<double> min_thrust_N;      // reach limit of this transfer [N]
  std::optional<double> optimality_gap;    // (dv - dual bound) / dv [-]
  std::int32_t iterations = 0;             // Newton iterations
  // The point whose solution started this one; empty for a cold start, also for a
  // converged point whose warm start failed and whose answer came from the cold path.
  std::optional<std::int64_t> warm_start_from;
  // Which start converged (the table's column of that name).
  sweep::warm_start_kind warm_start_kind = sweep::warm_start_kind::cold;
  // The route of the solve (solve_result::path; the table's solve_path column).
  roeopt::solve_path solve_path = roeopt::solve_path::none;
  double solve_time_s = 0.0;                     // wall time of this point [s]; not reproducible
  std::optional<std::array<double, 6>> lambda0;  // model.md sec. 4 normalisation
  std::optional<double> lambda_m0;
  // Minimiser behind min_thrust_N (solve_result::reach_minimiser): kept so a resumed
  // run warm-starts the reach computation exactly as an uninterrupted one. Zero = none,
  // as in solve_result.
  std::array<double, 6> reach_minimiser{0, 0, 0, 0, 0, 0};
  std::vector<double> switch_times_s;  // every on/off switch in (0, tf) [s]
  // The truth check, when the sweep flies its answers (truth: in the base
  // config, or `sweep --truth`): the real miss against the target [m], and with
  // refinement the re-solves made and the delta-v change [m/s].
  std::optional<double> truth_terminal_error_m;
  std::optional<std::int32_t> truth_refine_iterations;
  std::optional<double> truth_delta_v_change_mps;
  // How refinement ended (not_refined where the sweep did not refine or fly).
  refine_termination truth_refine_termination = refine_termination::not_refined;
  // Passive safety (solve/passive_safety.hpp), for converged points: the closed-form
  // minimum radial-normal distance and the e/i separation angle at tf, the worst R-N
  // distance along the transfer, and with a safety.min_rn_distance_m requirement the
  // verdict.
  std::optional<double> min_rn_distance_m;       // [m]
  std::optional<double> ei_angle_deg;            // [deg]
  std::optional<double> path_min_rn_distance_m;  // [m]
  std::optional<bool> passively_safe;
  // Operations constraints (solve/burn_constraints.hpp): the unconstrained optimum's
  // delta-v and the penalty of the constraints [m/s], for converged points of a sweep
  // whose base config has an operations: block.
  std::optional<double> delta_v_unconstrained_mps;
  std::optional<double> penalty_mps;
  // The same point with the whole thrust available (solve_result::delta_v_unrestricted_mps)
  // [m/s], whatever this point's status, where the base config has an eclipse and that
  // solve converged.
  std::optional<double> delta_v_without_eclipse_mps;
};

// The row of a finished solve; fields the status does not define are left missing.
point_row make_row(std::int64_t point_id, const solve_result& result, std::optional<std::int64_t> warm_start_from,
                   double wall_time_s);
// The row of a point whose solve threw.
point_row failed_row(std::int64_t point_id, const std::string& message, std::optional<std::int64_t> warm_start_from,
                     double wall_time_s);

// A converged solution with at least one burn: only those carry a burn structure worth
// continuing from (a pure coast, e.g. the free-drift point, leaves the costates
// undetermined, and starting a neighbour from them would be a guess in the dark).
bool usable_for_warm_start(const point_row& row);
costate_guess guess_of(const point_row& row);

}  // namespace roeopt::sweep
