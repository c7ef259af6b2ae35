// The convex companion (convex_dual.hpp): its quadratures and the smoothed dual that
// gives the initial guess (method.md, step 2). Its certificate integrals are in
// certificate.cpp, its minimum thrust in minimum_thrust.cpp.
#include "solve/convex_dual.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/constants.hpp"
#include "solve/leading_solve.hpp"
#include "solve/smoothed_newton.hpp"

namespace roeopt {
namespace {

constexpr int reach_nodes_per_rev = 256;  // Simpson on a smooth integrand: error ~1e-10 relative

}  // namespace

convex_companion::convex_companion(const transfer_problem& problem, int nodes_per_rev)
    : m_problem(problem), m_model(problem.planner()), m_nx(problem.dimension), m_nu(problem.planar() ? 2 : 3) {
  m_d6 = vec6::Zero();
  m_d6.head(m_nx) = problem.required_change().head(m_nx);
  m_d = m_d6.head(m_nx);
  m_dual = make_quadrature(nodes_per_rev, false);
  m_reach = make_quadrature(reach_nodes_per_rev, true);
}

namespace {

// The quadratures' cache key: everything the planner model depends on (its kind, the
// chief's mean elements, the duration, the reference ROE, the dimension) and the rule.
struct quadrature_key {
  planner_model_kind kind;
  double n, theta0, e, i, omega, duration;
  int nodes, nx;
  bool gram;
  vec6 reference;
  bool operator==(const quadrature_key& o) const {
    return kind == o.kind && n == o.n && theta0 == o.theta0 && e == o.e && i == o.i && omega == o.omega &&
           duration == o.duration && nodes == o.nodes && nx == o.nx && gram == o.gram && reference == o.reference;
  }
};

quadrature_key key_of(const transfer_problem& problem, int nodes_per_rev, int nx, bool with_gram) {
  const chief_orbit& chief = problem.chief;
  return {problem.model,
          chief.mean_motion_rad_s,
          chief.theta0_rad,
          chief.eccentricity,
          chief.inclination_rad,
          chief.arg_perigee_rad,
          problem.duration_s,
          nodes_per_rev,
          nx,
          with_gram,
          problem.planner_reference_roe_m()};
}

}  // namespace

std::shared_ptr<const convex_companion::quadrature> convex_companion::make_quadrature(int nodes_per_rev,
                                                                                      bool with_gram) const {
  struct cache_entry {
    quadrature_key key;
    std::shared_ptr<const quadrature> value;
  };
  if (m_problem.thrust_restricted()) return make_restricted_quadrature(nodes_per_rev, with_gram);
  thread_local std::vector<cache_entry> cache;
  const quadrature_key key = key_of(m_problem, nodes_per_rev, m_nx, with_gram);
  for (const auto& e : cache)
    if (e.key == key) return e.value;
  auto built = std::make_shared<quadrature>();
  quadrature& q = *built;
  const double period = constants::two_pi / m_model->mean_motion();
  int intervals = static_cast<int>(std::ceil(nodes_per_rev * m_problem.duration_s / period));
  intervals = std::max(intervals + (intervals % 2), 16);  // Simpson needs an even count
  const double h = m_problem.duration_s / intervals;
  q.t.resize(intervals + 1);
  q.w.resize(intervals + 1);
  q.m.resize(intervals + 1);
  for (int j = 0; j <= intervals; ++j) {
    q.t[j] = h * j;
    q.w[j] = (j == 0 || j == intervals) ? h / 3 : (j % 2 ? 4 * h / 3 : 2 * h / 3);
    q.m[j] = influence(q.t[j]);
    q.used.push_back(q.t[j]);
    if (with_gram) {
      q.gram.push_back(q.m[j] * q.m[j].transpose());
      vec6 inverse = vec6::Zero();
      for (int i = 0; i < 6; ++i)
        if (q.gram.back()(i, i) > 0) inverse(i) = 1 / std::sqrt(q.gram.back()(i, i));
      q.inverse_row_norms.push_back(inverse);
    }
  }
  if (cache.size() >= 4) cache.erase(cache.begin());
  cache.push_back({key, built});
  return built;
}

namespace {

// The same nu, piece by piece (the restricted quadrature's cache key).
bool same_availability(const thrust_availability& a, const thrust_availability& b) {
  if (&a == &b) return true;
  if (a.duration_s() != b.duration_s() || a.pieces().size() != b.pieces().size()) return false;
  for (std::size_t i = 0; i < a.pieces().size(); ++i) {
    const auto &p = a.pieces()[i], &q = b.pieces()[i];
    if (p.t0_s != q.t0_s || p.t1_s != q.t1_s || p.kind != q.kind || p.legendre != q.legendre) return false;
  }
  return true;
}

}  // namespace

std::shared_ptr<const convex_companion::quadrature> convex_companion::make_restricted_quadrature(int nodes_per_rev,
                                                                                                 bool with_gram) const {
  // Keyed as make_quadrature's, and by nu: the solves of a sweep that share a chief and a
  // shadow, and every solve of a refinement, build it once. A sweep over a shadow's axis
  // (RAAN, epoch) meets each shadow again at its next thrust only after every other
  // shadow of the axis, so the cache keeps up to restricted_cache_nodes nodes (about
  // 500 B a node with its Gramian: 16 MB a thread at most), the oldest entries evicted first.
  struct cache_entry {
    quadrature_key key;
    std::shared_ptr<const thrust_availability> nu;
    std::shared_ptr<const quadrature> value;
  };
  thread_local std::vector<cache_entry> cache;
  const quadrature_key key = key_of(m_problem, nodes_per_rev, m_nx, with_gram);
  for (const auto& e : cache)
    if (e.key == key && same_availability(*e.nu, *m_problem.availability)) return e.value;
  auto built = std::make_shared<quadrature>();
  quadrature& q = *built;
  const thrust_availability& nu = *m_problem.availability;
  const double period = constants::two_pi / m_model->mean_motion();
  // Spans where nu > 0 and is smooth: each full piece, and each run of consecutive partial
  // pieces (a penumbra, continuous across its fitted pieces), none where nu = 0.
  std::vector<std::array<double, 2>> spans;
  bool last_partial = false;
  for (const auto& piece : nu.pieces()) {
    const bool partial = piece.kind == thrust_availability::level::partial;
    if (piece.kind == thrust_availability::level::none) {
      last_partial = false;
      continue;
    }
    if (partial && last_partial)
      spans.back()[1] = piece.t1_s;
    else
      spans.push_back({piece.t0_s, piece.t1_s});
    last_partial = partial;
  }
  // Simpson on a span: as many intervals per revolution as the plain rule, at least 4
  // (a penumbra of a few seconds), even.
  const auto intervals_on = [&](double length) {
    const int intervals = static_cast<int>(std::ceil(nodes_per_rev * length / period));
    return std::max(intervals + (intervals % 2), 4);
  };
  // Reserved whole: the table stays cached, so no slack of a vector's growth with it.
  std::size_t total = 0;
  for (const auto& span : spans)
    if (span[1] - span[0] > 0) total += static_cast<std::size_t>(intervals_on(span[1] - span[0]) + 1);
  q.t.reserve(total);
  q.w.reserve(total);
  q.used.reserve(total);
  q.m.reserve(total);
  if (with_gram) {
    q.gram.reserve(total);
    q.inverse_row_norms.reserve(total);
  }
  for (const auto& span : spans) {
    const double length = span[1] - span[0];
    if (!(length > 0)) continue;
    const int intervals = intervals_on(length);
    const double h = length / intervals;
    for (int j = 0; j <= intervals; ++j) {
      const double t = j == intervals ? span[1] : span[0] + h * j;
      const double simpson = (j == 0 || j == intervals) ? h / 3 : (j % 2 ? 4 * h / 3 : 2 * h / 3);
      q.t.push_back(t);
      // nu at an end is the span's own (an end on an edge belongs to both neighbours).
      const double available =
          nu.pieces()[nu.piece_index(std::clamp(t, span[0] + 0.5 * h * 1e-9, span[1] - 0.5 * h * 1e-9))].value(t);
      q.w.push_back(simpson * available);
      q.used.push_back(nu.integral(0.0, t));
      q.m.push_back(influence(t));
      if (with_gram) {
        q.gram.push_back(q.m.back() * q.m.back().transpose());
        vec6 inverse = vec6::Zero();
        for (int i = 0; i < 6; ++i)
          if (q.gram.back()(i, i) > 0) inverse(i) = 1 / std::sqrt(q.gram.back()(i, i));
        q.inverse_row_norms.push_back(inverse);
      }
    }
  }
  constexpr std::size_t restricted_cache_nodes = 32768;
  std::size_t nodes = q.t.size();
  for (const auto& e : cache) nodes += e.value->t.size();
  while (!cache.empty() && nodes > restricted_cache_nodes) {
    nodes -= cache.front().value->t.size();
    cache.erase(cache.begin());
  }
  cache.push_back({key, m_problem.availability, built});
  return built;
}

double convex_companion::available_time_s() const {
  return m_problem.thrust_restricted() ? m_problem.availability->integral(0.0, m_problem.duration_s)
                                       : m_problem.duration_s;
}

mat63 convex_companion::influence(double t_s) const {
  mat63 m = m_model->final_influence(t_s, m_problem.duration_s);
  if (m_nx < 6) {
    m.bottomRows(6 - m_nx).setZero();
    m.rightCols(3 - m_nu).setZero();
  }
  return m;
}

vec6 convex_companion::initial_costate(const vecx& nu) const {
  vec6 lambda_f = vec6::Zero();
  lambda_f.head(m_nx) = (m_problem.mass_kg / m_problem.exhaust_velocity_mps) * nu;
  return m_model->transition(m_problem.duration_s, 0.0).transpose() * lambda_f;
}

vec6 convex_companion::gramian_adjoint(const quadrature& q) const {
  mat6 gram = mat6::Zero();
  for (std::size_t j = 0; j < q.t.size(); ++j) gram += q.w[j] * q.m[j] * q.m[j].transpose();
  return solve_leading(gram, m_d6, m_nx);
}

double convex_companion::smoothed_dual(const vec6& v, double umax, double width, vec6* grad, mat6* hess) const {
  const quadrature& q = *m_dual;
  double integral = 0;
  if (grad) grad->setZero();
  if (hess) hess->setZero();
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    const vec3 x = q.m[j].transpose() * v;
    const double s = x.norm();
    // phi(s) = width log(1 + exp((s - 1) / width)), the smoothed max(0, s - 1).
    const auto sp = softplus(s - 1.0, width);
    integral += q.w[j] * sp.value;
    if (!grad || s == 0 || sp.first == 0) continue;
    const vec3 xh = x / s;
    const vec6 mx = q.m[j] * xh;
    *grad -= (umax * q.w[j] * sp.first) * mx;
    if (hess) {
      // M [phi'' xh xh^T + phi'/s (I - xh xh^T)] M^T
      const Eigen::Matrix3d inner =
          (sp.first / s) * Eigen::Matrix3d::Identity() + (sp.second - sp.first / s) * xh * xh.transpose();
      *hess -= (umax * q.w[j]) * (q.m[j] * inner * q.m[j].transpose());
    }
  }
  if (grad) *grad += m_d6;
  return v.dot(m_d6) - umax * integral;
}

