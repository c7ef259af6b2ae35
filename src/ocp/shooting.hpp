#pragma once
// The indirect shooting map of model.md sec. 4-5: unknown initial costates ->
// state, mass and mass costate at tf, with the variational sensitivities.
//
// Two implementations of one map. evaluate() is semi-analytic (ocp/burn_quadrature.cpp):
// the planner's dynamics are linear with a closed-form Phi, and the primer
// p(t) = B(t)^T Phi(0, t)^T lambda(0) is closed-form, so the state at tf is Phi(tf, 0)
// times X0 plus quadratures over the burn arcs, the mass is linear on each burn, and
// lambda_m and the sensitivities are quadratures too (model.md sec. 5). The switches are
// the roots of S located in closed form on coasts. evaluate_integrated() integrates the
// same equations with Boost.Odeint (Dormand-Prince), as the independent cross-check.
//
// Single shooting with event location on the switching function: the arcs are
// not unknowns (as in the thesis's multiple-arc formulation, eqs. 130-141); the
// switching times are located as roots of S, and the sensitivity matrix jumps at
// each switch by (f- - f+) dts/dp (model.md sec. 5), which makes the Jacobian exact.
//
// Internally the integration is non-dimensional (time tau = n t, X~ = X / L,
// m~ = m / m0) so that one absolute/relative tolerance fits every component.
#include <functional>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "core/types.hpp"
#include <memory>

#include "dynamics/planner_model.hpp"
#include "ocp/problem.hpp"

