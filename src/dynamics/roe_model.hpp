#pragma once
// The linear ROE model of model.md sec. 3-4 for a near-circular Keplerian chief:
// dX/dt = A X + B(t) u, closed-form costates, primer vector and switching function.
#include "core/types.hpp"

namespace roeopt {

// The chief's orbit as the model needs it.
struct chief_orbit {
  double semi_major_axis_m = 0;  // a_c [m], > R_E
  double mean_motion_rad_s = 0;  // n = sqrt(mu / a^3) [rad/s] (model.md sec. 1 [fix])
  double theta0_rad = 0;         // mean argument of latitude at t = 0 [rad]

  static chief_orbit from_semi_major_axis(double semi_major_axis_m, double theta0_rad);
  // theta(t) = theta0 + n t [rad]
  double arg_latitude(double t_s) const { return theta0_rad + mean_motion_rad_s * t_s; }
};

class roe_model {
 public:
  explicit roe_model(const chief_orbit& chief) : m_chief(chief) {}
  const chief_orbit& chief() const { return m_chief; }
  double mean_motion() const { return m_chief.mean_motion_rad_s; }

  // A of model.md sec. 3: zero except A[l][a] = -(3/2) n.
  mat6 state_matrix() const;
  // B(t), 6 x 3, columns (r, t, n) of the RTN acceleration (model.md sec. 3).
  mat63 control_matrix(double t_s) const;
  // Phi(t, s) = I + A (t - s), exact because A^2 = 0.
  mat6 transition(double t_s, double s_s) const;
  // M(t) = Phi(tf, t) B(t): the map from an acceleration at t to X(tf) (model.md sec. 6).
  mat63 final_influence(double t_s, double tf_s) const;

  // Costates: lambda(t) = L(t) lambda(0), lambda_a(t) = lambda_a(0) + 1.5 n t lambda_l (eq. 121).
  // primer_map(t) = B(t)^T L(t), so that the primer p(t) = primer_map(t) lambda(0).
  mat36 primer_map(double t_s) const;
  // d/dt of primer_map(t): dp/dt = primer_rate_map(t) lambda(0).
  mat36 primer_rate_map(double t_s) const;
  // Both at once, from one sine/cosine evaluation (the hot path of event location).
  void primer_maps(double t_s, mat36& map, mat36& rate) const;

  // Relative position in the chief's RTN/Hill frame (model.md sec. 7) [m]:
  // (radial away from the Earth, along-track, cross-track).
  vec3 hill_position(const vec6& roe_m, double t_s) const;

 private:
  chief_orbit m_chief;
};

}  // namespace roeopt
