#include "solve/convex_dual.hpp"

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>

#include "core/constants.hpp"

namespace roeopt {
namespace {

// Numerically stable softplus and its derivatives for phi(s) = eps log(1 + exp((s - 1)/eps)).
struct softplus_terms {
  double value, first, second;
};
softplus_terms softplus(double s, double eps) {
  const double x = (s - 1.0) / eps;
  const double sp = x > 0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x));
  const double sig = x > 0 ? 1.0 / (1.0 + std::exp(-x)) : std::exp(x) / (1.0 + std::exp(x));
  return {eps * sp, sig, sig * (1.0 - sig) / eps};
}

// 5-point Gauss-Legendre on [a, b].
template <class F>
double gauss5(const F& f, double a, double b) {
  static constexpr double x[5] = {0.0, 0.5384693101056831, -0.5384693101056831, 0.9061798459386640,
                                  -0.9061798459386640};
  static constexpr double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                  0.2369268850561891, 0.2369268850561891};
  const double h = 0.5 * (b - a), m = 0.5 * (a + b);
  double s = 0;
  for (int i = 0; i < 5; ++i) s += w[i] * f(m + h * x[i]);
  return s * h;
}

}  // namespace

convex_companion::convex_companion(const transfer_problem& problem, int nodes_per_rev)
    : m_problem(problem), m_model(problem.chief), m_nx(problem.dimension), m_nu(problem.planar() ? 2 : 3) {
  m_d = problem.required_change().head(m_nx);
  const double period = constants::two_pi / m_model.mean_motion();
  int intervals = static_cast<int>(std::ceil(nodes_per_rev * problem.duration_s / period));
  intervals = std::max(intervals + (intervals % 2), 16);  // Simpson needs an even count
  const double h = problem.duration_s / intervals;
  m_t.resize(intervals + 1);
  m_w.resize(intervals + 1);
  m_m.resize(intervals + 1);
  for (int j = 0; j <= intervals; ++j) {
    m_t[j] = h * j;
    m_w[j] = (j == 0 || j == intervals) ? h / 3 : (j % 2 ? 4 * h / 3 : 2 * h / 3);
    m_m[j] = influence(m_t[j]).topLeftCorner(m_nx, m_nu);
  }
}

Eigen::Matrix<double, 6, 3> convex_companion::influence(double t_s) const {
  return m_model.final_influence(t_s, m_problem.duration_s);
}

double convex_companion::primer_magnitude(const vecx& nu, double t_s) const {
  return (influence(t_s).topLeftCorner(m_nx, m_nu).transpose() * nu).norm();
}

vec6 convex_companion::initial_costate(const vecx& nu) const {
  vec6 lambda_f = vec6::Zero();
  lambda_f.head(m_nx) = (m_problem.mass_kg / m_problem.exhaust_velocity_mps) * nu;
  return m_model.transition(m_problem.duration_s, 0.0).transpose() * lambda_f;
}

