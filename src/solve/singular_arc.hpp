#pragma once
// Singular transfers (method.md, Singular transfers).
//
// Where the impulsive dual nu (solve/impulsive.hpp) has a primer of constant magnitude,
// |M(t)^T nu| = 1 for every t in [0, tf], the switching function is identically zero:
// d(cS)/dt = (q^ . dq/dt) / m~ on burns and coasts alike (ocp/shooting_detail.hpp,
// switching_rate), so S(0) = 0 keeps S = 0 throughout. Pontryagin's principle then leaves
// the throttle free, and single shooting, which reads the burns off the sign of S, has no
// basin: its Jacobian is singular wherever it lands. Such targets fill open regions of
// ROE space: the drift-free ones, where nu has no delta-lambda (or delta-a) component and
// either the primer is along-track and constant (a delta-a change whose delta-lambda and
// eccentricity changes are reachable by timing alone) or the eccentricity and inclination
// parts balance (|nu_i|^2 = 3 |nu_e|^2, their phases a quarter turn apart). Ten of the 400
// random problems of roeopt_bench_random (seeds 1 and 2) are of this kind.
//
// Every control along the primer direction with the right terminal state then costs
// exactly nu^T d (weak duality holds with equality: the gap integrand |u| (1 - |M^T nu|)
// vanishes), so any bang-bang schedule that reaches the target is optimal. It is found
// by Gauss-Newton on the switch times alone, with the costates fixed at the singular ones
// (lambda_m(tf) = 1 then holds by itself), from arcs centred on the impulses; near the
// minimum thrust, where those arcs merge into a few long burns whose phase is lost, from
// arcs centred on the impulses spread over every revolution at their phase.
#include <optional>

#include "core/types.hpp"
#include "ocp/shooting.hpp"
#include "solve/impulsive.hpp"

namespace roeopt {

// max - min of |M(t)^T nu| on a grid of 360 points a revolution and at tf.
double primer_flatness(const shooting_problem& shooting, const vec6& nu);

// The primer of the impulsive dual counts as constant below this flatness. The dual is
// exact to rounding where the problem is singular (the flatness measured on the ten
// random cases: at most 4e-15); a primer that varies by more selects burns by its peaks,
// and the regular path applies.
constexpr double singular_flatness_limit = 1e-9;

// Whether the impulsive optimum is a singular transfer: converged, with impulses, and
// its dual's primer flat to singular_flatness_limit. Then S = 0 throughout.
bool is_singular(const shooting_problem& shooting, const impulsive_result& impulses);

// The initial costates lambda0 = (m/c) Phi(tf, 0)^T nu of an impulsive dual nu (the
// primer's adjoint, model.md sec. 6) at mass m: m0 for the impulsive seed, mf for a
// singular transfer.
vec6 costates_of_impulsive_dual(const shooting_problem& shooting, const vec6& nu, double mass_kg);

// Burn arcs centred on the impulses, each as long as its delta-v needs at thrust T from
// the mass left after the earlier impulses (c m (1 - exp(-dv/c)) / T), shifted inside
// [0, tf], overlapping arcs merged. Empty if no impulse makes an arc. With `period_s`,
// each impulse is first spread evenly over every time at its phase, t_k + j period_s
// inside [0, tf] (see solve_singular).
burn_structure arcs_from_impulses(const transfer_problem& problem, const impulsive_result& impulses,
                                  double period_s = 0);

struct singular_solution {
  shooting_costates costates;      // S = 0 throughout, lambda_m(tf) = 1
  vecx unknowns;                   // the costates as the shooting's unknowns
  burn_structure schedule;         // the thrust, prescribed
  shooting_evaluation evaluation;  // the propagation of the costates with the schedule
  int iterations = 0;              // Gauss-Newton iterations
};

// The schedule, if one reaches the target to `tolerances` (position_tolerance_m per ROE).
// The caller has checked that the impulsive dual is singular (primer_flatness).
std::optional<singular_solution> solve_singular(const shooting_problem& shooting, const impulsive_result& impulses,
                                                const vecx& tolerances);

}  // namespace roeopt
