#pragma once
// Mean <-> osculating Keplerian elements under J2 (model.md sec. 11): the first-order
// Brouwer-Lyddane map of Schaub and Junkins, Analytical Mechanics of Space Systems,
// appendix F (eqs. F.1-F.22; Basilisk's clMeanOscMap), and its exact inverse by iteration.
//
// Domain: elliptic orbits (0 <= e < 1), away from the critical inclination (the map divides
// by 1 - 5 cos^2 i) and, for e > 0, away from the equator (it divides by tan i). Outside it
// the functions throw std::domain_error with a message naming the cause; they never return
// NaN. Angles of the results are in [0, 2 pi); at a result with e = 0 the argument of
// perigee is 0 (orbital_elements.hpp conventions).
#include "dynamics/orbital_elements.hpp"

namespace roeopt {

// One evaluation of the first-order map, gamma2 = sgn (J2/2) (R_E/a)^2 (eqs. F.1-F.2):
// sgn = +1 maps mean to osculating elements (this is the definition of the map used here);
// sgn = -1 is its first-order inverse, off by O(gamma2^2) (centimetres to tens of metres in
// position, model.md sec. 11). Throws std::domain_error: |1 - 5 cos^2 i| < 1e-6, or the
// 1/(1 - 5 cos^2 i) terms of size gamma2 e / (1 - 5 cos^2 i) no longer small (> 1e-2);
// e > 0 with sin i < 1e-6; e < 0 or e >= 1; a <= 0; |sgn| != 1.
keplerian_elements brouwer_lyddane_map(const keplerian_elements& elements, double sgn);

// Mean -> osculating: brouwer_lyddane_map(mean, +1).
keplerian_elements mean_to_osculating(const keplerian_elements& mean);

struct mean_conversion_info {
  int iterations = 0;           // fixed-point iterations used (the sgn = -1 start not counted)
  double final_correction = 0;  // largest last correction, in units of a (a), rad (angles), - (e-vector)
};

// Osculating -> mean: the exact inverse of mean_to_osculating, so that
// mean_to_osculating(osculating_to_mean(x)) == x to rounding. Fixed-point iteration
// mean_{k+1} = mean_k + (osc - mean_to_osculating(mean_k)) in the nonsingular variables
// (a, u = omega + M, e cos omega, e sin omega, i, Omega) (model.md sec. 11: a fixed point in
// (e, omega) converges badly at e ~ 1e-3), started from brouwer_lyddane_map(osc, -1); it
// contracts by O(gamma2) per iteration and stops when the correction is below 1e-15 a in a
// and 1e-14 in the other variables. Throws std::domain_error as the map does (and for
// sin i < 1e-6 whatever e: the mean orbit of a near-equatorial osculating orbit has e > 0),
// std::runtime_error when 30 iterations do not converge.
keplerian_elements osculating_to_mean(const keplerian_elements& osculating, mean_conversion_info* info = nullptr);

// The nonsingular variables of osculating_to_mean's iteration, (a [m], u = omega + M,
// e cos omega, e sin omega, i, Omega), u and Omega wrapped to (-pi, pi].
vec6 nonsingular_elements(const keplerian_elements& elements);

// d(osculating)/d(mean) of mean_to_osculating at `mean`, in the nonsingular variables
// above: fourth-order central differences (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / 12h with
// h = 2e-3 a in a and 2e-3 in the others (i's step shrunk to stay inside (0, pi)). The map
// is mean + O(gamma2) terms of frequency at most 3 in the angles (F.7-F.13), smooth in the
// e-vector (Lyddane's recombination): the truncation, ~gamma2 3^5 h^4 / 30 ~ 6e-14, and the
// rounding of the angles' values (~4e-16 rad over 12h / 18), ~3e-13, both far below the
// map's own first-order error. Because osculating_to_mean is the map's exact inverse,
// the inverse of this matrix is the Jacobian of osculating_to_mean at the osculating
// image of `mean` (the inverse function theorem): what a response of the mean elements to
// a change of the osculating ones needs, without iterating the inverse map. Throws as
// mean_to_osculating does.
mat6 mean_to_osculating_jacobian(const keplerian_elements& mean);

}  // namespace roeopt
