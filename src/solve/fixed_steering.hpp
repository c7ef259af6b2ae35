#pragma once
// Plans whose burns all last exactly min_burn_s at full thrust, each in one fixed RTN
// direction (a fixed attitude per burn): the operations constraints' answer where the
// primer law has none; and, where no such plan of k burns converges, k burns of one
// common free length above min_burn_s, the least along their family
// (solve_fixed_free_length).
//
// Why. Near the free drift the unconstrained optimum's burns last a fraction of a second;
// under a realistic minimum on-time (2 s to 60 s and more) every burn of a plan is held at
// min_burn_s. Such a plan's cost is then fixed by its number of burns k alone: constant
// thrust T and exhaust velocity c burn T/c of propellant per second (model.md sec. 4), so
// its propellant is T/c k min_burn_s wherever its burns sit and whichever way they point,
// and no plan of k or more burns, each at least min_burn_s, burns less. The target lies
// inside what such burns reach, so the cost does not change when the target moves a
// little: the target's costates are zero, the optimum is not isolated, and the primer
// law's multiple-arc system (solve/burn_constraints.cpp) is singular there. Any placement
// and steering that reaches the target is an optimum among plans of k burns; one is found
// here with a steering law that has a solution: one fixed direction per burn, u(alpha,
// beta) = (sin alpha cos beta, cos alpha cos beta, sin beta) in (r, t, n), alpha in the
// orbit plane from the along-track axis towards the radial one, beta out of it (the
// angles of eqs. 122-123, as the burn table reports them).
//
// The unknowns are each burn's start (as n t, an angle like the others) and its angles:
// planar, (start, alpha) per burn, 4 unknowns for the 4 in-plane ROE equations with two
// burns; 3-D, (start, alpha, beta), 6 for 6. The equations are X(tf) = Xf, with
// X(tf) = Phi(tf, 0) X0 + sum_j G_j u_j, G_j = integral over burn j of
// M(t) T / m(t) dt, M(t) = Phi(tf, t) B(t) (planner_model::final_influence), and the mass
// flown: m falls at T/c on each burn, so the mass at a burn's start is m0 - T/c j
// min_burn_s, whatever the placement. The Jacobian is exact: d/ds_j = integral of
// dM/dt T/m (the burn translated, its mass profile kept), d/dalpha_j = G_j du/dalpha.
//
// The square system is singular on a whole family in the Keplerian plant whenever the
// target leaves da and the e-vector unchanged: translating every burn by the same time
// keeps sum da (zero), rotates the e-vector change (zero) and keeps the drift's
// dlambda (-3/2 n sum da_j (tf - t_j), which depends on the translation only through
// sum da_j = 0): a one-parameter family of solutions, every one as cheap (a test
// translates a converged plan by 100 s and -1000 s: the same terminal error). Near it the
// Jacobian is nearly singular along the translation; where it is rank-deficient at
// damped_newton's QR threshold the step is the minimum-norm least-squares one
// (least_squares_if_singular), and otherwise a step that slides along the family lands
// on another solution as good, its length bounded by the bisections. With three or more
// burns the system is under-determined and every step is the minimum-norm one.
// Also singular: a radial burn and the opposite one a whole number of orbits later
// reach exactly zero change, with parallel start columns; Newton starts first from the
// unconstrained optimum's burns (fixed_plan_starts_from), then from a spread of times and
// angles (fixed_plan_starts), each in turn until one converges, so that a start near
// that pair (or any other whose Newton fails) only costs its iterations.
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "dynamics/planner_model.hpp"
#include "ocp/problem.hpp"
#include "ocp/shooting.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// One burn of a fixed-steered plan: [start_s, start_s + burn_s] in direction u(alpha, beta).
struct fixed_burn {
  double start_s = 0;
  double alpha_rad = 0, beta_rad = 0;
};

// u(alpha, beta) in (r, t, n) and its derivatives.
vec3 fixed_direction(double alpha_rad, double beta_rad);

struct fixed_plan {
  double burn_s = 0;              // every burn's length [s]
  std::vector<fixed_burn> burns;  // in start order

  // The burn that steers at t: the one whose start is the latest at or before t (the
  // first burn before any start, where the thrust is off), nullptr for a plan of no burns.
  // Every propagation of a fixed-steered plan (its samples, burn table and truth flight)
  // asks this which direction holds at t.
  const fixed_burn* burn_at(double t_s) const;
  // The thrust is on at t: t in [start, start + burn_s) of burn_at(t) (on from a switch
  // on, as the shooting's samples).
  bool thrust_on_at(double t_s) const;
};

