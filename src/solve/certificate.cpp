// The certificate of an answer (README, Method step 6; solve/certificate.hpp).
#include "solve/certificate.hpp"

namespace roeopt {

void certify(const transfer_problem& problem, const convex_companion& companion, const shooting_problem& shooting,
             const shooting_costates& costates, const dual_solution& dual, solve_result& r) {
  // Certified lower bound: with |u| <= T/mf the problem is a relaxation of the exact
  // one (m(t) >= mf), so any nu gives D(nu) <= optimal delta-v. nu candidates: the
  // converged costates (nu = c lambda(tf) / mf) and the companion's optimum.
  const double umax_relaxed = problem.thrust_N / r.final_mass_kg;
  vecx nu = (problem.exhaust_velocity_mps / r.final_mass_kg) *
            (shooting.model().transition(problem.duration_s, 0.0).transpose().inverse() * costates.lambda0)
                .head(problem.dimension);
  // The gap of the transfer flown, against the cheapest transfer to where it lands (it
  // misses the target by up to the Newton tolerance): Delta-v - D(nu; d_flown) as the
  // integral of a non-negative function, never negative. Against the requested target
  // instead, Delta-v - dual_bound differs from it by nu^T (terminal error), which near
  // the free drift (Delta-v ~ 4e-4 m/s, 1e-6 m off) is -1.6e-6 of Delta-v: a negative
  // "gap" that said nothing about optimality.
  const flown_certificate certificate =
      companion.certify_flown(nu, umax_relaxed, {r.thrust_on_at_start, r.switch_times_s, problem.thrust_N});
  r.dual_bound_mps = certificate.dual_value_mps;
  r.dual_bound_error_mps = certificate.quadrature_error_mps;
  if (dual.ok) {
    const dual_lower_bound companion_bound = companion.exact_value(dual.nu, umax_relaxed);
    if (companion_bound.value_mps > r.dual_bound_mps) {
      r.dual_bound_mps = companion_bound.value_mps;
      r.dual_bound_error_mps = companion_bound.quadrature_error_mps;
    }
  }
  r.optimality_gap = certificate.gap_mps / r.delta_v_mps;
}

}  // namespace roeopt
