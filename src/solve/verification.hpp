#pragma once
// The verification of an answer (README, Method step 5) and the other propagations of a
// reported result: the samples of its trajectory. Internal to src/solve: solver.cpp
// runs verify() on every answer; verify_solution and sample_trajectory (solver.hpp) are
// the public entry points.
#include "ocp/shooting.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// The Odeint and panel settings the options ask for.
integration_settings integration_from(const solver_options& options);

// Thrust angles (alpha from t towards r, beta out of plane; eqs. 122-123) of a primer.
void thrust_angles(const vec3& p, double& alpha, double& beta);

// Fills r.checks from an independent propagation of `costates` (and, for a singular
// transfer, its `prescribed` schedule): r's switch list, thrust at the start and
// optimality gap are checked against it.
void verify(const transfer_problem& problem, const solver_options& options, const shooting_problem& shooting,
            const shooting_costates& costates, solve_result& r, const burn_structure* prescribed = nullptr);

}  // namespace roeopt
