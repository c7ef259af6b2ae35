#include "solve/gauss_error_bound.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/gauss_legendre.hpp"

namespace roeopt {
namespace {

// Over the disc |z - t_mid| <= radius: |phi(z)| <= sup and |phi(z) - phi(t_mid)| <= deviation,
// from |T/m(z) - T/m_mid| = T flow |z - t_mid| / (m_mid |m(z)|) and |m(z)| >= m_mid - flow radius.
bool factor_bounds(const piece_factor& phi, double radius, double& sup, double& deviation) {
  const double lightest = phi.mass_mid_kg - phi.flow_kg_s * radius;
  if (!(lightest > 0)) return false;
  deviation = std::abs(phi.thrust_coefficient) * phi.thrust_N * phi.flow_kg_s * radius / (phi.mass_mid_kg * lightest);
  sup = std::abs(phi.constant + phi.thrust_coefficient * phi.thrust_N / phi.mass_mid_kg) + deviation;
  return true;
}

constexpr int gauss_points = 8;  // shooting_detail's gauss_nodes

// (1 - rho^-2) rho^(2 gauss_points) for each ellipse, by the same expressions (std::pow
// included) the bound once evaluated per piece: the same doubles, computed once.
const std::array<double, gauss_primer_bounds::ellipses>& ellipse_denominators() {
  static const std::array<double, gauss_primer_bounds::ellipses> denominators = [] {
    std::array<double, gauss_primer_bounds::ellipses> d{};
    for (std::size_t k = 0; k < d.size(); ++k) {
      const double rho = gauss_primer_bounds::rho[k];
      d[k] = (1 - 1 / (rho * rho)) * std::pow(rho, 2 * gauss_points);
    }
    return d;
  }();
  return denominators;
}

}  // namespace

gauss_primer_bounds gauss_primer_terms(const planner_model& model, const planner_model::primer_expansion& mid,
                                       double lambda0_norm, double start_s, double end_s) {
  gauss_primer_bounds out;
  const double r = 0.5 * (end_s - start_s);
  out.half_length_s = r;
  if (!(r > 0)) return out;
  out.s_mid = mid.value.norm();
  out.rate = mid.rate.norm();
  out.growth = std::abs(mid.value.dot(mid.rate));
  const double s_mid = out.s_mid, rate = out.rate, growth = out.growth;
  // On E_rho, z - t_mid = x + i y with |x| <= semi_major, |y| <= semi_minor. With P(z) =
  // p_mid + (z - t_mid) p'_mid and |R| <= remainder (its Taylor remainder bound): p^T p = P^T P + 2 P^T R + R^T R,
  // Re P^T P = s_mid^2 + 2 x (p.p') + (x^2 - y^2) |p'|^2 (the last at least -b^2 |p'|^2),
  // |p^T p - s_mid^2| <= 2 a |p.p'| + a^2 |p'|^2 + 2 |P| remainder + remainder^2, and |sqrt(Q) - s_mid|
  // = |Q - s_mid^2| / |sqrt(Q) + s_mid| with Re sqrt(Q) >= sqrt(Re Q).
  for (std::size_t k = 0; k < gauss_primer_bounds::ellipses; ++k) {
    const double rho = gauss_primer_bounds::rho[k];
    const double semi_major = 0.5 * r * (rho + 1 / rho), semi_minor = 0.5 * r * (rho - 1 / rho);
    out.semi_major[k] = semi_major;
    const double remainder = model.primer_remainder_bound(mid, semi_major);
    const double linear_max = s_mid + semi_major * rate;
    const double cross = 2 * linear_max * remainder + remainder * remainder;
    // The real part's linear-quadratic term in x, s_mid^2 + 2 x (p.p') + x^2 |p'|^2, at its
    // least over |x| <= semi_major (its vertex, or the end nearer it).
    const double vertex = rate > 0 ? growth / (rate * rate) : INFINITY;
    const double along = vertex <= semi_major
                             ? s_mid * s_mid - growth * vertex
                             : s_mid * s_mid - 2 * semi_major * growth + semi_major * semi_major * rate * rate;
    const double re_min = along - semi_minor * semi_minor * rate * rate - cross;
    if (!(re_min > 0)) continue;  // no bound from this ellipse (s_deviation stays NaN)
    const double spread = 2 * semi_major * growth + semi_major * semi_major * rate * rate + cross;
    out.s_deviation[k] = spread / (s_mid + std::sqrt(re_min));  // >= |s(z) - s_mid| on E_rho
  }
  out.remainder_r = model.primer_remainder_bound(mid, r);
  out.remainder_2r = model.primer_remainder_bound(mid, 2 * r);
  out.primer_scale = 2 * (mid.control_norm + r * mid.control_rate_norm) * mid.transition_norm * lambda0_norm;
  return out;
}

double gauss_error_bound(const gauss_primer_bounds& primer, const gauss_piece& piece, const piece_factor& phi) {
  const double r = primer.half_length_s;
  if (!(r > 0) || phi.zero()) return 0;
  const double s_mid = primer.s_mid, rate = primer.rate;
  const double excess_mid = std::abs(s_mid - 1);
  double best = std::numeric_limits<double>::infinity();
  // The ellipses' bounds: |s - s_mid| <= s_deviation on E_rho (gauss_primer_terms), phi's
  // sup and deviation there (factor_bounds), so |f(z) - f(t_mid)| <= m on E_rho.
  const auto& denominators = ellipse_denominators();
  for (std::size_t k = 0; k < gauss_primer_bounds::ellipses; ++k) {
    if (std::isnan(primer.s_deviation[k])) continue;
    double sup = 0, deviation = 0;
    if (!factor_bounds(phi, primer.semi_major[k], sup, deviation)) continue;
    const double m = sup * primer.s_deviation[k] + deviation * excess_mid;  // >= |f(z) - f(t_mid)| on E_rho
    best = std::min(best, r * 64.0 / 15.0 * m / denominators[k]);
  }
  double sup_real = 0, deviation_real = 0;
  if (!factor_bounds(phi, r, sup_real, deviation_real)) return std::numeric_limits<double>::infinity();
  // The real line: |s(t) - s_mid| <= |p(t) - p_mid| <= r |p'| + remainder(r); Gauss's weights are
  // positive and sum to b - a.
  const double remainder_r = primer.remainder_r;
  best = std::min(best, 4 * r * (sup_real * (r * rate + remainder_r) + deviation_real * excess_mid));
  // Each root sliver: |f| <= sup |s'| delta there, |s'| <= |p'(t)| <= |p'_mid| + remainder(2r)/r
  // (Cauchy's estimate of the remainder's derivative on the circle of radius r).
  const double slope = rate + primer.remainder_2r / r;
  const double sliver = piece.root_ends * sup_real * slope * piece.root_tolerance_s * piece.root_tolerance_s;
  // Rounding: of the primer at the nodes (64 ulps of |B| |Phi| |lambda0|, twice the middle's
  // for the variation over the piece) and of phi itself, whose two terms cancel on the
  // last burn (umax - T/m with umax = T/mf): 8 ulps of |constant| + |T/m| times sup |s - 1|.
  const double unit_roundoff = std::numeric_limits<double>::epsilon();
  const double primer_scale = primer.primer_scale;
  const double phi_scale =
      std::abs(phi.constant) + std::abs(phi.thrust_coefficient) * phi.thrust_N / (phi.mass_mid_kg - phi.flow_kg_s * r);
  const double excess_sup = excess_mid + r * rate + remainder_r;
  const double rounding =
      2 * r * (sup_real * 64 * unit_roundoff * primer_scale + 8 * unit_roundoff * phi_scale * excess_sup);
  return best + sliver + rounding;
}

double gauss_error_bound(const planner_model& model, const planner_model::primer_expansion& mid, double lambda0_norm,
                         const gauss_piece& piece, const piece_factor& phi) {
  if (phi.zero()) return 0;
  return gauss_error_bound(gauss_primer_terms(model, mid, lambda0_norm, piece.start_s, piece.end_s), piece, phi);
}

namespace {

// A partial piece's series at t, unclamped: nu itself (thrust_availability::piece's
// integral is the series', and so are the shooting's product weights); value() clamps it
// to [0, 1] for its other readers.
double series_value(const thrust_availability::piece& p, double t_s) { return p.series(t_s); }

}  // namespace

// model.md sec. 6, eq. S1. With c the middle of [a, b], r = (b - a) / 2, p, p' at c
// (expand_primer) and rho = primer_remainder_bound(c, r) >= |p(t) - p - (t - c) p'| on
// [a, b], h = t - c, s_c = |p|, g_c = p.p' / s_c, q_c = |p'|^2 / (2 s_c):
//   s(t) <= s_c + g_c h + q_c h^2 + rho   (sqrt(A^2 + x) <= A + x / (2A)),
//   s(t) >= s_c + g_c h - rho             (|v| >= v.p / |p|; with the curvature term below),
//   |s(t) - s_c| <= |p'| r + rho,
// so with nu >= 0 and the moments N_k = integral nu h^k over [a, b],
//   integral nu (s - 1) <= (s_c - 1 + rho) N0 + g_c N1 + q_c N2, and alike for 1 - s and s,
// the lower of that and the first-order form taken. The moments by 8-point Gauss on each
// piece's part in [a, b], exact for nu h^k (degree 9); their rounding ((16 + 8 pieces)
// ulps of the terms' magnitude) and nu's series dipping below 0 (by `dip` at most, its
// Bernstein bound on each piece's part, thrust_availability::piece::series_range; there
// nu (g - bound) is at most dip times the bound's spread over g) are allowed for.
std::array<double, 2> penumbra_span_bounds(const planner_model& model, const vec6& lambda,
                                           const thrust_availability& available, double a, double b, int sign,
                                           const span_weights& weights, double remainder_scale) {
  const double c = 0.5 * (a + b), r = 0.5 * (b - a);
  std::array<double, 2> n0{}, n1{}, n2{}, largest{};  // the moments of nu times each weight
  int pieces = 0;
  double dip = 0;  // how far below 0 the series may go on [a, b]
  for (std::size_t i = available.piece_index(a); i < available.pieces().size(); ++i) {
    const auto& p = available.pieces()[i];
    if (p.t0_s >= b) break;
    const double lo = std::max(a, p.t0_s), hi = std::min(b, p.t1_s);
    if (!(hi > lo)) continue;
    const std::array<double, 2> w = weights(lo, hi);
    const double half = 0.5 * (hi - lo), mid = 0.5 * (hi + lo);
    for (std::size_t j = 0; j < gauss_nodes.size(); ++j) {
      const double t = mid + half * gauss_nodes[j], h = t - c;
      const double wnu = half * gauss_weights[j] * series_value(p, t);
      for (int k = 0; k < 2; ++k) {
        n0[k] += w[k] * wnu;
        n1[k] += w[k] * wnu * h;
        n2[k] += w[k] * wnu * h * h;
      }
    }
    for (int k = 0; k < 2; ++k) largest[k] = std::max(largest[k], w[k]);
    dip = std::max(dip, -p.series_range(lo, hi)[0]);
    ++pieces;
  }
  const planner_model::primer_expansion e = model.expand_primer(lambda, c);
  const double s_c = e.value.norm(), rate = e.rate.norm();
  const double rho = remainder_scale * model.primer_remainder_bound(e, r);
  const double flat = rate * r + rho;  // |s - s_c| on [a, b]
  const double offset = sign > 0 ? s_c - 1 : sign < 0 ? 1 - s_c : s_c;
  // The first-order form (a bound on g: offset + flat), and the second-order one where it
  // is lower: offset + rho + quartic + slope h + q h^2.
  double slope = 0, q = 0, quartic = 0;
  const bool second_order = s_c > 0;
  if (second_order) {
    const double g = e.value.dot(e.rate) / s_c;
    slope = sign < 0 ? -g : g;
    q = remainder_scale * rate * rate / (2 * s_c);
    // 1 - s: with A = s_c + g_c h > 0 on [a, b] and w^2 = |p'|^2 - g_c^2, |p + h p'| =
    // sqrt(A^2 + w^2 h^2) >= A + w^2 h^2 / (2 A) - w^4 h^4 / (8 A^3), bounded with A's
    // largest and smallest values (s_c +- |g_c| r); without that curvature where A may vanish.
    if (sign < 0) {
      const double a_max = s_c + std::abs(g) * r, a_min = s_c - std::abs(g) * r;
      const double w2 = std::max(rate * rate - g * g, 0.0);
      q = a_min > 0 ? -w2 / (2 * a_max) : 0.0;
      quartic = a_min > 0 ? remainder_scale * w2 * w2 * std::pow(r, 4) / (8 * a_min * a_min * a_min) : 0.0;
    }
  }
  const double eps = std::numeric_limits<double>::epsilon();
  std::array<double, 2> out{};
  for (int k = 0; k < 2; ++k) {
    // `spread`: how far the chosen integrand lies above the true one at most;
    // `magnitude`: the sizes of its terms times the span's length, for the moments' rounding.
    double bound = (offset + flat) * n0[k], spread = 2 * flat, magnitude = std::abs(offset) + flat;
    const double taylor = (offset + rho + quartic) * n0[k] + slope * n1[k] + q * n2[k];
    if (second_order && taylor < bound) {
      bound = taylor;
      spread = 2 * rho + quartic + std::abs(rate * rate / (2 * s_c)) * r * r;
      magnitude = std::abs(offset) + rho + quartic + std::abs(slope) * r + std::abs(q) * r * r;
    }
    out[k] = bound + largest[k] * (b - a) * (static_cast<double>(16 + 8 * pieces) * eps * magnitude + dip * spread);
  }
  return out;
}

double penumbra_span_bound(const planner_model& model, const vec6& lambda, const thrust_availability& available,
                           double a, double b, int sign, double remainder_scale) {
  return penumbra_span_bounds(
      model, lambda, available, a, b, sign,
      [](double, double) {
        return std::array<double, 2>{1.0, 0.0};
      },
      remainder_scale)[0];
}

}  // namespace roeopt
