#include "dynamics/keplerian_model.hpp"

#include <cmath>

namespace roeopt {
namespace {

mat6 keplerian_state_matrix(double n) {
  mat6 a = mat6::Zero();
  a(roe_l, roe_a) = -1.5 * n;
  return a;
}

}  // namespace

keplerian_model::keplerian_model(const chief_orbit& chief, bool planar)
    : planner_model(chief, keplerian_state_matrix(chief.mean_motion_rad_s), chief.mean_motion_rad_s, planar) {
  // B(theta) below: C_0 holds (a, t) = 2/n and (l, r) = -2/n; one harmonic, C_1 holding
  // (ex, t) = 2/n, (ey, r) = -1/n, (ix, n) = 1/n and S_1 holding (ex, r) = 1/n, (ey, t) =
  // 2/n, (iy, n) = 1/n, so sqrt(|C_1|^2 + |S_1|^2) = sqrt(12)/n.
  const double n = chief.mean_motion_rad_s;
  mat63 c0 = mat63::Zero(), c1 = mat63::Zero(), s1 = mat63::Zero();
  c0(roe_a, 1) = 2.0 / n;
  c0(roe_l, 0) = -2.0 / n;
  c1(roe_ex, 1) = 2.0 / n;
  c1(roe_ey, 0) = -1.0 / n;
  c1(roe_ix, 2) = 1.0 / n;
  s1(roe_ex, 0) = 1.0 / n;
  s1(roe_ey, 1) = 2.0 / n;
  s1(roe_iy, 2) = 1.0 / n;
  set_control_harmonics(c0, {c1}, {s1});
}

void keplerian_model::control_matrices(double t_s, mat63& b, mat63* b_rate, mat63* b_accel) const {
  // Linearised Gauss equations (model.md sec. 3); B depends on t through theta only,
  // dtheta/dt = n. The normal column and the out-of-plane rows are decoupled, so a
  // planar problem needs no masking here.
  const double n = mean_motion();
  const double theta = arg_latitude(t_s);
  const double s = std::sin(theta), c = std::cos(theta);
  b.setZero();
  b(roe_a, 1) = 2.0 / n;
  b(roe_l, 0) = -2.0 / n;
  b(roe_ex, 0) = s / n;
  b(roe_ex, 1) = 2.0 * c / n;
  b(roe_ey, 0) = -c / n;
  b(roe_ey, 1) = 2.0 * s / n;
  b(roe_ix, 2) = c / n;
  b(roe_iy, 2) = s / n;
  if (b_rate) {  // n dB/dtheta
    mat63& r = *b_rate;
    r.setZero();
    r(roe_ex, 0) = c;
    r(roe_ex, 1) = -2.0 * s;
    r(roe_ey, 0) = s;
    r(roe_ey, 1) = 2.0 * c;
    r(roe_ix, 2) = -s;
    r(roe_iy, 2) = c;
  }
  if (b_accel) {  // n^2 d2B/dtheta2 = -n^2 (the theta-dependent part of B)
    mat63& r = *b_accel;
    r.setZero();
    r(roe_ex, 0) = -n * s;
    r(roe_ex, 1) = -2.0 * n * c;
    r(roe_ey, 0) = n * c;
    r(roe_ey, 1) = -2.0 * n * s;
    r(roe_ix, 2) = -n * c;
    r(roe_iy, 2) = -n * s;
  }
}

mat6 keplerian_model::transition(double t_s, double s_s) const {
  mat6 phi = mat6::Identity();
  phi(roe_l, roe_a) = -1.5 * mean_motion() * (t_s - s_s);
  return phi;
}

mat63 keplerian_model::final_influence(double t_s, double tf_s) const {
  mat63 m = control_matrix(t_s);
  m.row(roe_l) += -1.5 * mean_motion() * (tf_s - t_s) * m.row(roe_a);
  return m;
}

void keplerian_model::final_influence_and_rate(double t_s, double tf_s, mat63& m, mat63& m_rate) const {
  // Phi(tf, t) = I + k (tf - t) e_l e_a^T and A = k e_l e_a^T, k = -1.5 n: M = Phi B and
  // dM/dt = Phi (B' - A B) are B and B' - A B with row l updated from row a.
  const double k = -1.5 * mean_motion();
  control_matrices(t_s, m, &m_rate, nullptr);
  m_rate.row(roe_l) -= k * m.row(roe_a);
  m_rate.row(roe_l) += k * (tf_s - t_s) * m_rate.row(roe_a);
  m.row(roe_l) += k * (tf_s - t_s) * m.row(roe_a);
}

void keplerian_model::fill_primer_map(double t_s, double s, double c, mat36& map) const {
  // map = B^T L with L = Phi(0, t)^T = I + 1.5 n t e_a e_l^T: column l gains 1.5 n t times
  // column a of B^T (eq. 121).
  const double n = mean_motion();
  map.setZero();
  map(0, roe_l) = -2.0 / n;
  map(0, roe_ex) = s / n;
  map(0, roe_ey) = -c / n;
  map(1, roe_a) = 2.0 / n;
  map(1, roe_ex) = 2.0 * c / n;
  map(1, roe_ey) = 2.0 * s / n;
  map(2, roe_ix) = c / n;
  map(2, roe_iy) = s / n;
  map.col(roe_l) += 1.5 * n * t_s * map.col(roe_a);
}

mat36 keplerian_model::primer_map(double t_s) const {
  const double theta = arg_latitude(t_s);
  mat36 map;
  fill_primer_map(t_s, std::sin(theta), std::cos(theta), map);
  return map;
}

void keplerian_model::primer_maps(double t_s, mat36& map, mat36& rate) const {
  // rate = dB^T/dt L - (A B)^T L, whose second term adds 1.5 n times column a of B^T to
  // column l (L as in fill_primer_map).
  const double n = mean_motion();
  const double theta = arg_latitude(t_s);
  const double s = std::sin(theta), c = std::cos(theta);
  fill_primer_map(t_s, s, c, map);
  rate.setZero();  // n * d(B^T)/dtheta
  rate(0, roe_ex) = c;
  rate(0, roe_ey) = s;
  rate(1, roe_ex) = -2.0 * s;
  rate(1, roe_ey) = 2.0 * c;
  rate(2, roe_ix) = -s;
  rate(2, roe_iy) = c;
  rate.col(roe_l) += 1.5 * n * (t_s * rate.col(roe_a) + map.col(roe_a));  // rate.col(a) is zero
}

}  // namespace roeopt
