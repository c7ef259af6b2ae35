#pragma once
// A proven bound on the error of 8-point Gauss-Legendre on one piece of the
// certificate's integrals (method.md, step 6). The integrands are
//   f(t) = phi(t) max(0, +-(s(t) - 1)),  s = |p(t)|, p(t) = primer_map(t) lambda0,
// on pieces where the sign of s - 1 does not change (they are split at its roots), so
// that f = +-phi (s - 1) there, with phi(t) = constant + thrust_coefficient T / m(t) and
// m(t) linear in t (the mass on a burn, constant on a coast).
//
// The bound is Trefethen's (Approximation Theory and Approximation Practice, Thm 19.3):
// for g analytic in the Bernstein ellipse E_rho of [a, b] (foci a and b, semi-axes
// summing to rho (b - a) / 2) with |g| <= M there,
//   |integral_a^b g - Gauss_n(g)| <= (b - a)/2 * 64 M / (15 (1 - rho^-2) rho^(2n)).
// Gauss is exact on constants, so g = f - f(t_mid) serves. s continues analytically
// as sqrt(p(z)^T p(z)) wherever Re p^T p > 0, and planner_model::primer_remainder_bound
// bounds p(z) - p(t_mid) - (z - t_mid) p'(t_mid) on the ellipse in closed form, so M
// follows from p(t_mid), p'(t_mid) and that remainder alone, with no sampling. The
// best of a few rho is taken; where no ellipse keeps Re p^T p > 0 (p near zero), the
// real-line bound 2 (b - a) sup |f - f(t_mid)| is used.
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>

#include "dynamics/planner_model.hpp"
#include "dynamics/thrust_availability.hpp"

namespace roeopt {

// phi(t) = constant + thrust_coefficient * thrust_N / m(t), m(t) = mass_mid_kg -
// flow_kg_s (t - t_mid); phi >= 0 on the piece.
struct piece_factor {
  double constant = 0;
  double thrust_coefficient = 0;
  double thrust_N = 0;
  double mass_mid_kg = 1;
  double flow_kg_s = 0;
  bool zero() const { return constant == 0 && thrust_coefficient == 0; }
  double value(double t_s, double t_mid_s) const {
    return constant + thrust_coefficient * thrust_N / (mass_mid_kg - flow_kg_s * (t_s - t_mid_s));
  }
};

struct gauss_piece {
  double start_s, end_s;
  // Ends that are computed roots of s = 1 (0, 1 or 2), each within root_tolerance_s of
  // the true root: f is integrated as +-phi (s - 1) on a sliver of that width where
  // the true integrand is 0.
  int root_ends = 0;
  double root_tolerance_s = 0;
};

// |integral of f over the piece - 8-point Gauss| <= the truncation bound above, plus
// the sliver at each root end, plus an allowance for the rounding of the node values
// (64 ulps of |B| |Phi(0, t)| |lambda0| per node, twice the value at the piece's middle
// for its variation over a piece of at most 1/32 revolution, and 8 ulps of phi's terms
// where they cancel). `mid` is
// model.expand_primer(lambda0, t_mid).
double gauss_error_bound(const planner_model& model, const planner_model::primer_expansion& mid, double lambda0_norm,
                         const gauss_piece& piece, const piece_factor& phi);

// The same bound in two steps: the primer's part (its value, rate and Taylor remainders
// on the piece's ellipses and discs), which does not depend on phi, then the bound for
// one phi. A caller bounding one piece for several factors (the two integrands of the
// certificate; the reach support at several thrusts) forms the first once; the bound is
// the same double as the one-step call's.
struct gauss_primer_bounds {
  static constexpr std::size_t ellipses = 9;
  static constexpr std::array<double, ellipses> rho{1.1, 1.2, 1.35, 1.5, 2.0, 3.0, 5.0, 8.0, 13.0};
  double half_length_s = 0;                   // r = (end - start) / 2; no bound is needed where r <= 0
  double s_mid = 0, rate = 0, growth = 0;     // |p|, |p'|, |p . p'| at t_mid
  std::array<double, ellipses> semi_major{};  // E_rho's semi-major axis [s]
  // A bound on |s(z) - s(t_mid)| on E_rho; NaN where Re p^T p > 0 is not proven there.
  std::array<double, ellipses> s_deviation{NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  double remainder_r = 0, remainder_2r = 0;  // on the discs of radius r and 2r
  double primer_scale = 0;                   // the nodes' rounding scale
};
gauss_primer_bounds gauss_primer_terms(const planner_model& model, const planner_model::primer_expansion& mid,
                                       double lambda0_norm, double start_s, double end_s);
double gauss_error_bound(const gauss_primer_bounds& primer, const gauss_piece& piece, const piece_factor& phi);

// A proven upper bound on the integral over [a_s, b_s] (inside a penumbra span: nu's
// partial pieces) of nu(t) g(t), g = s - 1 (sign +1), 1 - s (sign -1) or s (sign 0),
// s = |p(t)|, p(t) = primer_map(t) lambda0, from nu's moments about the middle and the
// primer's expansion there (model.md sec. 6, eq. S1): one primer expansion for the whole
// span, where the Gauss pieces need one for every cut of every partial piece.
// remainder_scale multiplies the second-order terms (the Taylor remainder's bound and
// the curvature of the norm): 1 for the proof; the tests set it below 1 to show the
// bound then fails.
double penumbra_span_bound(const planner_model& model, const vec6& lambda0, const thrust_availability& available,
                           double a_s, double b_s, int sign, double remainder_scale = 1);
// The same for two integrands nu(t) phi_k(t) g(t) at once (one expansion), phi_k >= 0
// constant on each of nu's pieces' parts [lo_s, hi_s] inside [a_s, b_s]: weights(lo_s, hi_s).
using span_weights = std::function<std::array<double, 2>(double lo_s, double hi_s)>;
std::array<double, 2> penumbra_span_bounds(const planner_model& model, const vec6& lambda0,
                                           const thrust_availability& available, double a_s, double b_s, int sign,
                                           const span_weights& weights, double remainder_scale = 1);

}  // namespace roeopt
