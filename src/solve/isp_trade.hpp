#pragma once
// The optimal specific impulse of a power-limited transfer (thesis sec. 3.3.1).
//
// At a power P, efficiency eta_e and generator specific mass alpha, each Isp gives a
// thrust T = 2 eta_e P / (g0 Isp) (eq. 86) and, where T is above the transfer's minimum
// thrust, a fuel-optimal propellant m_p(Isp); the payload is m0 - m_p - alpha P (eq. 87).
// isp_trade solves a grid of Isp, then searches the best grid point's bracket by golden
// section (on solves) to a relative width of 1e-3 in Isp.
//
// The thesis's closed form (eq. 91) fixes the delta-v and the burn time and sizes the
// power to them: m_u/m0 = e^(-1/x) - K x^2 (1 - e^(-1/x)), x = c / dV,
// K = alpha dV^2 / (2 eta_e dt). In a rendezvous at a fixed power neither is fixed: the
// thrust falls as the Isp rises, the burns lengthen and the delta-v grows towards the
// reach limit, so the two optima differ; isp_trade reports both.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "solve/solver.hpp"
#include "solve/truth_report.hpp"

namespace roeopt {

// Thesis eq. 91: the payload fraction m_u/m0 at x = c/dV and K.
double eq91_payload_fraction(double c_over_dv, double k);
// The x maximising eq. 91 at K (> 0): a scan of x on a log grid, then golden section to
// 1e-12 relative; NaN for K <= 0 (no optimum: the fraction rises forever).
double eq91_optimal_c_over_dv(double k);
// The K above which eq. 91 has no positive payload at any x (K = y^2 with y = 0.8047
// in next-wave.md sec. 1's variables): a bisection on the optimum's fraction.
double eq91_vanishing_k();

struct isp_trade_options {
  double isp_low_s = NAN, isp_high_s = NAN;  // NaN: from the feasibility edge (below)
  int grid_points = 30;                      // Isp values of the grid (log spaced), >= 3
  double relative_tolerance = 1e-3;          // the search's bracket, relative to the Isp
};

struct isp_trade_point {
  double isp_s = NAN;
  double thrust_N = NAN;
  solve_status status = solve_status::failed;
  double propellant_kg = NAN, payload_kg = NAN, delta_v_mps = NAN, burn_time_s = NAN;
  bool from_search = false;  // a point of the golden-section search (else of the grid)
};

struct isp_trade_closed_form {
  double k = NAN;               // alpha dV^2 / (2 eta_e dt), from the exact optimum's dV and dt
  double delta_v_mps = NAN;     // dV: the exact optimum's delta-v
  double burn_time_s = NAN;     // dt: its burn time
  double c_over_dv = NAN;       // the optimum of eq. 91
  double isp_s = NAN;           // c_over_dv dV / g0
  double payload_kg = NAN;      // m0 times eq. 91 at the optimum
  double min_duration_s = NAN;  // dt_min: the shortest burn time with a positive payload at dV
};

struct isp_trade_result {
  bool ok = false;
  std::string message;
  double generator_mass_kg = NAN;  // alpha P
  double min_thrust_N = NAN;       // the transfer's reach limit (independent of the Isp)
  std::array<double, 2> min_thrust_bracket_N{NAN, NAN};
  // The highest Isp still reachable: T(Isp) = T_min, Isp = 2 eta_e P / (g0 T_min); the
  // bracket is the same from the minimum thrust's bracket (proven: every Isp below its
  // lower end is feasible, every Isp above its upper end infeasible).
  double feasibility_edge_isp_s = NAN;
  std::array<double, 2> feasibility_edge_bracket_isp_s{NAN, NAN};
  isp_trade_point optimum;
  std::vector<isp_trade_point> curve;  // every solve, sorted by Isp
  isp_trade_closed_form closed_form;
  int solves = 0;
  std::optional<costate_guess> optimum_guess;  // the optimum's solution, as a warm start
};

// The trade for `problem` (which must hold a power supply; its Isp and thrust are
// replaced point by point). Throws std::invalid_argument for a problem without power
// or bad options.
isp_trade_result isp_trade(const transfer_problem& problem, const solver_options& options,
                           const isp_trade_options& trade = {});

// A sweep point at its payload-best Isp (sweep file `optimal_isp: true`): isp_trade with
// the default grid, then the solve (and the truth check `truth`, when enabled) at the
// optimum's Isp, warm-started from the trade's own solution there. Without an optimum, an
// infeasible result (every grid Isp beyond the reach limit) or a failed one, its message
// the trade's.
solve_result solve_at_optimal_isp(const transfer_problem& problem, const solver_options& options,
                                  const truth_options& truth);

}  // namespace roeopt
