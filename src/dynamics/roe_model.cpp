#include "dynamics/roe_model.hpp"

#include <cmath>

#include "core/constants.hpp"

namespace roeopt {

chief_orbit chief_orbit::from_semi_major_axis(double semi_major_axis_m, double theta0_rad) {
  chief_orbit chief;
  chief.semi_major_axis_m = semi_major_axis_m;
  chief.mean_motion_rad_s = std::sqrt(constants::mu_earth / (semi_major_axis_m * semi_major_axis_m * semi_major_axis_m));
  chief.theta0_rad = theta0_rad;
  return chief;
}

mat6 roe_model::state_matrix() const {
  mat6 a = mat6::Zero();
  a(roe_l, roe_a) = -1.5 * mean_motion();
  return a;
}

mat63 roe_model::control_matrix(double t_s) const {
  const double n = mean_motion();
  const double theta = m_chief.arg_latitude(t_s);
  const double s = std::sin(theta), c = std::cos(theta);
  mat63 b = mat63::Zero();
  b(roe_a, 1) = 2.0 / n;
  b(roe_l, 0) = -2.0 / n;
  b(roe_ex, 0) = s / n;
  b(roe_ex, 1) = 2.0 * c / n;
  b(roe_ey, 0) = -c / n;
  b(roe_ey, 1) = 2.0 * s / n;
  b(roe_ix, 2) = c / n;
  b(roe_iy, 2) = s / n;
  return b;
}

mat6 roe_model::transition(double t_s, double s_s) const {
  mat6 phi = mat6::Identity();
  phi(roe_l, roe_a) = -1.5 * mean_motion() * (t_s - s_s);
  return phi;
}

mat63 roe_model::final_influence(double t_s, double tf_s) const {
  // Phi(tf, t) B(t) with Phi = I except Phi(l, a) (model.md sec. 3): one row update
  // instead of a 6x6 by 6x3 product (the convex companion calls this per quadrature node).
  mat63 m = control_matrix(t_s);
  m.row(roe_l) += -1.5 * mean_motion() * (tf_s - t_s) * m.row(roe_a);
  return m;
}

mat36 roe_model::primer_map(double t_s) const {
  mat36 map, rate;
  primer_maps(t_s, map, rate);
  return map;
}

mat36 roe_model::primer_rate_map(double t_s) const {
  mat36 map, rate;
  primer_maps(t_s, map, rate);
  return rate;
}

void roe_model::primer_maps(double t_s, mat36& map, mat36& rate) const {
  // map = B^T L with L = I + 1.5 n t e_a e_l^T: column l gains 1.5 n t times column a
  // of B^T (eq. 121). rate = d/dt (B^T L) = dB^T/dt L + B^T dL/dt, with dtheta/dt = n.
  const double n = mean_motion();
  const double theta = m_chief.arg_latitude(t_s);
  const double s = std::sin(theta), c = std::cos(theta);
  map.setZero();
  map(0, roe_l) = -2.0 / n;
  map(0, roe_ex) = s / n;
  map(0, roe_ey) = -c / n;
  map(1, roe_a) = 2.0 / n;
  map(1, roe_ex) = 2.0 * c / n;
  map(1, roe_ey) = 2.0 * s / n;
  map(2, roe_ix) = c / n;
  map(2, roe_iy) = s / n;
  rate.setZero();  // n * d(B^T)/dtheta
  rate(0, roe_ex) = c;
  rate(0, roe_ey) = s;
  rate(1, roe_ex) = -2.0 * s;
  rate(1, roe_ey) = 2.0 * c;
  rate(2, roe_ix) = -s;
  rate(2, roe_iy) = c;
  rate.col(roe_l) += 1.5 * n * (t_s * rate.col(roe_a) + map.col(roe_a));  // rate.col(a) is zero
  map.col(roe_l) += 1.5 * n * t_s * map.col(roe_a);
}

vec3 roe_model::hill_position(const vec6& x, double t_s) const {
  const double theta = m_chief.arg_latitude(t_s);
  const double s = std::sin(theta), c = std::cos(theta);
  return {x(roe_a) - x(roe_ex) * c - x(roe_ey) * s, x(roe_l) + 2.0 * x(roe_ex) * s - 2.0 * x(roe_ey) * c,
          x(roe_ix) * s - x(roe_iy) * c};
}

}  // namespace roeopt
