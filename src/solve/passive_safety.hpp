#pragma once
// Passive safety of a formation (D'Amico & Montenbruck, JGCD 29(3), 2006): the relative
// eccentricity and inclination vectors, and how close the relative orbit comes to the
// chief in the radial-normal plane, where a along-track uncertainty cannot help.
//
// With da = 0 the relative motion in the R-N plane over one revolution is
//   R(u) = -a (dex cos u + dey sin u),   N(u) = a (dix sin u - diy cos u),
// an ellipse whose smallest distance from the origin has the closed form
//   dr_RN,min = sqrt(2) a |de . di| / sqrt(de^2 + di^2 + |de + di| |de - di|)
// (the dot product and the sums of the 2-D vectors): a min(|de|, |di|) for parallel
// vectors (the e/i separation that keeps R and N from vanishing together), 0 for
// perpendicular ones. X = a_c * ROE is in metres (model.md sec. 1), so the a is in X.
#include <cmath>
#include <optional>

#include "core/types.hpp"
#include "solve/safety_report.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// The angle between the relative e and i vectors of X [deg], in [0, 180]; NaN if either
// vector is zero (no direction to compare).
double ei_separation_angle_deg(const vec6& roe_m);
// The closed-form minimum R-N distance of X's relative orbit [m] (above; da ignored).
double min_rn_distance_m(const vec6& roe_m);

// The figures of a plan whose costates are known (NaN figures otherwise): at tf from the
// plan's final ROE, and along the transfer the smallest closed-form value of the
// instantaneous ROE X(t). The path is sampled at 64 points per revolution (at least 65)
// plus both sides of every switch; then around each of the three lowest local minima of
// those samples the neighbouring interval is resampled at 32 subintervals, repeatedly,
// until the spacing is below 1e-3 s (X(t) is continuous and piecewise smooth, so this
// converges to the local minimum of each bracket; a dip narrower than the first spacing
// between two samples that are not among the three lowest minima can be missed).
// With a requirement, a plan that comes closer gets a warning in result.warnings.
safety_report assess_passive_safety(const transfer_problem& problem, const solver_options& options,
                                    const solve_result& result, const safety_options& safety);
// assess_passive_safety into result.safety, with the warning.
void add_passive_safety(const transfer_problem& problem, const solver_options& options, const safety_options& safety,
                        solve_result& result);

}  // namespace roeopt
