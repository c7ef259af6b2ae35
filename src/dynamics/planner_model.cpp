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
}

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
  // M = Phi(tf, t) B, dM/dt = Phi (B' - A B), d2M/dt2 = Phi (B'' - 2 A B' + A^2 B).
  mat63 b, b_rate, b_accel;
  control_matrices(t_s, b, &b_rate, &b_accel);
  const mat6 phi = transition(tf_s, t_s);
  const mat63 ab = m_a * b;
  m = phi * b;
  m_rate = phi * (b_rate - ab);
  m_accel = phi * (b_accel - 2.0 * (m_a * b_rate) + m_a * ab);
}

void planner_model::primer_maps(double t_s, mat36& map, mat36& rate) const {
  mat63 b, b_rate;
  control_matrices(t_s, b, &b_rate, nullptr);
  const mat6 phi0t_t = transition(0.0, t_s).transpose();
  map = b.transpose() * phi0t_t;
  rate = (b_rate - m_a * b).transpose() * phi0t_t;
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
  const vec6 lambda_rate = -m_a.transpose() * lambda;  // dlambda/dt = -A^T lambda
  primer_expansion e;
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