dual_solution convex_companion::maximize(double umax, double width_start, double width_end, const vecx* start) const {
  dual_solution out;
  const quadrature& q = *m_dual;
  const int nx = m_nx;
  vec6 nu = vec6::Zero();
  if (start && start->size() == nx && start->allFinite()) {
    nu.head(nx) = *start;
  } else {
    // The minimum-energy adjoint, scaled so that the primer bound is exceeded a little
    // at its peak: a burn structure to start from.
    nu = gramian_adjoint(q);
    double peak = 0;
    for (const auto& mj : q.m) peak = std::max(peak, (mj.transpose() * nu).norm());
    if (!(peak > 0) || !nu.allFinite()) {
      out.ok = m_d.isZero(0);
      out.nu = vecx::Zero(nx);
      return out;
    }
    nu *= 1.2 / peak;
  }

  // Newton on -D_width (convex), regularised relative to the mean of its Hessian's
  // leading diagonal, the regularisation carried from width to width; at each width at
  // most 60 iterations, stationary at a decrement of 1e-15 of |D| (at least 1e-9), done
  // after a step whose decrement was 1e-13 of it.
  smoothed_newton_settings settings;
  settings.max_iterations = 60;
  settings.stationary_decrement = 1e-15;
  settings.converged_decrement = 1e-13;
  settings.value_floor = 1e-9;
  smoothed_newton_state state;
  state.mu = 1e-10;
  const auto step_of = [nx](const vec6& g, const mat6& h, double mu) -> vec6 {
    const double scale = std::max(h.topLeftCorner(nx, nx).trace() / nx, 1e-300);
    return solve_leading(h + mu * scale * mat6::Identity(), -g, nx);
  };
  double width = width_start;
  while (true) {
    const auto negative_dual = [&](const vec6& v, vec6* grad, mat6* hess) {
      const double value = smoothed_dual(v, umax, width, grad, hess);
      if (grad) *grad = -*grad;
      if (hess) *hess = -*hess;
      return -value;
    };
    minimise_smoothed<vec6, mat6>(nu, negative_dual, step_of, settings, state);
    if (width <= width_end) break;
    width = std::max(width / 10.0, width_end);
  }
  out.newton_iterations = state.evaluations;
  out.value = -state.value;
  out.nu = nu.head(nx);
  out.ok = nu.allFinite();
  return out;
}

double convex_companion::burn_primer_integral(const vecx& nu_in) const {
  vec6 nu = vec6::Zero();
  nu.head(m_nx) = nu_in;
  double integral = 0;
  const quadrature& q = *m_dual;
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    const double s = (q.m[j].transpose() * nu).norm();
    if (s > 1) integral += q.w[j] * s;
  }
  return integral;
}

int convex_companion::shortest_burn_nodes(const vecx& nu_in) const {
  vec6 nu = vec6::Zero();
  nu.head(m_nx) = nu_in;
  const quadrature& q = *m_dual;
  int shortest = std::numeric_limits<int>::max(), run = 0;
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    if ((q.m[j].transpose() * nu).norm() > 1) {
      ++run;
    } else if (run > 0) {
      shortest = std::min(shortest, run);
      run = 0;
    }
  }
  if (run > 0) shortest = std::min(shortest, run);
  return shortest;
}

}  // namespace roeopt
