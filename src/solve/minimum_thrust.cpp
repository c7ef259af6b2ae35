// The minimum thrust of the convex companion (model.md sec. 6 feasibility): the reach
// integral's minimiser, its fixed point in the thrust, the bracket that proves it, and
// the feasibility decision of solve() it gives (method.md, step 1).
#include "solve/convex_dual.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "solve/leading_solve.hpp"
#include "solve/solve_steps.hpp"

namespace roeopt {

double convex_companion::minimize_weighted_reach(const std::vector<double>& weights, double delta_start,
                                                 vec6& nu) const {
  // min sum_j rho_j |M_j^T nu| subject to nu^T d = 1, rho_j = Simpson weight * w(t_j).
  // nu = nu_p + N z with N an orthonormal basis of d's complement (within the problem's
  // dimensions); |x| is smoothed as sqrt(|x|^2 + delta^2) with delta -> 1e-10 (|M^T nu|
  // is of order one at the optimum).
  const quadrature& q = *m_reach;
  const int nx = m_nx;
  const vec6 nu_p = m_d6 / m_d6.squaredNorm();
  Eigen::HouseholderQR<matx> qr(m_d);
  mat6 basis = mat6::Zero();  // columns 0..nx-2 span d's complement
  basis.topLeftCorner(nx, nx - 1) = matx(qr.householderQ()).rightCols(nx - 1);
  vec6 z = basis.transpose() * (nu - nu_p);
  auto objective = [&](const vec6& zz, double delta, vec6* grad, mat6* hess) {
    const vec6 v = nu_p + basis * zz;
    double f = 0;
    vec6 gx = vec6::Zero();
    mat6 hx = mat6::Zero();
    for (std::size_t j = 0; j < q.t.size(); ++j) {
      const vec3 x = q.m[j].transpose() * v;
      const double r = std::sqrt(x.squaredNorm() + delta * delta);
      const double rho = q.w[j] * weights[j];
      f += rho * r;
      if (!grad && !hess) continue;
      const vec6 mx = q.m[j] * x;
      if (grad) gx += (rho / r) * mx;
      // rho M (I - x x^T / r^2) M^T / r
      if (hess) hx += (rho / r) * q.gram[j] - (rho / (r * r * r)) * (mx * mx.transpose());
    }
    if (grad) *grad = basis.transpose() * gx;
    if (hess) *hess = basis.transpose() * hx * basis;
    return f;
  };
  for (double delta = delta_start; delta >= 1e-10; delta *= 0.1) {
    for (int it = 0; it < 50; ++it) {
      vec6 g;
      mat6 h;
      const double f = objective(z, delta, &g, &h);
      const int k = nx - 1;
      const mat6 hreg = h + 1e-14 * std::max(h.topLeftCorner(k, k).trace(), 1e-300) * mat6::Identity();
      const vec6 step = -solve_leading(hreg, g, k);
      const double decrement = -g.dot(step);
      if (!step.allFinite() || decrement <= 1e-16 * f) break;
      double t = 1;
      bool moved = false;
      for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
        const vec6 trial = z + t * step;
        if (objective(trial, delta, nullptr, nullptr) <= f - 1e-4 * t * decrement) {
          z = trial;
          moved = true;
          break;
        }
      }
      if (!moved || decrement <= 1e-14 * f) break;
    }
  }
  nu = nu_p + basis * z;
  return weighted_reach(weights, nu);
}

double convex_companion::weighted_reach(const std::vector<double>& weights, const vec6& nu) const {
  const quadrature& q = *m_reach;
  double f = 0;
  for (std::size_t j = 0; j < q.t.size(); ++j) f += q.w[j] * weights[j] * (q.m[j].transpose() * nu).norm();
  return f;
}