dual_solution convex_companion::maximize(double umax, double eps_start, double eps_end, const vecx* start) const {
  dual_solution out;
  const int nx = m_nx;
  vecx nu;
  if (start && start->size() == nx && start->allFinite()) {
    nu = *start;
  } else {
    // Minimum-energy adjoint nu = W^-1 d (W the controllability Gramian), scaled so
    // that the primer bound is exceeded a little at its peak: a burn structure to start from.
    matx gram = matx::Zero(nx, nx);
    for (std::size_t j = 0; j < m_t.size(); ++j) gram += m_w[j] * m_m[j] * m_m[j].transpose();
    nu = gram.ldlt().solve(m_d);
    double peak = 0;
    for (const auto& mj : m_m) peak = std::max(peak, (mj.transpose() * nu).norm());
    if (!(peak > 0) || !nu.allFinite()) {
      out.ok = m_d.isZero(0);
      out.nu = vecx::Zero(nx);
      return out;
    }
    nu *= 1.2 / peak;
  }

  auto evaluate = [&](const vecx& v, double eps, vecx* grad, matx* hess) {
    double integral = 0;
    if (grad) grad->setZero(nx);
    if (hess) hess->setZero(nx, nx);
    for (std::size_t j = 0; j < m_t.size(); ++j) {
      const vecx x = m_m[j].transpose() * v;
      const double s = x.norm();
      const auto sp = softplus(s, eps);
      integral += m_w[j] * sp.value;
      if (!grad || s == 0) continue;
      const vecx xh = x / s;
      *grad -= (umax * m_w[j] * sp.first) * (m_m[j] * xh);
      if (hess) {
        const matx inner = sp.second * xh * xh.transpose() +
                           (sp.first / s) * (matx::Identity(m_nu, m_nu) - xh * xh.transpose());
        *hess -= (umax * m_w[j]) * (m_m[j] * inner * m_m[j].transpose());
      }
    }
    if (grad) *grad += m_d;
    return v.dot(m_d) - umax * integral;
  };

  double eps = eps_start;
  vecx g;
  matx hmat;
  double mu_rel = 1e-10;
  while (true) {
    for (int it = 0; it < 60; ++it) {
      const double value = evaluate(nu, eps, &g, &hmat);
      ++out.newton_iterations;
      const matx neg_h = -hmat;
      const double scale = std::max(neg_h.trace() / nx, 1e-300);
      vecx step;
      double decrement = 0;
      bool stepped = false;
      for (int attempt = 0; attempt < 12 && !stepped; ++attempt) {
        Eigen::LDLT<matx> ldlt(neg_h + mu_rel * scale * matx::Identity(nx, nx));
        step = ldlt.solve(g);
        decrement = g.dot(step);
        if (!step.allFinite() || decrement < 0) {
          mu_rel *= 100;
          continue;
        }
        if (decrement <= 1e-15 * std::max(std::abs(value), 1e-9)) {
          stepped = true;
          step.setZero();
          break;
        }
        double t = 1.0;
        for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
          const vecx trial = nu + t * step;
          if (evaluate(trial, eps, nullptr, nullptr) >= value + 1e-4 * t * decrement) {
            nu = trial;
            stepped = true;
            break;
          }
        }
        if (!stepped) mu_rel *= 100;
        else if (t == 1.0) mu_rel = std::max(mu_rel * 0.1, 1e-14);
      }
      if (!stepped) break;
      out.value = value;
      if (step.isZero(0) || decrement <= 1e-14 * std::max(std::abs(value), 1e-9)) break;
    }
    if (eps <= eps_end) break;
    eps = std::max(eps / 5.0, eps_end);
  }
  out.nu = nu;
  out.ok = nu.allFinite();
  return out;
}

double convex_companion::exact_value(const vecx& nu, double umax) const {
  // integral of max(0, s(t) - 1), s = |M^T nu|: the sign of s - 1 is checked on a grid
  // four times finer than the quadrature nodes and each root refined by TOMS 748.
  auto excess = [&](double t) { return primer_magnitude(nu, t) - 1.0; };
  double integral = 0;
  const int sub = 4;
  for (std::size_t j = 0; j + 1 < m_t.size(); ++j) {
    for (int k = 0; k < sub; ++k) {
      const double a = m_t[j] + (m_t[j + 1] - m_t[j]) * k / sub;
      const double b = m_t[j] + (m_t[j + 1] - m_t[j]) * (k + 1) / sub;
      const double fa = excess(a), fb = excess(b);
      if (fa <= 0 && fb <= 0) continue;
      if (fa > 0 && fb > 0) {
        integral += gauss5(excess, a, b);
        continue;
      }
      boost::math::tools::eps_tolerance<double> tol(50);
      std::uintmax_t iters = 100;
      const auto r = boost::math::tools::toms748_solve(excess, a, b, fa, fb, tol, iters);
      const double root = 0.5 * (r.first + r.second);
      integral += fa > 0 ? gauss5(excess, a, root) : gauss5(excess, root, b);
    }
  }
  return nu.dot(m_d) - umax * integral;
}

double convex_companion::burn_primer_integral(const vecx& nu) const {
  double integral = 0;
  for (std::size_t j = 0; j < m_t.size(); ++j) {
    const double s = (m_m[j].transpose() * nu).norm();
    if (s > 1) integral += m_w[j] * s;
  }
  return integral;
}