// X(tf) and m(tf) of a fixed-steered plan by the Gauss quadrature of G_j (8 points on
// panels of at most 1/64 of the orbit period: M and 1/m are smooth on a burn, so the
// rule is at rounding level), and, with_jacobian, d X(tf) / d unknowns, the unknowns per
// burn (n start, alpha) planar or (n start, alpha, beta) 3-D, in burn order.
struct fixed_evaluation {
  vec6 roe_final_m = vec6::Zero();
  double mass_final_kg = 0;
  matx jacobian;     // dimension x unknowns (only with_jacobian)
  vecx length_rate;  // d X(tf) / d (n burn_s), every burn lengthened at once (only with_jacobian)
  // What the Runge-Kutta flight's mass may be off by from rounding alone [kg]: each of its
  // burn steps adds one rounded term to a mass near m0, at most half an ulp of it; counted
  // as a whole ulp a step, plus 16 (NaN but from the flight).
  double mass_rounding_kg = NAN;
};
fixed_evaluation evaluate_fixed_plan(const transfer_problem& problem, const planner_model& model,
                                     const fixed_plan& plan, bool with_jacobian);

// The same X(tf) by classical Runge-Kutta on dX/dt = A(t) X + B(t) T/m u and dm/dt =
// -T/c (model.md sec. 3-4): steps of at most 1/1024 of the period on coasts and 1/8 s on
// burns, neither the quadrature nor the closed-form Phi: the independent check of a
// fixed-steered plan's terminal state.
fixed_evaluation integrate_fixed_plan(const transfer_problem& problem, const planner_model& model,
                                      const fixed_plan& plan);

// The check of a fixed-steered result's burn table (burn_records: what the CSV, the OPM
// and the truth flight read) against the solved plan: each record's interval flown at full
// thrust T along the record's own RTN vector by the Runge-Kutta flight above reaches the
// target (to accept_terminal_error_m) with the table's masses after each burn; each
// vector lies along the plan's u(alpha_j, beta_j) and its norm is the record's dv_mps
// (one direction over the burn). A table that turned a burn, moved or shortened it, or
// burned another mass fails it.
struct burn_table_check {
  bool ok = false;
  double worst_angle_rad = NAN;         // between a record's vector and the plan's direction
  double worst_direction = NAN;         // max | |dv vector| / dv_mps - 1 |
  double worst_mass_kg = NAN;           // max |table mass after a burn - the flight's|
  double table_terminal_error_m = NAN;  // the flight of the table: max |X(tf) - Xf| component
  std::string line;                     // for fixed_steering_checks, ending "ok" or "FAILS"
};
burn_table_check check_burn_table(const transfer_problem& problem, const solver_options& options,
                                  const fixed_plan& plan, const solve_result& result);

// The plan's X(t), m(t), thrust flag and direction at sorted times in [0, tf] (the
// quadrature of the part of each burn before t, with Phi(t, s)), as the shooting's
// samples are: what sample_plan returns for a fixed-steered result.
std::vector<propagated_sample> sample_fixed_plan(const transfer_problem& problem, const fixed_plan& plan,
                                                 const std::vector<double>& times_s);

// The fixed-steered plan of `burns` burns of burn_s each reaching the target with every
// coast between burns at least min_coast_s and every burn inside [0, tf]: damped Newton
// from each start in turn (extra_starts first, then fixed_plan_starts), the first that
// converges to the position tolerance with the limits met. Refused (converged false, the
// reason in message) where the thrust is not always fully available (then k burns do not
// cost k burn_s of full thrust).
struct fixed_steering_outcome {
  bool converged = false;
  fixed_plan plan;
  vec6 roe_final_m = vec6::Zero();
  double mass_final_kg = 0;
  int iterations = 0;  // Newton iterations over every start tried
  int starts_tried = 0;
  std::string message;
};
fixed_steering_outcome solve_fixed_steering(const transfer_problem& problem, const solver_options& options, int burns,
                                            double burn_s, double min_coast_s,
                                            const std::vector<fixed_plan>& extra_starts);