vec6 convex_companion::reach_start(const vecx* start, bool& warm) const {
  const quadrature& q = *m_reach;
  // Start from the Gramian solution W^-1 d scaled to nu^T d = 1, or from a neighbour's
  // minimiser when that is better on the objective: a neighbour's direction can be
  // nearly orthogonal to this d, and scaled to nu^T d = 1 it would start far away.
  vec6 nu = gramian_adjoint(q);
  nu /= nu.dot(m_d6);
  auto reach_integral = [&](const vec6& v) {
    double f = 0;
    for (std::size_t j = 0; j < q.t.size(); ++j) f += q.w[j] * (q.m[j].transpose() * v).norm();
    return f;
  };
  warm = false;
  if (start && start->size() == m_nx && start->allFinite() && start->dot(m_d) > 0) {
    vec6 from_start = vec6::Zero();
    from_start.head(m_nx) = *start / start->dot(m_d);
    if (reach_integral(from_start) < reach_integral(nu)) {
      nu = from_start;
      warm = true;
    }
  }
  return nu;
}

void convex_companion::set_always_on_weights(double thrust_N, std::vector<double>& weights) const {
  const quadrature& q = *m_reach;
  const double m0 = m_problem.mass_kg, c = m_problem.exhaust_velocity_mps;
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    const double remaining = 1.0 - thrust_N * q.used[j] / (c * m0);
    weights[j] = remaining > 0 ? 1.0 / remaining : 1e300;
  }
}

min_thrust_solution convex_companion::minimum_thrust(const vecx* start) const {
  min_thrust_solution out;
  if (m_d.isZero(0)) {  // the free drift: reached with no thrust at all
    out.ok = true;
    out.nu = vecx::Zero(m_nx);
    return out;
  }
  const quadrature& q = *m_reach;
  bool warm_started = false;
  vec6 nu = reach_start(start, warm_started);
  const double m0 = m_problem.mass_kg;
  std::vector<double> weights(q.t.size(), 1.0);
  // With the thrust always on, m(t) = m0 - T t / c and the reach condition is
  // T J(T) >= m0 with J(T) = min integral |M^T nu| / (1 - T t / (c m0)) dt: a fixed point
  // that converges in a few passes because the propellant is a tiny fraction of m0.
  // Cold, it starts from the constant-mass minimum m0 u_min (model.md sec. 6); warm,
  // from the neighbour's direction as it stands, and the first pass does the rest.
  double thrust;
  if (warm_started) {
    thrust = m0 / weighted_reach(weights, nu);  // the weights are all 1 here
  } else {
    out.constant_mass_thrust_N = m0 / minimize_weighted_reach(weights, 1e-3, nu);
    thrust = out.constant_mass_thrust_N;
  }
  // The fixed point in T for nu as it stands first, a pass over the nodes each: nu is
  // a minimiser, so its error moves J only at second order, and the first Newton pass
  // below then starts from weights within ~1e-8 of the final ones instead of ~1e-4
  // (the propellant fraction). That saves one of the three Newton passes a solve took.
  for (int pass = 0; pass < 5; ++pass) {
    set_always_on_weights(thrust, weights);
    const double next = m0 / weighted_reach(weights, nu);
    const bool settled = std::abs(next - thrust) <= 1e-13 * thrust;
    thrust = next;
    if (settled || !std::isfinite(thrust)) break;
  }
  for (int pass = 0; pass < 20; ++pass) {
    set_always_on_weights(thrust, weights);
    // The weights move by ~1e-5 between passes, and a neighbour's minimiser is close:
    // Newton at the final smoothing suffices (a warm first pass from 1e-8 instead gave
    // the same min_thrust_N to 3e-15 on sweeps/rephasing-map.yaml, 3 % more instructions).
    const double next = m0 / minimize_weighted_reach(weights, 1e-10, nu);
    // 1e-10 relative is below the quadrature error of the reach integral itself.
    const bool done = std::abs(next - thrust) <= 1e-10 * thrust;
    thrust = next;
    if (done) break;
  }
  out.thrust_N = thrust;
  out.nu = nu.head(m_nx);
  out.ok = std::isfinite(thrust) && thrust > 0;
  if (out.ok) {
    double estimate_N = NAN;
    out.bracket_N = reach_bracket(nu, thrust, estimate_N);
    // The fixed point of T = m0 / h_nu(T) on the reach nodes for this nu, settled to
    // rounding where the passes above stop at 1e-10: the same estimate, sharper.
    if (std::isfinite(estimate_N)) out.thrust_N = estimate_N;
  }
  return out;
}

