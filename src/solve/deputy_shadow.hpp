#pragma once
// The plan in the deputy's own shadow (config eclipse.shadow_of: deputy; model.md sec. 13).
//
// The chief's shadow edges are not the deputy's: an edge crosses the two spacecraft about
// separation / speed apart (case B's 5-10 km: ~1.3 s an edge), and a plan that thrusts
// in the chief's sunlight loses or gains those seconds in flight. nu(t) stays a known
// function of time (no costate jumps: Pontryagin's principle as with the chief's shadow),
// but it is taken along the planned deputy path: solve with the chief's shadow, map the
// planned relative trajectory to the deputy's inertial position (the map of the truth
// flight and the exports: deputy_cartesian_state of the chief's mean elements at t,
// solve/plan_export.hpp), find that path's shadow edges as roots, re-solve warm-started
// with that nu, and repeat until the edges move by less than edge_tolerance_s. The plan
// moves the path by metres when the edges move by a second, so each round shrinks the
// edges' change by orders of magnitude: 1-3 rounds.
#include <memory>
#include <optional>

#include "dynamics/eclipse.hpp"
#include "solve/burn_constraints.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// The planned deputy path's shadow: the plan's ROE sampled from one propagation (every
// 1/256 revolution, at its switches and at its nu's edges, where the ROE's rate jumps),
// interpolated linearly between samples (error <= h^2/8 |X''|: 1.3 cm at h = 23 s and
// 1e-4 m/s^2, an edge moved by 2 microseconds) and mapped to ECI; the edges are the
// roots of the shadow functions along it (eclipses_along) with the chief's bounds
// widened by the sampled separation (times 1.5, plus 100 m) and a relative speed of
// 4 n times that. `plan` must have costates (a converged solve); its own nu is
// as_planned(problem, plan)'s. Throws std::runtime_error when the propagation fails.
eclipse_timeline deputy_eclipses(const transfer_problem& problem, const solver_options& options,
                                 const solve_result& plan, eclipse_model model, double epoch_julian_date);

// The rounds' stop: the largest change of an edge (an entry or exit of the penumbra or
// umbra, or of the cylinder) between two rounds [s], and the most rounds tried.
inline constexpr double edge_tolerance_s = 1e-3;
inline constexpr int max_shadow_rounds = 8;

// solve_operational, then, with shadow_of deputy and a shadow, the rounds above from the
// problem's nu (or, when given, from `start`: the nu of a neighbouring plan, as the
// refinement's re-plans use). The result's planned_shadow is the deputy path's timeline
// of the last plan (with its rounds); a round whose solve fails ends the rounds with that
// solve's answer. Without them, solve_operational's answer unchanged.
solve_result solve_in_shadow(const transfer_problem& problem, const solver_options& options,
                             const std::optional<costate_guess>& guess, const operations_options& operations,
                             eclipse_model model, shadow_body shadow_of, double epoch_julian_date,
                             const std::shared_ptr<const eclipse_timeline>& start = nullptr);

}  // namespace roeopt