// The fixed-steered plan of `burns` burns with one common free length ell >= min_burn_s
// that burns least: minimise n ell subject to X(tf) = Xf over x = (n s_j, alpha_j[, beta_j],
// n ell). Planar with two burns that is 5 unknowns for 4 equations, and near the free
// drift the equations have rank 3 on the solutions (the translation, and the burns'
// delta-a and |delta-e| balances coinciding), so the solutions of one ell are isolated
// (but for the translation) and ell moves along a one-parameter family whose least ell
// is sought. From each start, least-norm Newton on X(tf) = Xf alone reaches a point of
// the family; from there the plan descends along it (the projection of -grad(n ell) on
// J's null space less the translation where that is a solution direction, each step
// brought back onto X(tf) = Xf), which also leaves a crossing of two branches (two
// along-track burns a whole orbit apart, where J's rank falls by one more and the
// first-order conditions hold at a point that is no minimum: measured, 2.758 s there against 2.754 s down one branch). Where ell passes
// below min_burn_s on the way, the held plan next to that point is solved instead
// (reached_min_burn). Otherwise the first-order conditions, X(tf) = Xf and
// grad(n ell) = J^T mu (J the dimension x (unknowns + 1) Jacobian, mu the target's
// multipliers), a square system in (x, mu), are polished by damped Newton with
// least-norm steps (mu is defined only up to J's left null vector, x up to the
// translation), mu starting from the least-squares solution of J^T mu = grad(n ell);
// accepted where |J^T mu - grad(n ell)| <= 1e-6. Its Jacobian's block d(J^T mu)/dx is the Lagrangian's second
// derivative: by central differences of the exact J, step 1e-4 rad (J's third
// derivatives are O(1) per rad^3: 2e-9 of it truncated, its rounding 1e-16 / 1e-4 of it),
// enough for Newton (the residual itself is exact). Every converged start is then
// probed along the family (probe_length_family); the least ell that is stationary and
// not lower on either side is kept. Refused where the minimum lies below min_burn_s
// (there the held plan of solve_fixed_steering is the answer).
struct length_probe {
  double rise_s = NAN;       // the mean of ell at +-step along the family less ell [s]
  double asymmetry_s = NAN;  // half the difference of the two sides [s]: first order
};
struct fixed_length_outcome : fixed_steering_outcome {
  vecx multipliers;           // mu [1/m], the target's
  double stationarity = NAN;  // max |J^T mu - grad(n ell)| (dimensionless)
  std::vector<length_probe> probes;
  bool second_order_ok = false;  // every probe rises and its first-order part is below its rise
  // The family passed min_burn_s on the way down: plan is then the held plan of
  // min_burn_s found next to it (solve_fixed_steering), no minimum of a free length.
  bool reached_min_burn = false;
};
fixed_length_outcome solve_fixed_free_length(const transfer_problem& problem, const solver_options& options, int burns,
                                             double min_burn_s, double min_coast_s,
                                             const std::vector<fixed_plan>& extra_starts);

// An orthonormal basis of the directions along the family of solutions of X(tf) = Xf at a
// point of it, J the dimension x (unknowns + 1) Jacobian [d X(tf) / d x, d X(tf) / d (n
// ell)] of a plan of `burns` burns with `per` unknowns each: J's null space (rank at 1e-6
// of the largest singular value), less the translation (every start moved alike) where
// that is itself a null direction. What the free length's descent and probes move along.
matx family_directions(const matx& j, int per, int burns);

// ell along the family of solutions of X(tf) = Xf through a converged plan: each unit
// direction of J's null space orthogonal to the translation (every start moved alike;
// where the translation is a solution direction, family_directions in the code),
// the plan moved by +-step_rad along it and brought back onto X(tf) = Xf by least-norm
// Newton (its corrections lie in J's row space, so the point stays step_rad along the
// direction to first order). At a minimum of ell, rise > 0 and asymmetry = O(step^3)
// plus the stationarity times step.
std::vector<length_probe> probe_length_family(const transfer_problem& problem, const solver_options& options,
                                              const fixed_plan& plan, double step_rad);

// Starts for solve_fixed_steering: `burns` burns spread evenly over [0, tf - burn_s]
// (at the middle of their slots, then a quarter and three quarters in), the first
// pointing along-track, radially or between and burn j turned from it by 2 pi j / k (their
// delta-v vectors summing to zero); 3-D, in the plane first, then tilted by 45 deg
// alternately up and down (12 starts planar, 24 in 3-D).
std::vector<fixed_plan> fixed_plan_starts(const transfer_problem& problem, int burns, double burn_s);

// Starts from a primer-steered plan (the unconstrained optimum): every choice of `burns`
// of its burns (`burns_s`, at most 20 choices), each fixed burn centred on the chosen one
// and pointing along its primer at the centre, p = B^T Phi(0, t)^T lambda0 (eq. 121).
std::vector<fixed_plan> fixed_plan_starts_from(const transfer_problem& problem, const vec6& lambda0,
                                               const std::vector<std::array<double, 2>>& burns_s, int burns,
                                               double burn_s);

// The operations constraints' fixed-steered plan in place of `result` (the unconstrained
// optimum, whose costates and burns seed the starts), where it is cheaper than
// best_final_mass_kg (the cheapest primer-steered plan found, -INFINITY for none):
// k = max(2, ceil(needed_burn_s / min_burn_s)) burns held at min_burn_s first (fewer cannot
// burn what every plan needs, and one burn has fewer unknowns than equations); where none
// converges, k burns of a free length (solve_fixed_free_length), and k + 1 held (at most
// 6) only where the free length burns more than (k + 1) min_burn_s or does not converge;
// the cheaper kept. The decisions say what was tried and what each cost. On a
// converged plan, result and report are filled (status converged only if every check of
// the fixed steering passes; lambda0 and lambda_m0 NaN: no costates steer it) and true is
// returned; otherwise false with the reason in `why`.
bool apply_fixed_steering(const transfer_problem& problem, const solver_options& options,
                          const operations_options& operations, double needed_burn_s, double best_final_mass_kg,
                          solve_result& result, operations_report& report, std::string& why);

// The fixed-steered plan of a result (report.steering "fixed_per_burn": its burns from
// burns_s, its angles and length from the report); nullopt for a primer-steered one.
std::optional<fixed_plan> fixed_plan_of(const solve_result& result, double duration_s);

}  // namespace roeopt
