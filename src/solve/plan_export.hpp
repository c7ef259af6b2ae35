#pragma once
// What the flight-dynamics exports of a plan need from the solution (io/burn_table,
// io/ccsds_writer write them; nothing here formats): each burn's integrals, and the
// deputy's Cartesian state, at the epoch and along the plan.
#include <array>
#include <vector>

#include "dynamics/orbital_elements.hpp"
#include "dynamics/truth_propagation.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// One thrust arc of a plan, its integrals over [start_s, end_s].
struct burn_record {
  double start_s = 0, end_s = 0;  // from t = 0 [s]
  double duration_s = 0;          // end - start [s]
  // The burn's delta-v, integral of T/m dt = c ln(m_before / m_after) (dm/dt = -T/c on the
  // arc, model.md sec. 4): the burns' values sum to c ln(m0 / mf) = delta_v_mps [m/s].
  double dv_mps = 0;
  // Integral of T/m u dt in the deputy's RTN frame (u the unit thrust direction, the
  // primer's, eqs. 122-123): the delta-v vector an impulsive burn would give; its norm
  // is at most dv_mps (equal for a fixed direction) [m/s].
  vec3 dv_rtn_mps = vec3::Zero();
  // The thrust angles of dv_rtn_mps (eqs. 122-123): alpha in the orbit plane from the
  // along-track axis towards the radial one, beta out of the plane [rad].
  double mean_alpha_rad = 0, mean_beta_rad = 0;
  double mass_before_kg = 0, mass_after_kg = 0;  // [kg]
};

// The burns of `result` (its thrust arcs `burns_s`, [[start, end], ...]), from one
// propagation of its costates (the masses at the arcs' ends) and a composite 8-point
// Gauss-Legendre quadrature of T/m u over each arc (panels of at most 1/64 of the orbit
// period: u and 1/m are smooth on an arc, so the rule is at rounding level; a test halves
// the panels). Empty when the result has no costates. Throws std::runtime_error when the
// propagation fails.
std::vector<burn_record> burn_records(const transfer_problem& problem, const solver_options& options,
                                      const solve_result& result, const std::vector<std::array<double, 2>>& burns_s,
                                      int max_panels_per_rev = 64);

// The deputy's state at t = 0 is deputy_cartesian_state (dynamics/truth_propagation.hpp),
// the map the truth flight starts from.

// The chief's mean elements at t under the planner's secular theory: two-body (M grows at
// n) for keplerian, J2's secular rates of Omega, omega and M (model.md sec. 10,
// near-circular: Omega' = -2 kappa cos i, omega' = kappa Q, M' = n + kappa P) for j2.
keplerian_elements chief_mean_elements_at(const transfer_problem& problem, double t_s);

// One state of an ephemeris.
struct ephemeris_point {
  double t_s = 0;  // from t = 0 [s]
  cartesian_state deputy;
};
// The plan's deputy states at t = 0, step_s, 2 step_s, ..., and tf (the last step may be
// shorter): X(t) from one propagation of the costates, mapped with the chief's mean
// elements at t (chief_mean_elements_at) by deputy_cartesian_state (two-body for the
// keplerian planner, j2 for the j2 planner). Throws std::runtime_error when the
// propagation fails, std::invalid_argument for step_s <= 0.
std::vector<ephemeris_point> plan_ephemeris(const transfer_problem& problem, const solver_options& options,
                                            const solve_result& result, double step_s);
// The truth flight of the plan (fly_plan, model.md sec. 9) sampled at the same times:
// the deputy's ECI states of the nonlinear flight. Throws std::runtime_error when the
// flight fails (with its message).
std::vector<ephemeris_point> truth_ephemeris(const transfer_problem& problem, const solve_result& result,
                                             truth_model model, double step_s);
// 0, step_s, 2 step_s, ... and tf (the last step may be shorter); std::invalid_argument
// for step_s <= 0.
std::vector<double> ephemeris_times(double duration_s, double step_s);

}  // namespace roeopt