namespace roeopt {

namespace shooting_detail {
struct availability_view;
}

struct integration_settings {
  // Dormand-Prince tolerances of the Odeint propagation, relative and absolute on the
  // non-dimensional state; the production defaults (solver_options takes them from
  // here). 1e-11 on the scaled state is ~1e-7 m at 10 km, far below the 1e-5 m Newton
  // tolerance; against 1e-12, C "12.7" moves by 2e-10 in delta-v and a warm solve cost
  // 16 % fewer instructions (callgrind), and 12 more points of sweeps/rephasing-map.yaml
  // converged (measured when the shooting map was the Odeint propagation).
  double rel_tol = 1e-11;
  double abs_tol = 1e-11;
  // Max step of the Odeint propagation, and the panel length of the quadratures and of
  // the switch search of the semi-analytic one, in chief argument of latitude [rad]:
  // 1/32 of a revolution, the production default (solver_options::max_step_fraction
  // takes it from here).
  static constexpr double default_max_step_fraction = 1.0 / 32.0;
  double max_step_rad = constants::two_pi * default_max_step_fraction;
  // Whether the semi-analytic map integrates a burn across a penumbra's run of partial
  // pieces of nu as one panel with product weights (shooting_detail::penumbra_spans):
  // the production default. Off, it integrates piece by piece: the independent path the
  // tests check the product weights against (tests/burn_quadrature_test.cpp).
  bool penumbra_product_quadrature = true;
  // Faults for the verification's mutation tests (tests/verification_test.cpp), set by
  // tests only: each makes the semi-analytic map (evaluate) lie in one way, as a bug in
  // it would, so that a verification re-running that map would see nothing wrong.
  struct injected_fault {
    double lambda_m0_offset = 0;      // added to lambda_m(0)
    double first_switch_shift_s = 0;  // added to the first switch located (kept inside its panel)
    int drop_burn = -1;               // this burn (0: the first one the search starts) is not flown
  };
  injected_fault fault;
};

// Physical costates at t = 0 (model.md sec. 4 normalisation).
struct shooting_costates {
  vec6 lambda0 = vec6::Zero();
  double lambda_m0 = 1.0;
};

// Burn arcs by their switch times (sorted, inside (0, tf)): the thrust is on from 0 if
// on_at_start and changes at each switch. Located from S by evaluate(), or prescribed:
// to the multiple-arc Newton (solve/multi_arc.hpp), and as the control of a singular
// solution, whose S is identically zero (method.md, Singular transfers).
struct burn_structure {
  bool on_at_start = false;
  std::vector<double> switch_times_s;
  bool empty() const { return !on_at_start && switch_times_s.empty(); }
};

// One point of a sampled propagation.
struct propagated_sample {
  double t_s = 0;
  vec6 roe_m = vec6::Zero();
  double mass_kg = 0;
  double lambda_m = 0;
  bool thrust_on = false;
  // The unit thrust direction (r, t, n) the propagation applies at t_s, from the same
  // code as its right-hand side: what the verification checks the primer against.
  vec3 thrust_direction = vec3::Zero();
  // The primer p = B(t)^T lambda(t) there (eq. 121) [s/m].
  vec3 primer = vec3::Zero();
  // nu(t_s), the fraction of T_max available (problem.availability; 1 without it): the
  // thrust is nu T_max where thrust_on.
  double availability = 1.0;
};

struct shooting_evaluation {
  bool ok = false;    // false if the integration failed
  std::string error;  // why, when !ok
  vecx residual;      // [X(tf) - Xf (dimension entries) [m], lambda_m(tf) - 1]
  matx jacobian;      // d residual / d unknowns (only when requested)
  vec6 roe_final_m = vec6::Zero();
  double mass_final_kg = 0;
  double lambda_m_final = 0;
  std::vector<double> switch_times_s;  // located roots of S in (0, tf)
  bool thrust_on_at_start = false;
  double burn_time_s = 0;
  std::vector<propagated_sample> samples;  // at the requested times, if any
  int integration_steps = 0;               // Odeint steps taken (the smoothed map; 0 for the semi-analytic one)
};

// A propagation with the burn structure prescribed instead of located: the thrust is
// on from 0 if on_at_start and changes at each given switch time, whatever the sign
// of S. It serves the multiple-arc formulation (model.md sec. 5, thesis eqs. 130-141),
// where the switch times are unknowns and S(t_i) = 0 are equations.
struct structured_evaluation {
  shooting_evaluation terminal;        // residual, and Jacobian d/du without jumps (times fixed)
  std::vector<double> switching;       // c S(t_i) at each prescribed switch [-]
  matx switching_jacobian;             // d c S(t_i) / du (k x unknowns), with the Jacobian
  std::vector<double> switching_rate;  // d c S / dt at t_i [1/s]
  // With the Jacobian, from evaluate_structured (the Odeint cross-check leaves them
  // empty): d terminal residual / dt_i (residual rows x k) and d c S(t_j) / dt_i (k x k,
  // zero above the diagonal, switching_rate on it) [per s]. Exact to first order: moving
  // t_i adds the burn's right-hand side there (model.md sec. 5: a burn ending at t_i
  // grows, one starting there shrinks), whose mass part changes every later burn's
  // thrust and lambda_m rate by their mass partials.
  matx terminal_time_jacobian;
  matx switching_time_jacobian;
};

class shooting_problem {
 public:
  shooting_problem(const transfer_problem& problem, const integration_settings& settings);

  const transfer_problem& problem() const { return m_problem; }
  const planner_model& model() const { return *m_model; }
  // dimension + 1: the free ROE costates and lambda_m(0).
  int unknown_count() const { return m_problem.dimension + 1; }

  // The shooting unknowns are u = [w (dimension entries), lambda_m0] with
  // lambda0 = (m0 n / c) w, so that the primer is (m0/c) q with q = n B^T L(t) w of order one.
  vecx unknowns_from_costates(const shooting_costates& costates) const;
  shooting_costates costates_from_unknowns(const vecx& unknowns) const;