std::array<double, 2> convex_companion::reach_bracket(const vec6& nu_in, double thrust_N, double& estimate_N) const {
  // On the reach quadrature's nodes, T is feasible iff T rho(T) >= m0, rho(T) = max{r :
  // r d in R(T)}, R(T) = {sum_j w_j M_j u_j : |u_j| <= a_j} with a_j = 1/(1 - T t_j/(c m0))
  // (the always-on mass, in units of T/m0), and rho(T) = min over nu^T d = 1 of
  // h(nu) = sum_j w_j a_j |M_j^T nu| (gauge duality); T rho(T) increases with T.
  const double m0 = m_problem.mass_kg, c = m_problem.exhaust_velocity_mps;
  std::array<double, 2> bracket{NAN, NAN};
  const double nu_d = nu_in.dot(m_d6);
  if (!(nu_d > 0) || !(thrust_N * available_time_s() < c * m0)) return bracket;
  const vec6 nu = nu_in / nu_d;
  const double simpson_lo = reach_infeasible_below(nu, thrust_N);
  // The lower end proven on the exact integral (reach_proven_infeasible_below): the
  // Simpson nodes' fixed point above errs by Simpson's error, of either sign (1e-10 of
  // the thrust on the thesis rendezvous, up to 1.3e-6 on random problems). Where it
  // errs low, the proven end lies above it (1.2e-11 relative on random problem 44 of
  // roeopt_bench_random's seed 2): the estimate and the upper end's search then start
  // from the proven end.
  bracket[0] = reach_proven_infeasible_below(nu, simpson_lo);
  estimate_N = std::isfinite(bracket[0]) ? std::max(simpson_lo, bracket[0]) : simpson_lo;
  bracket[1] = reach_feasible_above(nu, estimate_N);  // >= estimate_N, or NaN
  return bracket;
}

double convex_companion::always_on_weight(double thrust_N, std::size_t j) const {
  const quadrature& q = *m_reach;
  const double m0 = m_problem.mass_kg, c = m_problem.exhaust_velocity_mps;
  return 1.0 / (1.0 - thrust_N * q.used[j] / (c * m0));
}

double convex_companion::reach_infeasible_below(const vec6& nu, double thrust_N) const {
  const quadrature& q = *m_reach;
  const double m0 = m_problem.mass_kg;
  // Lower: any nu bounds rho(T) <= h(nu), so T h_nu(T) < m0 makes T infeasible. T_lo is
  // the fixed point of T = m0 / h_nu(T), taken where T h_nu(T) <= m0 holds: every
  // thrust below it is then infeasible.
  const auto support = [&](double t_N) {
    double h = 0;
    for (std::size_t j = 0; j < q.t.size(); ++j)
      h += q.w[j] * always_on_weight(t_N, j) * (q.m[j].transpose() * nu).norm();
    return h;
  };
  double lo = thrust_N;
  for (int pass = 0; pass < 20; ++pass) {
    const double next = m0 / support(lo);
    const bool settled = std::abs(next - lo) <= 4 * std::numeric_limits<double>::epsilon() * lo;
    lo = next;
    if (settled) break;
  }
  if (const double h = support(lo); lo * h > m0) lo = m0 / h;  // then below: T h(T) increases with T
  return lo;
}

