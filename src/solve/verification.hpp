#pragma once
// The verification of an answer (method.md, step 5) and the other propagations of a
// reported result: the samples of its trajectory. Internal to src/solve: solver.cpp
// runs verify() on every answer; verify_solution and sample_trajectory (solver.hpp) are
// the public entry points.
#include "ocp/shooting.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// Fills r.checks from an independent propagation of `costates` (and, for a singular
// transfer, its `prescribed` schedule): r's switch list, thrust at the start and
// optimality gap are checked against it.
void verify(const transfer_problem& problem, const solver_options& options, const shooting_problem& shooting,
            const shooting_costates& costates, solve_result& r, const burn_structure* prescribed = nullptr);

// The plan's propagated states at sorted `times_s` in [0, tf]: one propagation of its
// costates, following its prescribed schedule for a singular transfer; for a converged
// free drift (no burn, no costates) X(t) = Phi(t, 0) X0 at the initial mass. Empty when
// the result has no costates otherwise or the propagation fails.
std::vector<propagated_sample> sample_plan(const transfer_problem& problem, const solver_options& options,
                                           const solve_result& result, const std::vector<double>& times_s);

// The thrust angles of an RTN direction p (eqs. 122-123): alpha in the orbit plane from
// the along-track axis towards the radial one, beta out of the plane [rad].
void thrust_angles(const vec3& p, double& alpha, double& beta);

}  // namespace roeopt
