#pragma once
// J2-perturbed mean ROE for a chief of any eccentricity (model.md sec. 10): Koenig,
// Guffanti and D'Amico, "New state transition matrices for spacecraft relative motion in
// perturbed orbits", JGCD 40(7), 2017, appendix A. With eta = sqrt(1 - e^2), kappa =
// 3 J2 R_E^2 sqrt(mu) / (4 a^(7/2) eta^4), E = 1 + eta, F = 4 + 3 eta, G = 1 / eta^2,
// P = 3 cos^2 i - 1, Q = 5 cos^2 i - 1, S = sin 2i, T = sin^2 i, the mean elements move at
// omega' = kappa Q, M' = n + kappa eta P, Omega' = -2 kappa cos i. In the coordinates
// Y = (da, dl, de, e domega, dix, diy), the ROE with the e-vector turned into the chief's
// perigee frame (Y_e = R(-omega(t)) X_e), the linearised secular flow is dY/dt = A_Y Y
// with A_Y constant and nilpotent (A_Y^2 = 0): only dl, e domega and diy move, in da, de
// and dix:
//   A_Y[l]  = [-3/2 n - 7/2 kappa E P, 0, kappa e F G P, 0, -kappa F S, 0],
//   A_Y[ew] = [-7/2 kappa Q e, 0, 4 kappa Q G e^2, 0, -5 kappa S e, 0],
//   A_Y[iy] = [7/2 kappa S, 0, -4 kappa G S e, 0, 2 kappa T, 0].
// So Phi(t, s) = T(t)^T (I + A_Y (t - s)) T(s), T(t) the rotation R(-omega(t)) of the
// (ex, ey) pair: the STM of Koenig et al. (eq. A6), whose e-terms carry the chief's
// e-vector at both ends. In the ROE, A(t) = omega' J + T(t)^T A_Y T(t) varies with
// omega(t) where e > 0 (state_matrix_varies); at e = 0 it is the constant A of the
// near-circular plant (A[l][a] = -3/2 n - 7 kappa P, A[l][ix] = -7 kappa S, A[ex][ey] =
// -kappa Q = -A[ey][ex], A[iy][a] = 7/2 kappa S, A[iy][ix] = 2 kappa T). theta advances
// at n + kappa (eta P + Q).
//
// The control matrix is mean-consistent (model.md sec. 10): thrust changes the
// deputy's OSCULATING elements (Gauss), and the mean ROE respond through the
// osculating-to-mean map, B_mean = (d mean / d osc) B_gauss. It is computed from the
// exact maps of src/dynamics/mean_osculating.hpp and orbital_elements.hpp (the mean
// ROE response to a velocity change of the deputy at the chief, with the Jacobian of
// the osculating-to-mean map as the inverse of the forward map's:
// mean_roe_velocity_response_by_forward_map) on 64 chief arguments of latitude (32 for
// the two side tabulations below: 16 up to e = 0.01, 32 up to 0.1) and held as a Fourier series in theta,
// whose derivatives are exact. The chief's argument of perigee moves
// at kappa Q during the transfer, and B_mean depends on it where e > 0: it is tabulated
// at omega_m - h, omega_m and omega_m + h (omega_m at mid-transfer, h half the transfer's
// motion) and interpolated quadratically in s(t) = (omega(t) - omega_m) / h, B =
// F_0 + s F_1 + s^2 F_2 (its error, of order e h^3, is measured in j2_model_test). At
// e = 0 B_mean does not depend on omega: one tabulation.
#include <array>
#include <memory>
#include <vector>

#include "dynamics/planner_model.hpp"