double convex_companion::reach_proven_infeasible_below(const vec6& nu, double thrust_N) const {
  // T h(T) increases with T, so T h+(T) <= m0 at one T proves every thrust below it
  // infeasible (h <= h+). The fixed point of T = m0 / h+(T) from the Simpson one: h
  // moves with T only through the propellant fraction, so two passes settle it; the
  // last step only ever lowers T, until the inequality holds.
  // The passes share one nu, so one memo of its thrust-independent terms (support_memo:
  // the same bounds as without it).
  const double m0 = m_problem.mass_kg;
  support_memo memo;
  double lo = thrust_N;
  for (int pass = 0; pass < 3; ++pass) {
    const double h = reach_support_upper_bound(nu, lo, &memo);
    if (!std::isfinite(h)) return NAN;
    const double next = m0 / h;
    const bool settled = std::abs(next - lo) <= 1e-14 * lo;
    lo = next;
    if (settled) break;
  }
  for (int pass = 0; pass < 5; ++pass) {
    const double h = reach_support_upper_bound(nu, lo, &memo);
    if (!std::isfinite(h)) return NAN;
    if (lo * h <= m0) return lo;
    lo = std::min(lo, m0 / h) * (1 - 4 * std::numeric_limits<double>::epsilon());
  }
  return NAN;
}

double convex_companion::reach_ratio(const std::vector<vec3>& primer_direction, double t_N, double& used) const {
  const quadrature& q = *m_reach;
  const int nx = m_nx;
  vec6 g = vec6::Zero();
  mat6 v = mat6::Zero();
  // M_j y_ij = (M_j M_j^T) e_i and |y_ij|^2 = (M_j M_j^T)_ii: from the stored Gramians.
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    const double wa = q.w[j] * always_on_weight(t_N, j);
    g += wa * (q.m[j] * primer_direction[j]);
    for (int i = 0; i < nx; ++i) v.col(i) += (wa * q.inverse_row_norms[j](i)) * q.gram[j].col(i);
  }
  const vecx d = m_d6.head(nx);
  const matx across = matx::Identity(nx, nx) - d * d.transpose() / d.squaredNorm();
  // beta only where g is off the ray by more than rounding; across V has rank nx - 1 at
  // most (it maps into d's complement), and the SVD's threshold keeps its rounding-level
  // singular value (1e-16 of the largest) from amplifying what it solves for. Kept only
  // if it helps. (A complete orthogonal decomposition left 2.6e-11 of g off the ray on
  // one of the 200 random problems of the cross-check; the SVD leaves 1e-16 on all.)
  vecx beta = vecx::Zero(nx);
  const double g_off = (across * g.head(nx)).norm();
  if (g_off > 1e-14 * g.head(nx).norm()) {
    Eigen::JacobiSVD<matx> svd(across * v.topLeftCorner(nx, nx), Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-10);
    const vecx solved = svd.solve(-across * g.head(nx));
    if (solved.allFinite() && (across * (g.head(nx) + v.topLeftCorner(nx, nx) * solved)).norm() < g_off) beta = solved;
  }
  const vecx image = g.head(nx) + v.topLeftCorner(nx, nx) * beta;
  const double beta_norm = beta.lpNorm<1>();
  // Off the ray by 1e-12 of its length at most (1e-8 m of a 10-km change): rounding
  // level; more means neither g nor the correction is on it.
  if ((across * image).norm() > 1e-12 * image.norm()) return NAN;
  used = 0;
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    // u_j = z_j + M_j^T (sum_i beta_i e_i / |y_ij|): one product.
    vec6 scaled = vec6::Zero();
    scaled.head(nx) = beta.cwiseProduct(q.inverse_row_norms[j].head(nx));
    const vec3 u = primer_direction[j] + q.m[j].transpose() * scaled;
    used += q.w[j] * u.norm() / (1 + beta_norm);
  }
  return image.dot(d) / d.squaredNorm() / (1 + beta_norm);
}

