#include "dynamics/planner_model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/constants.hpp"
#include "core/enum_names.hpp"
#include "dynamics/eccentric_model.hpp"
#include "dynamics/j2_mean_model.hpp"
#include "dynamics/keplerian_model.hpp"

namespace roeopt {

namespace {

constexpr auto planner_model_kind_names =
    make_enum_names(std::pair{planner_model_kind::keplerian, "keplerian"}, std::pair{planner_model_kind::j2, "j2"},
                    std::pair{planner_model_kind::eccentric, "eccentric"});

}  // namespace

const char* to_string(planner_model_kind kind) { return planner_model_kind_names.name(kind); }
std::optional<planner_model_kind> planner_model_kind_from_string(const std::string& text) {
  return planner_model_kind_names.parse(text);
}

chief_orbit chief_orbit::from_semi_major_axis(double semi_major_axis_m, double theta0_rad) {
  chief_orbit chief;
  chief.semi_major_axis_m = semi_major_axis_m;
  chief.mean_motion_rad_s =
      std::sqrt(constants::mu_earth / (semi_major_axis_m * semi_major_axis_m * semi_major_axis_m));
  chief.theta0_rad = theta0_rad;
  return chief;
}

planner_model::planner_model(const chief_orbit& chief, const mat6& a, double theta_rate, bool planar)
    : m_chief(chief),
      m_a(a),
      m_theta_rate(theta_rate),
      m_planar(planar),
      m_costate_rotation_rate(std::abs(a(roe_ey, roe_ex))) {
  const double n = chief.mean_motion_rad_s;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      if (a(i, j) != 0) m_scaled_entries.push_back({i, j, a(i, j) / n});
  // A = N + omega J (costates_linear_but_rotating_pair): exact zeros, as the models
  // build A entry by entry.
  mat6 nilpotent = a;
  bool pair_ok = a(roe_ex, roe_ex) == 0 && a(roe_ey, roe_ey) == 0 && a(roe_ex, roe_ey) == -a(roe_ey, roe_ex);
  nilpotent(roe_ex, roe_ey) = nilpotent(roe_ey, roe_ex) = 0;
  for (const int p : {roe_ex, roe_ey}) pair_ok = pair_ok && nilpotent.row(p).isZero(0) && nilpotent.col(p).isZero(0);
  m_costates_linear_but_rotating_pair = pair_ok && (nilpotent * nilpotent).isZero(0);
}

void planner_model::set_control_harmonics(const mat63& c0, const std::vector<mat63>& cos_k,
                                          const std::vector<mat63>& sin_k) {
  if (cos_k.size() != sin_k.size())
    throw std::invalid_argument("set_control_harmonics: cos_k and sin_k differ in size");
  // harmonic_bounds: the Frobenius norm of (C_k, S_k), before any planar restriction,
  // rounded up by 1e-15 relative (|C_k cos + S_k sin|_F <= sqrt(|C_k|_F^2 + |S_k|_F^2)
  // by Cauchy-Schwarz on every entry).
  std::vector<double> bounds;
  for (std::size_t k = 0; k < cos_k.size(); ++k)
    bounds.push_back(std::sqrt(cos_k[k].squaredNorm() + sin_k[k].squaredNorm()) * (1 + 1e-15));
  set_harmonic_bounds(std::move(bounds));
  // The per-row content, of the restricted matrices (restriction zeroes entries only).
  const auto row_bound = [&](const mat63& c, const mat63& s, int row) {
    mat63 cr = c, sr = s;
    restrict_to_plane(cr);
    restrict_to_plane(sr);
    return std::sqrt(cr.row(row).squaredNorm() + sr.row(row).squaredNorm()) * (1 + 1e-15);
  };
  m_row_k1.fill(0);
  m_row_k2.fill(0);
  m_pair_k0 = std::hypot(row_bound(c0, mat63::Zero(), roe_ex), row_bound(c0, mat63::Zero(), roe_ey));
  m_pair_k1 = m_pair_k2 = 0;
  for (std::size_t k = 1; k <= cos_k.size(); ++k) {
    const double kd = static_cast<double>(k);
    for (int i = 0; i < 6; ++i) {
      if (i == roe_ex || i == roe_ey) continue;
      const double beta = row_bound(cos_k[k - 1], sin_k[k - 1], i);
      m_row_k1[static_cast<std::size_t>(i)] += kd * beta;
      m_row_k2[static_cast<std::size_t>(i)] += kd * kd * beta;
    }
    const double pair =
        std::hypot(row_bound(cos_k[k - 1], sin_k[k - 1], roe_ex), row_bound(cos_k[k - 1], sin_k[k - 1], roe_ey));
    m_pair_k0 += pair;
    m_pair_k1 += kd * pair;
    m_pair_k2 += kd * kd * pair;
  }
  m_has_row_harmonics = true;
}

// The bound, with theta' = |arg_latitude_rate| and omega = costate_rotation_rate. B's
// row i (a 3-vector) is r_i(theta) = C_0i + sum_k (C_ki cos k theta + S_ki sin k theta);
// its harmonic k has norm at most beta_ki for every theta, and its j-th derivative in t
// norm at most (k theta')^j beta_ki (differentiating cos k theta(t) and sin k theta(t)
// j times: Bernstein's inequality for a single harmonic, which holds with equality).
// p = B^T lambda = sum_i lambda_i r_i, so
//   p'' = sum_i (lambda_i r_i'' + 2 lambda_i' r_i' + lambda_i'' r_i).
// Off the (ex, ey) pair (costates_linear_but_rotating_pair): lambda_i is affine in t,
// so |lambda_i| is largest at an end of [t0, t1]; lambda_i' = -(A^T lambda)_i is
// constant; lambda_i'' = 0. On the pair: (lambda_ex, lambda_ey) turns at omega with a
// constant norm E, so |lambda_e'| = omega E and |lambda_e''| = omega^2 E, and by
// Cauchy-Schwarz |lambda_ex u_ex + lambda_ey u_ey| <= |lambda_e| sqrt(|u_ex|^2 +
// |u_ey|^2) for any rows u. Summing the harmonics' bounds:
//   |p''| <= sum_{i off pair} (theta'^2 K2_i L_i + 2 theta' K1_i D_i)
//            + E (theta'^2 P2 + 2 theta' omega P1 + omega^2 P0),
// with L_i = max over the ends of |lambda_i|, D_i = |(A^T lambda)_i|, K_j the row sums
// sum_k k^j beta_ki and P_j the pair's (P0 including C_0, the only term with the
// constant part of B). The result is rounded up by 1e-12 relative, far above the
// rounding of the few dozen terms.
double planner_model::primer_accel_bound(const vec6& lambda0, double t0_s, double t1_s) const {
  if (!m_costates_linear_but_rotating_pair || !m_has_row_harmonics)
    throw std::logic_error(
        "primer_accel_bound: this planner model's costates are not linear but for the rotating (ex, ey) pair, or its "
        "control matrix has no harmonic content set: it must override primer_accel_bound");
  const vec6 l0 = transition(0.0, t0_s).transpose() * lambda0;
  const vec6 l1 = transition(0.0, t1_s).transpose() * lambda0;
  const vec6 r0 = m_a.transpose() * l0, r1 = m_a.transpose() * l1;
  const double theta_rate = std::abs(m_theta_rate), omega = m_costate_rotation_rate;
  double bound = 0;
  for (int i = 0; i < 6; ++i) {
    if (i == roe_ex || i == roe_ey) continue;
    const auto iu = static_cast<std::size_t>(i);
    const double l = std::max(std::abs(l0(i)), std::abs(l1(i)));
    const double d = std::max(std::abs(r0(i)), std::abs(r1(i)));
    bound += theta_rate * (theta_rate * m_row_k2[iu] * l + 2 * m_row_k1[iu] * d);
  }
  const double e = std::max(std::hypot(l0(roe_ex), l0(roe_ey)), std::hypot(l1(roe_ex), l1(roe_ey)));
  bound += e * (theta_rate * theta_rate * m_pair_k2 + 2 * theta_rate * omega * m_pair_k1 + omega * omega * m_pair_k0);
  return bound * (1 + 1e-12);
}

mat6 planner_model::state_matrix_at(double) const { return m_a; }
mat6 planner_model::state_matrix_rate_at(double) const { return mat6::Zero(); }

void planner_model::restrict_to_plane(mat63& b) const {
  if (!m_planar) return;
  b.col(2).setZero();
  b.bottomRows<2>().setZero();
}

mat63 planner_model::control_matrix(double t_s) const {
  mat63 b;
  control_matrices(t_s, b, nullptr, nullptr);
  return b;
}

mat63 planner_model::final_influence(double t_s, double tf_s) const {
  return transition(tf_s, t_s) * control_matrix(t_s);
}

void planner_model::final_influence_derivatives(double t_s, double tf_s, mat63& m, mat63& m_rate,
                                                mat63& m_accel) const {
  // M = Phi(tf, t) B, dM/dt = Phi (B' - A B), d2M/dt2 = Phi (B'' - 2 A B' - A' B + A^2 B)
  // (dPhi(tf, t)/dt = -Phi(tf, t) A(t); A' = 0 for a constant plant).
  mat63 b, b_rate, b_accel;
  control_matrices(t_s, b, &b_rate, &b_accel);
  const mat6 phi = transition(tf_s, t_s);
  const mat6 a = m_state_matrix_varies ? state_matrix_at(t_s) : m_a;
  const mat63 ab = a * b;
  m = phi * b;
  m_rate = phi * (b_rate - ab);
  m_accel = phi * (b_accel - 2.0 * (a * b_rate) + a * ab);
  if (m_state_matrix_varies) m_accel -= phi * (state_matrix_rate_at(t_s) * b);
}

void planner_model::final_influence_and_rate(double t_s, double tf_s, mat63& m, mat63& m_rate) const {
  mat63 b, b_rate;
  control_matrices(t_s, b, &b_rate, nullptr);
  const mat6 phi = transition(tf_s, t_s);
  const mat6 a = m_state_matrix_varies ? state_matrix_at(t_s) : m_a;
  const mat63 ab = a * b;
  m = phi * b;
  m_rate = phi * (b_rate - ab);
}

void planner_model::primer_maps(double t_s, mat36& map, mat36& rate) const {
  mat63 b, b_rate;
  control_matrices(t_s, b, &b_rate, nullptr);
  const mat6 phi0t_t = transition(0.0, t_s).transpose();
  map = b.transpose() * phi0t_t;
  rate = (b_rate - (m_state_matrix_varies ? state_matrix_at(t_s) : m_a) * b).transpose() * phi0t_t;
}

mat36 planner_model::primer_map(double t_s) const {
  mat36 map, rate;
  primer_maps(t_s, map, rate);
  return map;
}

mat36 planner_model::primer_rate_map(double t_s) const {
  mat36 map, rate;
  primer_maps(t_s, map, rate);
  return rate;
}

namespace {

// e2(x) = e^x - 1 - x = sum_{j >= 2} x^j / j! for x >= 0: the remainder beyond the
// linear term of a function whose j-th derivative is bounded by c^j, at c |z| = x. By
// its series below 1 (expm1(x) - x cancels there), rounded up by 1e-15 relative.
double taylor_remainder_factor(double x) {
  if (x >= 1) return (std::expm1(x) - x) * (1 + 1e-15);
  double term = 0.5 * x * x, sum = 0;
  for (int j = 3; term > 1e-17 * sum; ++j) {  // the tail after term is below term x / (j - x) <= term
    sum += term;
    term *= x / j;
  }
  return (sum + 2 * term) * (1 + 1e-15);
}

}  // namespace

planner_model::primer_expansion planner_model::expand_primer(const vec6& lambda0, double t_s) const {
  mat63 b, b_rate;
  control_matrices(t_s, b, &b_rate, nullptr);
  const mat6 phi = transition(0.0, t_s);
  const vec6 lambda = phi.transpose() * lambda0;
  const vec6 lambda_rate =
      -(m_state_matrix_varies ? state_matrix_at(t_s) : m_a).transpose() * lambda;  // dlambda/dt = -A^T lambda
  primer_expansion e;
  e.t_s = t_s;
  e.costate = lambda;
  e.value = b.transpose() * lambda;
  e.rate = b_rate.transpose() * lambda + b.transpose() * lambda_rate;
  e.control_norm = b.norm();
  e.control_rate_norm = b_rate.norm();
  e.costate_norm = lambda.norm();
  e.costate_rate_norm = lambda_rate.norm();
  e.rotating_norm = std::hypot(lambda(roe_ex), lambda(roe_ey));
  e.transition_norm = phi.norm();
  return e;
}

double planner_model::primer_remainder_bound(const primer_expansion& at, double r) const {
  if (!m_costates_linear_but_rotating_pair)
    throw std::logic_error(
        "primer_remainder_bound: this planner model's costates are not linear but for the rotating (ex, ey) pair: it "
        "must override primer_remainder_bound");
  double eps_b = 0;
  for (std::size_t k = 1; k <= m_harmonic_bounds.size(); ++k)
    eps_b += m_harmonic_bounds[k - 1] * taylor_remainder_factor(static_cast<double>(k) * std::abs(m_theta_rate) * r);
  const double eps_l = at.rotating_norm * taylor_remainder_factor(m_costate_rotation_rate * r);
  return r * r * at.control_rate_norm * at.costate_rate_norm +
         eps_b * (at.costate_norm + r * at.costate_rate_norm + eps_l) +
         (at.control_norm + r * at.control_rate_norm) * eps_l;
}

double planner_model::quadrature_panel_limit() const { return std::numeric_limits<double>::infinity(); }

vec3 planner_model::hill_position(const vec6& x, double t_s) const {
  const double theta = arg_latitude(t_s);
  const double s = std::sin(theta), c = std::cos(theta);
  return {x(roe_a) - x(roe_ex) * c - x(roe_ey) * s, x(roe_l) + 2.0 * x(roe_ex) * s - 2.0 * x(roe_ey) * c,
          x(roe_ix) * s - x(roe_iy) * c};
}

std::shared_ptr<const planner_model> make_planner_model(planner_model_kind kind, const chief_orbit& chief,
                                                        double duration_s, bool planar, const vec6& reference_roe_m) {
  switch (kind) {
    case planner_model_kind::keplerian: return std::make_shared<keplerian_model>(chief, planar);
    case planner_model_kind::j2: return std::make_shared<j2_mean_model>(chief, duration_s, planar);
    case planner_model_kind::eccentric: return std::make_shared<eccentric_model>(chief, planar, reference_roe_m);
  }
  throw std::invalid_argument("unknown planner model");
}

}  // namespace roeopt
