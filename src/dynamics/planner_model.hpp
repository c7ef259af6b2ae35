#pragma once
// The planner's linear ROE plant, dX/dt = A X + B(t) u (model.md sec. 3 and 10), as
// the rest of roeopt sees it: a constant A, a closed-form transition Phi(t, s) =
// exp(A (t - s)), the control matrix B(t) with its time derivatives, and the chief's
// mean argument of latitude theta(t). The shooting, the convex companion, the
// certificate, the minimum thrust and the impulsive solver use only these, so that
// every planner model serves all of them, with nothing special-cased per model.
// Nothing here assumes A^2 = 0 (true of the Keplerian plant only).
#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/constants.hpp"
#include "core/types.hpp"

namespace roeopt {

// The planner models (config key `model`).
enum class planner_model_kind {
  keplerian,  // the thesis's near-circular Keplerian plant, model.md sec. 3
  j2,         // J2-perturbed mean ROE, any chief e (Koenig et al. 2017), model.md sec. 10
  eccentric,  // the Keplerian plant exact for any chief e < 1 (Gauss's B at the true anomaly), model.md sec. 12
};
const char* to_string(planner_model_kind kind);
std::optional<planner_model_kind> planner_model_kind_from_string(const std::string& text);

// The chief's orbit as the planners need it: mean elements at t = 0. The Keplerian
// plant uses a and theta0 only (it neglects e); the J2 and eccentric plants also use e,
// i, omega.
struct chief_orbit {
  double semi_major_axis_m = 0;  // a_c [m], > R_E
  double mean_motion_rad_s = 0;  // n = sqrt(mu / a^3) [rad/s] (model.md sec. 1 [fix])
  double theta0_rad = 0;         // mean argument of latitude omega + M at t = 0 [rad]
  double eccentricity = 0;       // [-], in [0, 1)
  double inclination_rad = 0;    // [rad], in [0, pi]
  double raan_rad = 0;           // [rad]
  double arg_perigee_rad = 0;    // omega [rad]; mean anomaly M = theta0 - omega

  static chief_orbit from_semi_major_axis(double semi_major_axis_m, double theta0_rad);
  // theta0 + n t: the Keplerian argument of latitude [rad]. A planner model's own
  // theta(t) (planner_model::arg_latitude) includes its secular rates.
  double keplerian_arg_latitude(double t_s) const { return theta0_rad + mean_motion_rad_s * t_s; }
};

class planner_model {
 public:
  virtual ~planner_model() = default;
  virtual planner_model_kind kind() const = 0;

  const chief_orbit& chief() const { return m_chief; }
  // n of the chief's mean semi-major axis [rad/s]: the time scale of every
  // non-dimensional computation (tau = n t).
  double mean_motion() const { return m_chief.mean_motion_rad_s; }
  // theta(t) = theta0 + theta_rate t, the chief's mean argument of latitude [rad].
  double arg_latitude(double t_s) const { return m_chief.theta0_rad + m_theta_rate * t_s; }
  double arg_latitude_rate() const { return m_theta_rate; }

  // A: dX/dt = A X + B(t) u. Constant unless state_matrix_varies() (the J2 plant of an
  // eccentric chief, whose e-vector turns with the chief's perigee: model.md sec. 10);
  // then this is A(0) and state_matrix_at(t) is A(t).
  const mat6& state_matrix() const { return m_a; }
  bool state_matrix_varies() const { return m_state_matrix_varies; }
  // A(t) and dA/dt, with dPhi(t, s)/dt = A(t) Phi(t, s) (A and 0 for a constant plant).
  virtual mat6 state_matrix_at(double t_s) const;
  virtual mat6 state_matrix_rate_at(double t_s) const;
  // Phi(t, s) = exp(A (t - s)), closed form.
  virtual mat6 transition(double t_s, double s_s) const = 0;
  // B(t) (6 x 3, columns r, t, n of the RTN acceleration) and, where asked for, its
  // first and second time derivatives.
  virtual void control_matrices(double t_s, mat63& b, mat63* b_rate, mat63* b_accel) const = 0;
  mat63 control_matrix(double t_s) const;

  // M(t) = Phi(tf, t) B(t), the map from an acceleration at t to X(tf) (model.md sec. 6).
  virtual mat63 final_influence(double t_s, double tf_s) const;
  // M, dM/dt and d2M/dt2, with dPhi(tf, t)/dt = -Phi(tf, t) A: the impulsive solver's
  // exchange and Newton steps on the impulse times.
  void final_influence_derivatives(double t_s, double tf_s, mat63& m, mat63& m_rate, mat63& m_accel) const;
  // M and dM/dt alone (fixed steering's Jacobian, which needs no second derivative): here
  // as final_influence_derivatives forms them; a model may override it in closed form.
  virtual void final_influence_and_rate(double t_s, double tf_s, mat63& m, mat63& m_rate) const;

