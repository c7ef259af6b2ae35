#pragma once
// The power-limited bound (Leitmann; Prussing, JGCD 16(2), 1993). An engine running at
// jet power eta_e P while it thrusts, at any exhaust velocity, loses mass as
//   d(1/m)/dt = |a|^2 / (2 eta_e P)    (a constant-c engine at full power: equality;
//                                        throttled to u < 1: >, since a^2 = u^2 T^2 / m^2),
// so 1/m_f >= 1/m0 + J / (2 eta_e P) with J = integral |a|^2 dt, and J >= J*, the
// minimum energy of the planner's linear plant dX/dt = A X + B(t) a:
//   J* = d^T G^-1 d,  G = integral_0^tf M(t) M(t)^T dt,  M(t) = Phi(tf, t) B(t),
// d = Xf - Phi(tf, 0) X0, reached by a*(t) = M(t)^T G^-1 d. No constant-Isp transfer at
// the same power uses less propellant than m0 - 1 / (1/m0 + J* / (2 eta_e P)).
#include "ocp/problem.hpp"
#include "solve/solver.hpp"

namespace roeopt {

struct minimum_energy {
  bool ok = false;
  // A proven lower bound on J* [m^2/s^3]: for every multiplier v, J* >= 2 v^T d - v^T G v
  // (J* is that concave function's maximum), evaluated at v = nu with v^T G v from the
  // quadrature plus its error bound.
  double energy_m2_s3 = NAN;
  // The bound on |v^T (G - G_quadrature) v| subtracted above [m^2/s^3]: the Gauss
  // truncation bound of every panel (Trefethen, Approximation Theory and Approximation
  // Practice, Thm 19.3, on the primer's analytic continuation, planner_model::
  // primer_remainder_bound) plus 64 ulps of the sum for rounding.
  double error_bound_m2_s3 = NAN;
  vec6 multiplier = vec6::Zero();  // nu = G^-1 d: a*(t) = M(t)^T nu [1/(m s)]
  mat6 gramian = mat6::Zero();     // G by the quadrature [m^2 / (m^2/s^3)] (planar: its 4 x 4 block)
  int panels = 0;                  // Gauss panels used (8 nodes each)
};

// J* of the transfer `d` over [0, tf_s] of `model` (planar: its 4 in-plane entries).
// Panels of 1/8 revolution, halved until the error bound is below 1e-10 J (at most 4
// times); J* = 0 for d = 0; ok = false where G is singular (not controllable over tf).
minimum_energy minimum_energy_transfer(const planner_model& model, double tf_s, int dimension, const vec6& d);
minimum_energy minimum_energy_transfer(const transfer_problem& problem);

// The propellant no engine at jet power `jet_power_W` can undercut, for `energy_m2_s3`:
// m0 - 1 / (1/m0 + J / (2 eta_e P)) [kg].
double power_limited_propellant_kg(double mass_kg, double energy_m2_s3, double jet_power_W);

// What solve() adds to a result where the thrust comes from a power supply (else
// nothing): the generator's mass, the payload, J* and the bound; and the check of a
// converged answer's propellant against the bound, allowing for its terminal miss and
// the mass's integration: below it, the result is failed (termination
// verification_failed, the message and a warning saying so).
void apply_power_supply(const transfer_problem& problem, solve_result& r);

}  // namespace roeopt
