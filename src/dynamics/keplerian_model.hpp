#pragma once
// The linear ROE plant of model.md sec. 3-4 for a near-circular Keplerian chief (the
// thesis's model): A zero except A[l][a] = -(3/2) n, B(t) of the linearised Gauss
// equations at theta(t) = theta0 + n t. A^2 = 0, so Phi(t, s) = I + A (t - s).
#include "dynamics/planner_model.hpp"

namespace roeopt {

class keplerian_model final : public planner_model {
 public:
  explicit keplerian_model(const chief_orbit& chief, bool planar = false);
  planner_model_kind kind() const override { return planner_model_kind::keplerian; }

  mat6 transition(double t_s, double s_s) const override;
  void control_matrices(double t_s, mat63& b, mat63* b_rate, mat63* b_accel) const override;
  // Phi(tf, t) B(t) as one row update instead of a 6x6 by 6x3 product (the convex
  // companion calls this per quadrature node).
  mat63 final_influence(double t_s, double tf_s) const override;
  // With dM/dt, the same way (fixed steering's Jacobian, per quadrature node).
  void final_influence_and_rate(double t_s, double tf_s, mat63& m, mat63& m_rate) const override;
  // Both maps from one sine/cosine evaluation (the hot path of event location).
  void primer_maps(double t_s, mat36& map, mat36& rate) const override;
  // The map without the rate (the burn quadrature's nodes at a burn's ends).
  mat36 primer_map(double t_s) const override;
  // primer_maps sets the in-plane block and row 2's ix, iy columns only (the rest zero).
  bool primer_planes_decoupled() const override { return true; }

 private:
  // primer_maps' map from theta's sine and cosine.
  void fill_primer_map(double t_s, double s, double c, mat36& map) const;
};

}  // namespace roeopt
