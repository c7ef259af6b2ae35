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

class eccentric_model final : public planner_model {
 public:
  // Throws std::domain_error for e outside [0, 1), and for a 3D problem on an
  // equatorial chief with e > 0 (the dex, dey rows' normal entries carry 1 / tan i).
  explicit eccentric_model(const chief_orbit& chief, bool planar = false);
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
  // lambda0: the switch search's derivative bound for this model. The base-class
  // virtual planner_model::primer_accel_bound arrives from branch `trust`; until it is
  // merged this is a public member of its own, and the switch search does not call it
  // yet (it then uses its Keplerian 4|w|, see README "Models side by side").
  double primer_accel_bound(const vec6& lambda0, double t0_s, double t1_s) const;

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
  double mean_anomaly(double t_s) const { return m_mean_anomaly0 + mean_motion() * t_s; }
  double m_eta;            // sqrt(1 - e^2)
  double m_mean_anomaly0;  // M0 = theta0 - omega [rad]
  double m_cot_i;          // cos i / sin i (0 where it is not needed: e = 0 or planar)
  double m_strip;          // rho(e)
};

}  // namespace roeopt
