#include "solve/barrier_method.hpp"

#include <cmath>

namespace roeopt {

// max c^T x s.t. |G_j x| <= 1 by a log-barrier interior point:
// minimise -tau c^T x - sum_j log(1 - |G_j x|^2) with Newton, tau *= 10. Each
// log(1 - |p|^2) is the barrier of a second-order cone of parameter 2, so the gap on
// the central path is 2 N / tau. The barrier optimality condition
// tau c = sum_j G_j^T p_j 2 / s_j also yields a primal estimate a_j = 2 |p_j| / (tau s_j).
barrier_solution solve_barrier(const std::vector<cone_matrix>& gs, const cone_vector& c, double relative_gap,
                               int max_centring_steps) {
  const int dim = static_cast<int>(c.size());
  const double count = static_cast<double>(gs.size());
  barrier_solution out;
  out.x = cone_vector::Zero(dim);
  double tau = 1.0;
  auto objective = [&](const cone_vector& x, double t, bool& feasible) {
    double f = -t * c.dot(x);
    feasible = true;
    for (const auto& g : gs) {
      const double s = 1.0 - (g * x).squaredNorm();
      if (!(s > 0)) {
        feasible = false;
        return 0.0;
      }
      f -= std::log(s);
    }
    return f;
  };
  // Centring steps per tau (barrier_method.hpp): the gap 2 N / tau below holds on the
  // central path only. With many nearly parallel, nearly tight constraints (a pure
  // along-track shift: the primer norm within 1e-3 of 1 over the first and last ~0.03
  // rad) damped Newton needs a few hundred steps after tau *= 10 (measured on case A: up
  // to ~400 at tau = 1e7 and 1e8); 50 leave x 0.9 % below the optimum there, with a
  // tight set (the two ends alone) on which no primal exists.
  for (int outer = 0; outer < 80; ++outer) {
    for (int it = 0; it < max_centring_steps; ++it) {
      cone_vector grad = -tau * c;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> hess =
          Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>::Zero(dim, dim);
      for (const auto& g : gs) {
        const cone_point p = g * out.x;
        const double s = 1.0 - p.squaredNorm();
        const cone_vector gp = g.transpose() * p;
        grad += (2.0 / s) * gp;
        hess += (2.0 / s) * (g.transpose() * g) + (4.0 / (s * s)) * (gp * gp.transpose());
      }
      const cone_vector step = -hess.ldlt().solve(grad);
      const double decrement = -grad.dot(step);
      if (!std::isfinite(decrement)) return out;
      if (decrement < 1e-10) break;  // lambda^2 / 2 below 5e-11: centred
      bool feasible = false;
      const double f0 = objective(out.x, tau, feasible);
      double alpha = 1.0;
      bool accepted = false;
      for (int ls = 0; ls < 60; ++ls) {
        const cone_vector trial = out.x + alpha * step;
        const double f1 = objective(trial, tau, feasible);
        if (feasible && f1 <= f0 - 0.25 * alpha * decrement) {
          out.x = trial;
          accepted = true;
          break;
        }
        alpha *= 0.5;
      }
      if (!accepted) break;  // rounding floor of this centre: go on with a larger tau
    }
    if (out.x.norm() > 1e12) {
      out.outcome = barrier_outcome::unbounded;
      return out;
    }
    const double value = c.dot(out.x);
    if (value > 0 && 2.0 * count / tau <= relative_gap * value) {
      out.outcome = barrier_outcome::converged;
      break;
    }
    tau *= 10.0;
  }
  out.tau = tau;
  out.primal_magnitude.clear();
  for (const auto& g : gs) {
    const cone_point p = g * out.x;
    out.primal_magnitude.push_back(2.0 * p.norm() / (tau * (1.0 - p.squaredNorm())));
  }
  if (out.outcome != barrier_outcome::converged) out.outcome = barrier_outcome::unbounded;
  return out;
}

}  // namespace roeopt
