#pragma once
// Judging a planner answer against real dynamics (model.md sec. 9) and closing the
// loop: the converged manoeuvre is flown in nonlinear two-body or J2 dynamics
// (dynamics/truth_propagation.hpp) and, with refinement, re-planned with its target
// shifted by minus the accumulated truth miss until the real manoeuvre lands.
#include <optional>
#include <string>
#include <vector>

#include "dynamics/orbital_elements.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// The chief's mean elements at t = 0 (M = theta0 - omega) as the truth flight takes them.
keplerian_elements chief_elements(const chief_orbit& chief);

// Flies `plan` (its switch times and the thrust direction of its primer, model.md sec. 4)
// from the problem's initial ROE and reports the miss against the problem's target.
// With `shadow` on, the deputy thrusts nu T where nu is the lit fraction at its own
// position (the Sun at epoch_julian_date + t); without, a restricted problem's thrust is
// its planned nu(t) T (problem.availability).
truth_report fly_plan(const transfer_problem& problem, const solve_result& plan, truth_model model, int samples = 0,
                      eclipse_model shadow = eclipse_model::none, double epoch_julian_date = 0);
// The same with the flight sampled at the given times (non-decreasing, within [0, tf]).
truth_report fly_plan(const transfer_problem& problem, const solve_result& plan, truth_model model,
                      const std::vector<double>& sample_times_s, eclipse_model shadow = eclipse_model::none,
                      double epoch_julian_date = 0);

// solve(), then, if truth.enabled, the truth check and, if truth.refine, refinement:
// the reported solution is the refined one, its top-level terminal error the planner's
// against its shifted target; result.truth holds the real miss against the original
// target. With refinement the status is converged only if the last planner solve
// passes every check and the truth miss is within truth.tolerance_m. A flight that
// fails (e.g. an orbit reaching the Earth) makes the status failed, with its message.
// With operations constraints (solve/burn_constraints.hpp), every planner solve is the
// constrained one (solve_operational).
solve_result solve_with_truth(const transfer_problem& problem, const solver_options& options,
                              const std::optional<costate_guess>& guess, const truth_options& truth,
                              const operations_options& operations = {});

// Inputs outside the planner model's domain, one sentence each pointing to the truth
// check that measures the error (solve() stores them in solve_result::warnings).
std::vector<std::string> domain_warnings(const transfer_problem& problem);

}  // namespace roeopt