double convex_companion::minimize_weighted_reach(const std::vector<double>& weights, vecx& nu) const {
  // min sum_j rho_j |M_j^T nu| subject to nu^T d = 1, rho_j = Simpson weight * w(t_j).
  // nu = nu_p + N z with N an orthonormal basis of d's complement; |x| is smoothed as
  // sqrt(|x|^2 + delta^2) with delta -> 1e-10 (|M^T nu| is of order one here).
  const int nx = m_nx;
  const double dd = m_d.squaredNorm();
  const vecx nu_p = m_d / dd;
  Eigen::HouseholderQR<matx> qr(m_d);
  const matx basis = matx(qr.householderQ()).rightCols(nx - 1);
  vecx z = basis.transpose() * (nu - nu_p);
  auto objective = [&](const vecx& zz, double delta, vecx* grad, matx* hess) {
    const vecx v = nu_p + basis * zz;
    double f = 0;
    vecx gx = vecx::Zero(nx);
    matx hx = matx::Zero(nx, nx);
    for (std::size_t j = 0; j < m_t.size(); ++j) {
      const vecx x = m_m[j].transpose() * v;
      const double r = std::sqrt(x.squaredNorm() + delta * delta);
      const double rho = m_w[j] * weights[j];
      f += rho * r;
      if (grad) gx += rho * (m_m[j] * x) / r;
      if (hess)
        hx += rho * (m_m[j] * ((matx::Identity(m_nu, m_nu) - x * x.transpose() / (r * r)) / r) * m_m[j].transpose());
    }
    if (grad) *grad = basis.transpose() * gx;
    if (hess) *hess = basis.transpose() * hx * basis;
    return f;
  };
  for (double delta = 1e-3; delta >= 1e-10; delta *= 0.1) {
    for (int it = 0; it < 50; ++it) {
      vecx g;
      matx h;
      const double f = objective(z, delta, &g, &h);
      const matx hreg = h + 1e-14 * std::max(h.trace(), 1e-300) * matx::Identity(nx - 1, nx - 1);
      const vecx step = -hreg.ldlt().solve(g);
      const double decrement = -g.dot(step);
      if (!step.allFinite() || decrement <= 1e-16 * f) break;
      double t = 1;
      bool moved = false;
      for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
        const vecx trial = z + t * step;
        if (objective(trial, delta, nullptr, nullptr) <= f - 1e-4 * t * decrement) {
          z = trial;
          moved = true;
          break;
        }
      }
      if (!moved) break;
    }
  }
  nu = nu_p + basis * z;
  double f = 0;
  for (std::size_t j = 0; j < m_t.size(); ++j) f += m_w[j] * weights[j] * (m_m[j].transpose() * nu).norm();
  return f;
}

min_thrust_solution convex_companion::minimum_thrust(const vecx* start) const {
  min_thrust_solution out;
  if (m_d.isZero(0)) {  // the free drift: reached with no thrust at all
    out.ok = true;
    out.nu = vecx::Zero(m_nx);
    return out;
  }
  vecx nu;
  if (start && start->size() == m_nx && start->allFinite() && std::abs(start->dot(m_d) - 1.0) < 0.5) {
    nu = *start / start->dot(m_d);
  } else {
    matx gram = matx::Zero(m_nx, m_nx);
    for (std::size_t j = 0; j < m_t.size(); ++j) gram += m_w[j] * m_m[j] * m_m[j].transpose();
    nu = gram.ldlt().solve(m_d);
    nu /= nu.dot(m_d);
  }
  const double m0 = m_problem.mass_kg, c = m_problem.exhaust_velocity_mps;
  std::vector<double> weights(m_t.size(), 1.0);
  const double j_const = minimize_weighted_reach(weights, nu);
  out.constant_mass_thrust_N = m0 / j_const;
  // With the thrust always on, m(t) = m0 - T t / c and the reach condition is
  // T J(T) >= m0 with J(T) = min integral |M^T nu| / (1 - T t / (c m0)) dt: a fixed point
  // that converges in a few passes because the propellant is a tiny fraction of m0.
  double thrust = out.constant_mass_thrust_N;
  for (int pass = 0; pass < 20; ++pass) {
    for (std::size_t j = 0; j < m_t.size(); ++j) {
      const double remaining = 1.0 - thrust * m_t[j] / (c * m0);
      weights[j] = remaining > 0 ? 1.0 / remaining : 1e300;
    }
    const double next = m0 / minimize_weighted_reach(weights, nu);
    const bool done = std::abs(next - thrust) <= 1e-14 * thrust;
    thrust = next;
    if (done) break;
  }
  out.thrust_N = thrust;
  out.nu = nu;
  out.ok = std::isfinite(thrust) && thrust > 0;
  return out;
}

}  // namespace roeopt
