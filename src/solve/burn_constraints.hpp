#pragma once
// The fuel optimum under operational burn constraints (config `operations:`): every burn
// at least min_burn_s and at most max_burn_s long, every coast between two burns at least
// min_coast_s long, and at most max_on_s of burn in any window of window_s (the duty
// cycle, sliding: every window start in [0, tf - window_s]).
//
// The method is an active-set method on the multiple-arc system (thesis eqs. 130-141; the
// multiple-arc Newton of solve/multi_arc.hpp): the costates and the switch times are the
// unknowns, the thrust points along the primer on every burn (the maximum principle's
// direction holds on any arc whose ends are fixed), and each switch satisfies either
// S(t_i) = 0 (free) or is touched by a held constraint. Every held constraint is linear
// in the switch times: an arc held at its limit (its length), or a duty window held at
// its budget (a window holding burns p..q whole: the sum of their lengths = max_on_s; a
// window whose edges lie inside burns p < q: the sum of the coasts between them =
// window_s - max_on_s; these are the local maxima of the window's burn time in its
// start). With A the held constraints' coefficients, the equations are the held values
// and the stationarity of m(tf) along A's null space (d m(tf)/dt_i = s_i T S(t_i), s_i =
// +1 where a burn ends, -1 where one starts; a run of held arcs strictly inside (0, tf)
// gives its translation, sum_i s_i S(t_i) = 0). The KKT multipliers then follow from the
// stationarity of every touched switch, and must be >= 0 (else the hold is released and
// the system re-solved); a free arc that breaks a limit, or a window over its budget, is
// held (and the system re-solved). A window held whole that leaves too little burn time
// is retried with its burns pulled apart (the window straddling them). An active set met
// again (a window released for its sign, broken again without it, at the kink where it
// meets a held straddling window) is left by a pivot along the move its negative
// multiplier prices, to the first limit the move meets.
//
// A burn of the unconstrained optimum shorter than min_burn_s is either stretched to it
// (held) or removed (shrunk by continuation, then merged), a coast shorter than
// min_coast_s either stretched or removed (its two burns merged), a burn longer than
// max_burn_s either held at it or split into more burns (always split without
// min_coast_s); every combination is solved (up to 6 such arcs; beyond that the two
// uniform choices) and the cheapest plan that meets every condition is kept. If none
// converges, the schedules with a removed coast are tried again with a coast opened
// before the first burn, after the last, or both (a Newton homotopy on the whole system):
// merged coasts add burn time that burns pinned at 0 and tf cannot shed. A schedule
// that cannot burn the time the certified dual bound implies every plan needs is refused
// before it is solved.
//
// With a fixed thrust availability nu(t) (the chief's shadow) the limits apply to the
// burns as flown, the arcs of S > 0 clipped to nu > 0: an unconstrained optimum whose
// flown burns meet them is kept, and the active set runs only where nu = 1 on every burn
// (before and after), since it moves arcs between roots of S and prices each switch at
// the full thrust; otherwise the result is failed, saying so.
//
// The unconstrained dual bound stays a valid lower bound: the result's optimality gap is
// against it and includes the penalty.
#include "solve/operations_report.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// The constrained optimum in place of `result` (an unconstrained solve of `problem`),
// with result.operations filled. An unconstrained optimum that meets every constraint
// is kept as it is. A converged result stays converged only if the constrained plan
// meets its conditions (free switches S = 0, limits and windows held, multipliers >= 0,
// every window within its budget); otherwise the status is failed with the reason. Infeasible and failed results
// are left as they are (with the report saying so).
void apply_operations(const transfer_problem& problem, const solver_options& options,
                      const operations_options& operations, solve_result& result);

// solve() then apply_operations() (nothing more when !operations.enabled).
solve_result solve_operational(const transfer_problem& problem, const solver_options& options,
                               const std::optional<costate_guess>& guess, const operations_options& operations);

// The largest burn time in any window of window_s inside [0, tf] of the thrust arcs
// `burns_s` ([[start, end], ...], sorted) [s]: the on-time of a window is piecewise
// linear in its start, so the maximum is at a start where an edge of the window meets
// an edge of an arc.
double max_window_on_time_s(const std::vector<std::array<double, 2>>& burns_s, double window_s, double tf_s);

}  // namespace roeopt
