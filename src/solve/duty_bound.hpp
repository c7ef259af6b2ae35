#pragma once
// A proof that a duty cycle makes the target unreachable from WHERE it lets the thrust
// act, not only from how much burn time it leaves (solve/burn_constraints.cpp holds the
// total-time bound).
//
// Cut [0, tf] into cells of length <= window_s: [0, offset], then windows of window_s
// from offset on, the last cut at tf. Each cell lies inside some window of the sliding
// duty cycle, so no plan burns more than max_on_s in it (nor more than its length). The
// set of plans is contained in the convex relaxation
//   |u(t)| <= a w(t),  w(t) in [0, 1],  integral of w over cell k <= K_k = min(max_on_s, |cell k|),
// a = T / m_min the largest acceleration any plan reaches (m_min its lightest mass): a
// bang-bang plan is the case w in {0, 1} (the bang-bang principle: the relaxation's
// reachable set is what its throttled thrust reaches). With M(t) = Phi(tf, t) B(t) and
// d = Xf - Phi(tf, 0) X0, every plan's change is integral M u dt, so its component along
// any nu is at most the relaxation's support
//   h(nu) = a sum_k (the integral of |M(t)^T nu| over the K_k seconds of cell k where it
//           is largest),
// and a target with nu^T d > h(nu) for some nu is unreachable. nu is found by minimising
// h subject to nu^T d = 1 (convex; h_k = min over tau >= 0 of K_k tau + integral over
// cell k of max(0, |M^T nu| - tau), smoothed by softplus and solved by Newton over nu and
// the tau_k, with continuation in the width) for a few offsets, and h(nu) is then bounded
// from above with proven bounds: on each panel [a, b] of the cells (1/1024 revolution),
// |p(t)| <= the line between |p(a)| and |p(b)| plus P (t - a)(b - t) / 2 <= that line plus
// P (b - a)^2 / 8, P = planner_model::primer_accel_bound over the panel (the interpolation
// error of the vector p, by the Green's function of the second difference, which is
// >= 0), and for any tau >= 0 the top-K integral of a function f is at most
// K tau + integral of max(0, f - tau) (for w in [0, 1] with integral w <= K:
// integral w f <= integral w (f - tau) + tau K). Rounding is an allowance (64 ulps of
// |B| |Phi| |lambda0| at each node, as the certificate's), not a proof.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "ocp/problem.hpp"
#include "solve/operations_report.hpp"

namespace roeopt {

// The cells of the partition at `offset_s` (in [0, window_s)): [start, end] pairs
// covering [0, tf] in order, each at most window_s long.
std::vector<std::array<double, 2>> duty_cells(double tf_s, double window_s, double offset_s);

// h(nu) on composite midpoint nodes (nodes_per_rev a revolution, every cell cut into
// equal subintervals): the top-K integral of each cell from the sorted node values.
// An estimate, for tests; nu on the problem's dimensions, zero-padded to 6. [m/s with
// nu in 1/s, accel in m/s^2]
double duty_support_estimate(const transfer_problem& problem, const duty_cycle_limit& duty, double offset_s,
                             const vec6& nu, double accel_mps2, int nodes_per_rev);

// A proven upper bound on h(nu) (see the header comment): panels of 1/panels_per_rev
// revolution. NaN where the planner model has no proven primer curvature bound, or nu's
// primer is not finite.
double duty_support_upper_bound(const transfer_problem& problem, const duty_cycle_limit& duty, double offset_s,
                                const vec6& nu, double accel_mps2, int panels_per_rev = 1024);

struct duty_infeasibility {
  bool proven = false;              // reach_bound_mps < target_mps: no plan meets the duty cycle and the target
  double offset_s = NAN;            // the partition's first cut (duty_cells)
  vec6 nu = vec6::Zero();           // scaled so that max |M(t)^T nu| = 1 on the estimate's nodes [1/s]
  double accel_mps2 = NAN;          // a = T / m_min
  double target_mps = NAN;          // nu^T d, less its rounding
  double reach_bound_mps = NAN;     // the proven upper bound on h(nu)
  double reach_estimate_mps = NAN;  // h(nu) on the optimisation's nodes
  // (target - reach_bound) / |nu|: no plan comes within this distance of the target
  // (nu^T x <= h(nu) for every reachable x) [m]; negative where not proven.
  double margin_m = NAN;
  std::vector<std::array<double, 2>> cells_s;  // the partition at offset_s
};

// The test above at offsets k window_s / 16 (k = 0..15) and tf mod window_s (the cells
// aligned on tf; one cell when window_s >= tf), in that order: nu minimised at each on
// nodes of 64 a revolution; at the first offset whose estimate reach / target is below
// 1 + 1e-3 (the 64-node quadrature's error, doubled), nu refined on nodes of 256 from
// there and the proven bound formed for it, returned at once where it proves the target
// unreachable (a proof needs only to hold: the later offsets are not scanned). Where no
// offset proves it, the figures are those at the offset whose 64-node estimate is lowest,
// refined and bounded the same way. lightest_mass_kg: a
// lower bound on every plan's mass (m0 less the propellant of the most burn time the
// constraints allow). A problem with a thrust restriction (an eclipse) is not handled
// (proven = false, NaN figures).
duty_infeasibility duty_cycle_infeasibility(const transfer_problem& problem, const duty_cycle_limit& duty,
                                            double lightest_mass_kg);

// One sentence for a message: the cells, the bound, the target and, where proven, the
// margin.
std::string describe(const duty_infeasibility& proof, const duty_cycle_limit& duty);

}  // namespace roeopt