double convex_companion::reach_feasible_above(const vec6& nu, double lo) const {
  const quadrature& q = *m_reach;
  const double m0 = m_problem.mass_kg, c = m_problem.exhaust_velocity_mps;
  // Upper: a control that reaches d. u_j = a_j (z_j + sum_i beta_i y^_ij) / (1 + |beta|_1)
  // with z_j = x_j / sqrt(|x_j|^2 + delta^2), x_j = M_j^T nu (full thrust along the primer
  // where it is not small, less where it nearly vanishes: the smoothed minimiser's
  // gradient, which is parallel to d), y_ij = M_j^T e_i, and beta cancelling what is left
  // across d: its image is r d with r = gamma / (1 + |beta|_1), a point of R(T) on the ray
  // of d. `used` returns sum_j w_j |u_j| / a_j, the time-integral of the throttle.
  const double delta = 1e-10;  // the minimiser's last smoothing (minimize_weighted_reach)
  // z_j, which does not depend on the thrust: once for every attempt below.
  std::vector<vec3> primer_direction(q.t.size());
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    const vec3 x = q.m[j].transpose() * nu;
    primer_direction[j] = x / std::sqrt(x.squaredNorm() + delta * delta);
  }
  // Scaled by s <= 1 to land on d exactly, the control throttles to sigma_j = s |u_j| m/m0
  // of T. It is heavier than on the always-on profile (m >= m_on) by the propellant it
  // has not burnt, (T/c) integral (1 - sigma) <= (T/c) (tf - s used) since sigma_j >=
  // s |u_j| / a_j; so sigma <= s (1 + T (tf - s used) / (c m_on(tf))), and the flight is
  // possible when that is <= 1 for the s it needs: s <= s_max, the fixed point below.
  double hi = lo;
  for (int attempt = 0; attempt < 10; ++attempt) {
    double used = 0;
    const double ratio = reach_ratio(primer_direction, hi, used);
    if (!(ratio > 0)) return NAN;
    const double s_needed = m0 / (hi * ratio);
    // (With nu: the always-on profile burns the integral of nu, available_time_s().)
    const double available = available_time_s();
    const double end_mass = m0 - hi * available / c;
    double s_max = 1;
    for (int k = 0; k < 30; ++k) s_max = 1 / (1 + hi * (available - s_max * used) / (c * end_mass));
    if (s_needed <= s_max) return hi;
    hi *= (s_needed / s_max) * (1 + 1e-14);
  }
  return NAN;
}

namespace solve_steps {

// Step 1's decision (solve_steps.hpp), from the bracket above.
bool decided_by_reach(const transfer_problem& problem, const min_thrust_solution& reach, solve_result& r) {
  // The decision is the bracket's where it has one: below it proven infeasible, inside
  // it undecided (at the reach limit), above it proven feasible.
  const auto [proven_below_N, proven_above_N] = reach.bracket_N;
  const bool bracketed = std::isfinite(proven_below_N) && std::isfinite(proven_above_N);
  const double infeasible_below_N = bracketed ? proven_below_N : reach.thrust_N;
  if (problem.thrust_N >= infeasible_below_N &&
      problem.thrust_N <= std::max(reach.thrust_N * (1 + 1e-9), bracketed ? proven_above_N : 0.0)) {
    // Exactly at the reach limit only full thrust throughout reaches the target, and the
    // costates are degenerate (lambda_m/c -> 0 against |p|/m): report it, do not shoot.
    std::ostringstream msg;
    msg.precision(12);
    msg << "at the reach limit: thrust " << problem.thrust_N << " N is within 1e-9 of the minimum thrust "
        << reach.thrust_N << " N";
    if (bracketed)
      msg << ", or inside the bracket [" << proven_below_N << ", " << proven_above_N << "] N that holds it";
    msg << "; only full thrust throughout reaches the target and the indirect solve is degenerate";
    r.status = solve_status::failed;
    r.termination = termination_type::reach_limit;
    r.message = msg.str();
    return true;
  }
  if (problem.thrust_N < infeasible_below_N) {
    std::ostringstream msg;
    msg.precision(6);
    msg << "infeasible: thrust " << problem.thrust_N << " N is below the minimum thrust " << reach.thrust_N
        << " N that reaches this target in " << problem.duration_s << " s";
    r.status = solve_status::infeasible;
    r.termination = termination_type::infeasible;
    r.message = msg.str();
    return true;
  }
  return false;
}

}  // namespace solve_steps

}  // namespace roeopt