  // The primer p(t) = B(t)^T lambda(t), lambda(t) = Phi(0, t)^T lambda(0) (eq. 121):
  // primer_map(t) = B(t)^T Phi(0, t)^T, so that p(t) = primer_map(t) lambda(0), and its
  // rate d/dt primer_map = (dB/dt - A B)^T Phi(0, t)^T (dlambda/dt = -A^T lambda).
  virtual void primer_maps(double t_s, mat36& map, mat36& rate) const;
  // primer_maps' map alone (a model may form it without the rate: the same doubles).
  virtual mat36 primer_map(double t_s) const;
  mat36 primer_rate_map(double t_s) const;
  // Whether primer_map(t)'s coupling blocks are exact zeros at every t: the normal
  // thrust (row 2) moves none of a, l, ex, ey (columns 0-3) and the in-plane thrust (rows
  // 0-1) neither ix nor iy (columns 4-5). A planar problem's quadrature then forms only
  // the in-plane blocks (ocp/burn_quadrature.cpp). True only where the model's
  // primer_maps sets no entry there (the Keplerian plant); the J2 plant's drifts couple
  // the two planes.
  virtual bool primer_planes_decoupled() const { return false; }

  // The primer's Taylor expansion at a real time, for the certificate's proven
  // quadrature error bound (method.md, step 6): p(t) = primer_map(t) lambda0 and its
  // rate, with the norms that bound its remainder (primer_remainder_bound).
  struct primer_expansion {
    double t_s = 0;            // the expansion point
    vec6 costate;              // lambda(t)
    vec3 value, rate;          // p(t) and dp/dt
    double control_norm;       // |B(t)|_F
    double control_rate_norm;  // |dB/dt|_F
    double costate_norm;       // |lambda(t)|, lambda(t) = Phi(0, t)^T lambda0
    double costate_rate_norm;  // |dlambda/dt| = |A^T lambda(t)|
    double rotating_norm;      // |(lambda_ex, lambda_ey)(t)|, the pair that rotates
    double transition_norm;    // |Phi(0, t)|_F (the scale of the primer's rounding)
  };
  primer_expansion expand_primer(const vec6& lambda0, double t_s) const;
  // A bound on |p(t + z) - p(t) - z dp/dt(t)| over every complex z with |z| <= radius_s.
  // The primer is entire: B is a trigonometric polynomial in theta(t) = theta0 +
  // theta_rate t whose harmonic k has every theta-derivative bounded in norm by
  // harmonic_bounds[k - 1] (times k^j for the j-th), and lambda(t) is linear in t but for
  // the (ex, ey) pair, which rotates at costate_rotation_rate (|A(ey, ex)|: J2's kappa Q;
  // 0 for the Keplerian plant). With e2(x) = e^x - 1 - x and r = radius_s:
  //   B(t + z) = B + z B' + R_B, |R_B| <= sum_k beta_k e2(k |theta_rate| r) = eps_B,
  //   lambda(t + z) = lambda + z lambda' + R_l, |R_l| <= |lambda_e| e2(omega_r r) = eps_l,
  //   p(t + z) - p - z p' = z^2 B'^T lambda' + R_B^T (lambda + z lambda' + R_l) + (B + z B')^T R_l.
  // A model whose B is not such a polynomial overrides this with its own proof.
  virtual double primer_remainder_bound(const primer_expansion& at, double radius_s) const;
  // The longest panel, in tau = n t [rad], on which the 8-point Gauss rule of the
  // semi-analytic shooting map and of the certificate integrates the primer to near
  // rounding: unlimited for a trigonometric polynomial of low degree in theta (the
  // configured panels serve); the eccentric model limits it by B's strip of analyticity.
  virtual double quadrature_panel_limit() const;
  // The longest panel [rad of tau] any 8-point Gauss rule here takes: pi/8, where the rule
  // stays at rounding level on B's low-degree harmonics (ocp/burn_quadrature.cpp's top),
  // and the model's own limit above (the semi-analytic map's cap on its configured panels,
  // the operations search's panels, fixed steering's).
  double longest_gauss_panel_rad() const { return std::min(constants::pi / 8, quadrature_panel_limit()); }
  // The bounds above, set by each model: beta_k >= sqrt(|C_k|_F^2 + |S_k|_F^2) for B(theta)
  // = C_0 + sum_k (C_k cos k theta + S_k sin k theta), before any planar restriction.
  const std::vector<double>& harmonic_bounds() const { return m_harmonic_bounds; }
  double costate_rotation_rate() const { return m_costate_rotation_rate; }

