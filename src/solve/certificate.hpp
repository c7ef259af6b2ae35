#pragma once
// Step 6 of solve() (method.md, step 6: the certificate), internal to src/solve: the
// convex companion's lower bound on the optimal delta-v and the flown transfer's
// optimality gap (convex_dual.hpp: exact_value, certify_flown, defined in
// certificate.cpp with this), applied to an answer.
#include "ocp/shooting.hpp"
#include "solve/convex_dual.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// Fills r's dual_bound_mps, dual_bound_error_mps and optimality_gap: the bound is the
// larger of D(nu) over the converged costates' nu and the companion's optimum `dual`
// (when it converged), each less its proven quadrature error. r must already hold the
// flown transfer (final mass, delta-v, switches, thrust at the start).
void certify(const transfer_problem& problem, const convex_companion& companion, const shooting_problem& shooting,
             const shooting_costates& costates, const dual_solution& dual, solve_result& r);

}  // namespace roeopt
