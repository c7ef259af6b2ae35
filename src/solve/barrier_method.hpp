#pragma once
// A log-barrier interior-point method for the second-order-cone program
//
//     maximise c^T x  s.t.  |G_j x| <= 1,  j = 1..N   (Euclidean norms),
//
// and the primal estimate it yields: magnitudes a_j >= 0 with sum_j a_j G_j^T p_j = c,
// p_j = G_j x / |G_j x| at the optimum. Small dense problems only: x has at most 6
// entries and every G_j at most 3 rows (fixed maxima keep the algebra off the heap).
#include <vector>

#include <Eigen/Dense>

namespace roeopt {

using cone_matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 6>;  // G_j, at most 3 x 6
using cone_vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;               // x, c, at most 6
using cone_point = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;                // G_j x, at most 3

// converged: the gap bound holds. unbounded: |x| grew past 1e12, or the gap bound was
// not met within the centring steps. failed: a Newton step was not finite.
enum class barrier_outcome { converged, unbounded, failed };

struct barrier_solution {
  barrier_outcome outcome = barrier_outcome::failed;
  cone_vector x;
  double tau = 0;                        // barrier parameter of the last centre
  std::vector<double> primal_magnitude;  // a_j of the last centre
};

// Minimises -tau c^T x - sum_j log(1 - |G_j x|^2) with Newton from x = 0, tau *= 10,
// until the central path's gap bound 2 N / tau is at most relative_gap c^T x, with at
// most max_centring_steps Newton steps to centre each tau. The gap bound holds on the
// central path only: a cut-short centring (many nearly parallel, nearly tight
// constraints, a pure along-track shift) leaves x off it, which the caller's polish then
// refuses; 50 steps suffice elsewhere (every shipped config), 500 centre case A.
constexpr int fast_centring_steps = 50;
constexpr int full_centring_steps = 500;
barrier_solution solve_barrier(const std::vector<cone_matrix>& gs, const cone_vector& c, double relative_gap,
                               int max_centring_steps = fast_centring_steps);

}  // namespace roeopt
