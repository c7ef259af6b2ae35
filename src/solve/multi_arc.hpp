#pragma once
// The rescue of a solve whose single shooting has no usable basin: a smoothing
// homotopy finds the burn structure, a multiple-arc Newton (thesis 4.2.3, eqs.
// 130-141: the switch times among the unknowns, S(t_i) = 0 among the equations)
// solves with that structure, and the exact single shooting confirms it.
//
// Where it is needed (measured on sweeps/rephasing-map.yaml): near the free drift at
// thrust 100-2500 times the minimum, the optimum is a few burns of 0.4-25 s near t = 0
// and t = tf, and |q| is flat to 1e-9 over the first and last 25 s, so that the
// extra burn at a hump of |q| 18 s from either end appears or vanishes for changes of
// the costates of 1e-9. Single shooting then sees a Jacobian of condition 1e13 whose
// columns for lambda_a and lambda_ex coincide, and its Newton steps cycle between
// structures; in the multiple-arc system the burns' effect is a smooth function of
// their end times.
#include <utility>
#include <vector>

#include "core/types.hpp"
#include "ocp/shooting.hpp"
#include "solve/damped_newton.hpp"

namespace roeopt {

// The structure a solution of the smoothed problem (evaluate_smoothed at `width`)
// points to, from c S(t) ~ |q(t)| - lambda_m0 on a grid of 10000 points a revolution:
// burns where c S > 0 (root to root), plus a burn at each hump of c S between grid
// points or within 6 widths below zero, minus a coast at each dip between grid points
// or within 6 widths above zero; a blurred arc gets the throttle's integrated length
// (of sigma or 1 - sigma), centred on the extremum or anchored at the end it sits at.
burn_structure structure_of_smoothed(const shooting_problem& shooting, const vecx& unknowns, double width);
// Its limit at width -> 0: the exact structure of the costates `unknowns` (the throttle
// a step, only burns hidden between grid points added).
burn_structure exact_structure(const shooting_problem& shooting, const vecx& unknowns);

// The structure with an arc inserted where `unknowns` violate it: a short burn at the
// largest c S > 0 inside each coast, a short coast at the smallest c S < 0 inside each
// burn (a quarter of the violated region or of the shortest arc of that kind, the
// shorter). The multiple-arc Newton then grows or shrinks them (an active-set step).
burn_structure insert_violated_arcs(const shooting_problem& shooting, const vecx& unknowns,
                                    const burn_structure& structure);

// The structure of burn arcs (start, end) inside [0, tf], in any order: overlapping arcs
// merged, arcs shorter than 1e-6 s dropped.
burn_structure structure_of_arcs(const std::vector<std::pair<double, double>>& arcs, double tf);

// max over t of c S(t) ~ |q(t)| - lambda_m0 on the grid of structure_of_smoothed.
double peak_switching(const shooting_problem& shooting, const vecx& unknowns);

struct multi_arc_outcome {
  newton_outcome newton;  // on [unknowns, switch times]
  vecx unknowns;          // the shooting unknowns part, for the exact single shooting
  burn_structure structure;
  bool converged() const { return newton.status == newton_status::converged; }
};

// Damped Newton on [u, t_1..t_k] for [terminal residual, c S(t_i)] with the burn
// structure prescribed (shooting_problem::evaluate_structured). tolerances: the
// shooting's (one per residual); c S(t_i) is solved to switching_tolerance.
// Columns for u from the variational equations, for t_i by central differences.
multi_arc_outcome solve_multi_arc(const shooting_problem& shooting, const vecx& unknowns,
                                  const burn_structure& structure, const vecx& tolerances, double switching_tolerance,
                                  const newton_settings& settings);

}  // namespace roeopt
