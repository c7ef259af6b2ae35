#pragma once
// The Keplerian ROE plant for a chief of any eccentricity e < 1 (model.md sec. 12): in
// quasi-nonsingular ROE the two-body transition is exact for any e, Phi(t, s) = I with
// -(3/2) n (t - s) in the (dl, da) entry (Koenig, Guffanti and D'Amico, JGCD 40(7),
// 2017, eq. 12), and the eccentricity enters through the control matrix B(nu) of
// Gauss's variational equations at the chief's true anomaly nu(t), which follows from
// the mean anomaly M(t) = M0 + n t by Kepler's equation. At e = 0 it is the
// near-circular keplerian_model.
//
// B(nu(M)) is not a trigonometric polynomial in a linear angle, so the certificate's
// remainder bound and the switch search's derivative bound are this model's own: B is
// analytic in M on the strip |Im M| < rho(e) = acosh(1/e) - sqrt(1 - e^2), bounded there
// in closed form, and Cauchy's estimates bound its derivatives (the proof is in
// eccentric_model.cpp, next to the code).
#include "dynamics/planner_model.hpp"

namespace roeopt {

// The constants of B (model.md sec. 12): those of the orbit Gauss's equations are taken
// on (e, eta, e_x, e_y, omega, cot i of the reference orbit; cot_i 0 where unused), and
// the factors that map its element rates to the ROE relative to the chief: a_c / a_r on
// the rows dl..diy, sin i_c / sin i_r on diy, and (cos i_c - cos i_r) / sin i_r times
// dOmega_r/dt added to dl (1, 1 and 0 for the chief itself).
struct gauss_constants {
  double e = 0, eta = 1, ex = 0, ey = 0, cos_w = 1, sin_w = 0, cot_i = 0;
  double row_scale = 1, iy_scale = 1, l_normal = 0;
};

class eccentric_model final : public planner_model {
 public:
  // Throws std::domain_error for e outside [0, 1), and for a 3D problem on an
  // equatorial chief with e > 0 (the dex, dey rows' normal entries carry 1 / tan i).
  // B is Gauss's matrix on a reference orbit: the chief's (reference_roe_m = 0), or the
  // deputy orbit whose ROE at t = 0 are reference_roe_m, mapped to the ROE relative to
  // the chief (model.md sec. 12, "Reference orbit"): the plant is then linear about
  // that orbit, and its error is second order in the distance from it, not in the
  // separation from the chief.
  explicit eccentric_model(const chief_orbit& chief, bool planar = false, const vec6& reference_roe_m = vec6::Zero());
  planner_model_kind kind() const override { return planner_model_kind::eccentric; }

  mat6 transition(double t_s, double s_s) const override;
  // B(nu(t)) and its time derivatives by the chain rule through nu(t): dnu/dt =
  // n (1 + e cos nu)^2 / eta^3 and its derivative (model.md sec. 12).
  void control_matrices(double t_s, mat63& b, mat63* b_rate, mat63* b_accel) const override;
  mat63 final_influence(double t_s, double tf_s) const override;
  // The Taylor remainder of the primer over complex |z| <= radius_s by Cauchy's
  // estimate on the strip of analyticity (eccentric_model.cpp); infinite when the disc
  // reaches the strip's edge.
  double primer_remainder_bound(const primer_expansion& at, double radius_s) const override;
  double quadrature_panel_limit() const override;

  // A proven upper bound on |d^2 p / dt^2| over [t0_s, t1_s] for p(t) = primer_map(t)
  // lambda0 (Cauchy estimates on the strip of analyticity in M, eccentric_model.cpp):
  // the switch search's curvature bound for this model, whose B is no finite
  // trigonometric polynomial in a linear angle.
  double primer_accel_bound(const vec6& lambda0, double t0_s, double t1_s) const override;

  // rho(e) = acosh(1/e) - sqrt(1 - e^2): the half-width of the strip of complex mean
  // anomalies on which nu(M) is analytic (infinite at e = 0).
  double strip_half_width() const { return m_strip; }
  // sup |B|_F over the strip |Im M| <= sigma, sigma < strip_half_width() [s]: the
  // closed-form bound of eccentric_model.cpp.
  double strip_control_bound(double sigma) const;

  // B (6 x 3, columns R, T, N, rows of X = a_c * ROE) of Gauss's equations at the true
  // anomaly nu for a chief (n, e, omega, i): the matrix of model.md sec. 12, exposed for
  // its finite-difference test. `planar` zeroes the normal column and out-of-plane rows.
  static mat63 gauss_control_matrix(double n, double e, double arg_perigee_rad, double inclination_rad,
                                    double true_anomaly_rad);

 private:
  // The reference orbit's mean anomaly M0 + n_r t [rad].
  double mean_anomaly(double t_s) const { return m_mean_anomaly0 + m_reference_mean_motion * t_s; }
  gauss_constants m_g;
  double m_eta;                    // sqrt(1 - e^2) of the reference orbit
  double m_reference_mean_motion;  // n_r [rad/s]
  double m_mean_anomaly0;          // M0 of the reference orbit [rad]
  double m_strip;                  // rho(e) of the reference orbit
};

}  // namespace roeopt
