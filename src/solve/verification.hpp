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

}  // namespace roeopt