  // Whether the costates are linear in t but for the (ex, ey) pair, which rotates:
  // A = N + omega J with J the rotation generator of (ex, ey) (A[ey][ex] = omega =
  // -A[ex][ey], A[ex][ex] = A[ey][ey] = 0), N zero on the rows and columns of ex and
  // ey, and N^2 = 0. Then lambda(t) = Phi(0, t)^T lambda0 = (I - N^T t) lambda0 off the
  // pair (so N^T lambda, the rate of those components, is constant) and the pair turns
  // at omega with a constant norm. Checked on A itself at construction; the Keplerian
  // and J2 plants have it (A = N for the Keplerian one). primer_remainder_bound and the
  // base primer_accel_bound rest on it and refuse (std::logic_error) a model without it.
  bool costates_linear_but_rotating_pair() const { return m_costates_linear_but_rotating_pair; }

  // A proven upper bound on |d^2 p / dt^2| over [t0_s, t1_s] for p(t) = primer_map(t)
  // lambda0 [primer units / s^2]: the switch search's curvature bound (ocp/
  // shooting_detail.hpp). The base class proves it from the per-row harmonic content
  // (set_control_harmonics) and the costates' secular terms (see planner_model.cpp);
  // a model whose B is not a finite trigonometric polynomial in theta(t), or whose
  // costates are not linear but for the rotating pair, overrides it with its own proof.
  virtual double primer_accel_bound(const vec6& lambda0, double t0_s, double t1_s) const;

  // True where the problem is planar: B's normal column and out-of-plane rows are
  // zero, so that no model coupling (J2's) can put thrust out of the plane.
  bool planar() const { return m_planar; }

  // Relative position in the chief's RTN/Hill frame (model.md sec. 7, near-circular) [m]:
  // (radial away from the Earth, along-track, cross-track), at theta(t).
  vec3 hill_position(const vec6& roe_m, double t_s) const;

  // The nonzero entries of A / n (the non-dimensional plant), for the propagations'
  // right-hand sides: A X costs a handful of products instead of 36.
  struct scaled_entry {
    int row, col;
    double value;
  };
  const std::vector<scaled_entry>& scaled_state_entries() const { return m_scaled_entries; }

 protected:
  planner_model(const chief_orbit& chief, const mat6& a, double theta_rate, bool planar);
  // Zeroes B's normal column and out-of-plane rows for a planar problem.
  void restrict_to_plane(mat63& b) const;
  void set_harmonic_bounds(std::vector<double> bounds) { m_harmonic_bounds = std::move(bounds); }
  // A model whose A varies in time (state_matrix_at overridden): the base bounds, which
  // rest on a constant A, are then refused (costates_linear_but_rotating_pair false).
  void set_varying_state_matrix() {
    m_state_matrix_varies = true;
    m_costates_linear_but_rotating_pair = false;
  }
  // B(theta) = c0 + sum_k (cos_k[k-1] cos k theta + sin_k[k-1] sin k theta), exactly (a
  // finite trigonometric polynomial, before any planar restriction): sets
  // harmonic_bounds() and the per-row content that primer_accel_bound uses (of the
  // matrices restricted to the plane where the problem is planar).
  void set_control_harmonics(const mat63& c0, const std::vector<mat63>& cos_k, const std::vector<mat63>& sin_k);

 private:
  chief_orbit m_chief;
  mat6 m_a;
  double m_theta_rate;
  bool m_planar;
  std::vector<scaled_entry> m_scaled_entries;
  std::vector<double> m_harmonic_bounds;
  double m_costate_rotation_rate;
  bool m_costates_linear_but_rotating_pair = false;
  bool m_state_matrix_varies = false;
  // The per-row harmonic content of B (set_control_harmonics): for each row i off the
  // (ex, ey) pair, sums over the harmonics of k^j beta_ki (j = 1, 2), beta_ki >=
  // sqrt(|C_k row i|^2 + |S_k row i|^2); for the pair, the same sums of the pair's joint
  // norm sqrt(beta_k,ex^2 + beta_k,ey^2), and (j = 0) with the constant C_0 included.
  // Empty until a model sets them.
  bool m_has_row_harmonics = false;
  std::array<double, 6> m_row_k1{}, m_row_k2{};
  double m_pair_k0 = 0, m_pair_k1 = 0, m_pair_k2 = 0;
};

// The planner model of a problem: its kind, the chief, the duration (the J2 model
// freezes the chief's slow argument of perigee at mid-transfer) and whether it is
// planar. Models are immutable and cheap to share; the J2 model's tabulated control
// matrix is cached per thread for a given chief. The eccentric model takes Gauss's B on
// the deputy orbit at reference_roe_m (zero: the chief's; ignored by the others).
std::shared_ptr<const planner_model> make_planner_model(planner_model_kind kind, const chief_orbit& chief,
                                                        double duration_s, bool planar,
                                                        const vec6& reference_roe_m = vec6::Zero());

}  // namespace roeopt