  // The map from 0 to tf, by quadratures over the burn arcs. sample_times_s (sorted,
  // within [0, tf]) are reported in .samples; with an observer, samples are handed to
  // it instead of being stored. The Jacobian is exact: the derivatives of the
  // quadratures with the Leibniz terms at the switches. With `prescribed`, the thrust
  // follows that structure instead of the sign of S (no roots are located, and the
  // Jacobian has no Leibniz terms: the switch times do not depend on the unknowns).
  using sample_observer = std::function<void(const propagated_sample&)>;
  shooting_evaluation evaluate(const vecx& unknowns, bool with_jacobian, const std::vector<double>& sample_times_s = {},
                               const sample_observer& observer = nullptr,
                               const burn_structure* prescribed = nullptr) const;
  // The same map integrated by Odeint with the variational equations (eq. 140) and
  // event location: the independent implementation the semi-analytic one is checked
  // against (tests/burn_quadrature_test.cpp).
  shooting_evaluation evaluate_integrated(const vecx& unknowns, bool with_jacobian,
                                          const std::vector<double>& sample_times_s = {},
                                          const sample_observer& observer = nullptr) const;
  // The smoothing homotopy's shooting map: the bang-bang throttle replaced by the
  // logistic sigma(c S / width) of the switching function (no events; with the
  // variational equations for the Jacobian, sigma' terms included). As width -> 0 it
  // tends to evaluate(); a solution at a small width is a start for the exact solve
  // whose burn structure (arcs born or vanishing) has already been found smoothly.
  shooting_evaluation evaluate_smoothed(const vecx& unknowns, double width, bool with_jacobian) const;
  // The propagation with a prescribed structure (see structured_evaluation); switch
  // times sorted, inside (0, tf).
  structured_evaluation evaluate_structured(const vecx& unknowns, bool on_at_start,
                                            const std::vector<double>& switch_times_s, bool with_jacobian) const;
  // The same by Odeint (the cross-check).
  structured_evaluation evaluate_structured_integrated(const vecx& unknowns, bool on_at_start,
                                                       const std::vector<double>& switch_times_s,
                                                       bool with_jacobian) const;
  // Central finite-difference Jacobian (thesis eq. 142), for checks and as an option.
  matx finite_difference_jacobian(const vecx& unknowns, double relative_step = 1e-6) const;

  // Switching function S(t) = |p|/m - lambda_m/c [s/m... 1/(m/s)] (model.md sec. 4, eq. 124).
  double switching_function(const shooting_costates& costates, double t_s, double mass_kg, double lambda_m) const;

 private:
  template <bool with_jacobian>
  shooting_evaluation quadrature_impl(const vecx& unknowns, const std::vector<double>& sample_times_s,
                                      const sample_observer& observer, const burn_structure* prescribed) const;
  template <bool with_jacobian>
  structured_evaluation quadrature_structured_impl(const vecx& unknowns, bool on_at_start,
                                                   const std::vector<double>& switch_times_s) const;
  template <bool with_jacobian>
  shooting_evaluation integrated_impl(const vecx& unknowns, const std::vector<double>& sample_times_s,
                                      const sample_observer& observer) const;
  template <bool with_jacobian>
  structured_evaluation integrated_structured_impl(const vecx& unknowns, bool on_at_start,
                                                   const std::vector<double>& switch_times_s) const;
  template <bool with_jacobian>
  shooting_evaluation evaluate_smoothed_impl(const vecx& unknowns, double width) const;

  transfer_problem m_problem;
  std::shared_ptr<const planner_model> m_model;
  integration_settings m_settings;
  double m_length_scale_m;   // L
  double m_thrust_scale;     // eps = (T/m0) / (n^2 L)
  double m_mass_rate_scale;  // kappa = T / (c m0 n)
  double m_costate_scale;    // m0 n / c
  double m_tau_final;        // n tf
  // The problem's thrust availability in tau (inactive when always full), as the
  // propagations see it (ocp/shooting_detail.hpp).
  std::shared_ptr<const shooting_detail::availability_view> m_availability;
};

}  // namespace roeopt