namespace roeopt {

// The J2 secular coefficients of model.md sec. 10 for a chief's mean a, e and i.
struct j2_secular_terms {
  double kappa;       // 3 J2 R_E^2 sqrt(mu) / (4 a^(7/2) eta^4) [rad/s]
  double eta;         // sqrt(1 - e^2)
  double p, q, s, t;  // 3 cos^2 i - 1, 5 cos^2 i - 1, sin 2i, sin^2 i
  static j2_secular_terms of(double semi_major_axis_m, double eccentricity, double inclination_rad);
  double arg_perigee_rate() const { return kappa * q; }
};

// B_mean(theta) = c0 + sum_k (cos_k cos k theta + sin_k sin k theta).
struct fourier_control_matrix {
  mat63 c0 = mat63::Zero();
  std::vector<mat63> cos_k, sin_k;  // k = 1..K
};

// The mean ROE response (6 x 3) to an RTN velocity change of the deputy at the chief
// whose mean elements are (a, e, i, raan, omega, theta - omega): a column per RTN axis,
// [m per m/s]. Exposed for its tests (against the Fourier series and Gauss's B).
mat63 mean_roe_velocity_response(const chief_orbit& chief, double arg_perigee_rad, double theta_rad);
// The same response by the inverse function theorem, without iterating the inverse map:
// (d X / d mean) (d osc / d mean)^-1 (d osc / d v) in the nonsingular elements, the middle
// factor mean_to_osculating_jacobian, the last central differences of to_elements, the
// first exact (the ROE are linear in the deputy's nonsingular elements, model.md sec. 2).
// B_mean is tabulated from this one (a third of the other's cost); its tests check it
// against mean_roe_velocity_response.
mat63 mean_roe_velocity_response_by_forward_map(const chief_orbit& chief, double arg_perigee_rad, double theta_rad);

class j2_mean_model final : public planner_model {
 public:
  j2_mean_model(const chief_orbit& chief, double duration_s, bool planar = false);
  planner_model_kind kind() const override { return planner_model_kind::j2; }

  mat6 transition(double t_s, double s_s) const override;
  void control_matrices(double t_s, mat63& b, mat63* b_rate, mat63* b_accel) const override;
  mat6 state_matrix_at(double t_s) const override;
  mat6 state_matrix_rate_at(double t_s) const override;
  // Where the chief is eccentric (A varies): the bounds of planner_model.hpp, proven in
  // the perigee-frame coordinates Y (j2_mean_model.cpp). At e = 0 the base class's.
  double primer_accel_bound(const vec6& lambda0, double t0_s, double t1_s) const override;
  double primer_remainder_bound(const primer_expansion& at, double radius_s) const override;

  const j2_secular_terms& secular() const { return m_terms; }
  // The chief's mean argument of perigee omega(t) = omega0 + kappa Q t [rad].
  double arg_perigee(double t_s) const { return chief().arg_perigee_rad + m_terms.arg_perigee_rate() * t_s; }
  // The mid-transfer argument of perigee omega_m, the middle tabulation node [rad].
  double frozen_arg_perigee_rad() const { return m_mid_arg_perigee_rad; }
  // A_Y, the constant nilpotent plant in the perigee-frame coordinates Y.
  const mat6& perigee_frame_state_matrix() const { return m_a_perigee; }
  // B = sum_j s(t)^j F_j(theta(t)), s(t) = (omega(t) - omega_m) / h: F_j and the node
  // half-spacing h [rad] (one series and h = 0 where B does not depend on omega).
  const std::vector<std::shared_ptr<const fourier_control_matrix>>& control_series() const { return m_series; }
  double arg_perigee_half_span_rad() const { return m_half_span_rad; }
  double interpolation_variable(double t_s) const;

 private:
  j2_mean_model(const chief_orbit& chief, double duration_s, bool planar, const j2_secular_terms& terms);
  mat6 perigee_rotation(double t_s) const;  // T(t): R(-omega(t)) on the (ex, ey) pair
  // The bound on |p''| of primer_accel_bound over the interval [t0, t1] (radius 0) or
  // over the complex disc of that radius about t0 = t1 (primer_remainder_bound).
  double second_derivative_bound(const vec6& mu_low, const vec6& mu_high, const vec6& mu_rate, double s_max,
                                 double radius_s) const;
  j2_secular_terms m_terms;
  double m_mid_arg_perigee_rad = 0, m_half_span_rad = 0, m_mid_time_s = 0;
  mat6 m_a_perigee = mat6::Zero();
  std::vector<std::shared_ptr<const fourier_control_matrix>> m_series;  // F_0, F_1, F_2
  // Per series j, the norms the bounds sum (of the matrices restricted to the plane where
  // planar), rows 0..5 and the (ex, ey) pair's joint norm at index 6: |C_0 row| and
  // beta_k = sqrt(|C_k row|^2 + |S_k row|^2) for k = 1..K, rounded up by 1e-15 relative;
  // and their sums K_m = sum_k k^m beta_k (+ |C_0 row| for m = 0).
  struct series_norms {
    std::array<double, 7> c0{};
    std::vector<std::array<double, 7>> beta;
    std::array<std::array<double, 3>, 7> sums{};
    // sum_k beta_k (k theta'), in the order primer_remainder_bound's majorants add them.
    std::array<double, 7> rate_sums{};
  };
  std::vector<series_norms> m_norms;
};

}  // namespace roeopt
