#include "dynamics/eccentric_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/constants.hpp"
#include "dynamics/orbital_elements.hpp"

namespace roeopt {
namespace {

// A value with its first and second time derivatives: B(nu(t)) and the chain rule
// through nu(t) in one pass (forward-mode differentiation, exact to rounding).
struct jet {
  double v = 0, d = 0, dd = 0;
};
jet operator+(jet a, jet b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
jet operator+(double c, jet a) { return {c + a.v, a.d, a.dd}; }
jet operator-(jet a) { return {-a.v, -a.d, -a.dd}; }
jet operator-(jet a, jet b) { return a + (-b); }
jet operator*(double c, jet a) { return {c * a.v, c * a.d, c * a.dd}; }
jet operator*(jet a, jet b) { return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2 * a.d * b.d + a.v * b.dd}; }
jet operator/(jet a, jet b) {
  jet q;
  q.v = a.v / b.v;
  q.d = (a.d - q.v * b.d) / b.v;
  q.dd = (a.dd - 2 * q.d * b.d - q.v * b.dd) / b.v;
  return q;
}

// B n (rows of X = a_c ROE, columns R, T, N) at a true anomaly given by the jets of cos nu
// and sin nu: model.md sec. 12, written once for plain values and for jets.
template <class T, class Store>
void gauss_entries(const gauss_constants& g, const T& cos_nu, const T& sin_nu, const Store& store) {
  const double e = g.e, eta = g.eta;
  const T k = 1.0 + e * cos_nu;  // 1 + e cos nu = p / r
  const T one = 1.0 + 0.0 * k;
  const T inv_k = one / k;
  const T two_plus = 1.0 + k;  // 2 + e cos nu
  const T cos_th = g.cos_w * cos_nu - g.sin_w * sin_nu;
  const T sin_th = g.sin_w * cos_nu + g.cos_w * sin_nu;
  const double c = e * eta / (1 + eta), s = g.row_scale;
  store(roe_a, 0, (2 * e / eta) * sin_nu);
  store(roe_a, 1, (2 / eta) * k);
  store(roe_l, 0, s * (-(2 * eta * eta) * inv_k - c * cos_nu));
  store(roe_l, 1, (s * c) * (two_plus * sin_nu * inv_k));
  store(roe_l, 2, (s * eta * g.l_normal) * (sin_th * inv_k));
  store(roe_ex, 0, (s * eta) * sin_th);
  store(roe_ex, 1, (s * eta) * ((two_plus * cos_th + g.ex * one) * inv_k));
  store(roe_ex, 2, (s * eta * g.ey * g.cot_i) * (sin_th * inv_k));
  store(roe_ey, 0, (-s * eta) * cos_th);
  store(roe_ey, 1, (s * eta) * ((two_plus * sin_th + g.ey * one) * inv_k));
  store(roe_ey, 2, (-s * eta * g.ex * g.cot_i) * (sin_th * inv_k));
  store(roe_ix, 2, (s * eta) * (cos_th * inv_k));
  store(roe_iy, 2, (s * eta * g.iy_scale) * (sin_th * inv_k));
}

double strip_half_width_of(double e) {
  if (e == 0) return std::numeric_limits<double>::infinity();
  return std::acosh(1 / e) - std::sqrt(1 - e * e);
}

}  // namespace

mat63 eccentric_model::gauss_control_matrix(double n, double e, double arg_perigee_rad, double inclination_rad,
                                            double nu) {
  const double eta = std::sqrt(1 - e * e);
  const double si = std::sin(inclination_rad);
  const gauss_constants g{e,
                          eta,
                          e * std::cos(arg_perigee_rad),
                          e * std::sin(arg_perigee_rad),
                          std::cos(arg_perigee_rad),
                          std::sin(arg_perigee_rad),
                          e == 0 ? 0.0 : std::cos(inclination_rad) / si};
  mat63 b = mat63::Zero();
  gauss_entries(g, std::cos(nu), std::sin(nu), [&](int row, int col, double value) { b(row, col) = value / n; });
  return b;
}

eccentric_model::eccentric_model(const chief_orbit& chief, bool planar, const vec6& reference_roe_m)
    : planner_model(
          chief,
          [&] {
            mat6 a = mat6::Zero();
            a(roe_l, roe_a) = -1.5 * chief.mean_motion_rad_s;
            return a;
          }(),
          chief.mean_motion_rad_s, planar) {
  if (!(chief.eccentricity >= 0 && chief.eccentricity < 1))
    throw std::domain_error("eccentric model: the chief's eccentricity must be in [0, 1)");
  const keplerian_elements chief_elements{chief.semi_major_axis_m, chief.eccentricity,
                                          chief.inclination_rad,   chief.raan_rad,
                                          chief.arg_perigee_rad,   chief.theta0_rad - chief.arg_perigee_rad};
  // The reference orbit: the chief's, or the deputy's at reference_roe_m (model.md sec. 12,
  // "Reference orbit"). An impossible reference deputy (deputy_from_roe refuses it) falls
  // back to the chief, the first-order plant.
  keplerian_elements ref = chief_elements;
  if (reference_roe_m != vec6::Zero()) {
    try {
      ref = deputy_from_roe(chief_elements, reference_roe_m);
    } catch (const std::domain_error&) {
      ref = chief_elements;
    }
  }
  const double e = ref.eccentricity;
  const double si = std::sin(ref.inclination_rad);
  double cot_i = 0;
  if (e > 0 && !planar) {
    if (!(std::abs(si) > 1e-6))
      throw std::domain_error(
          "eccentric model: a 3D case on an equatorial chief with e > 0 (the ROE's dex, dey response to normal "
          "thrust carries 1 / tan i)");
    cot_i = std::cos(ref.inclination_rad) / si;
  }
  m_eta = std::sqrt(1 - e * e);
  m_g = {e,
         m_eta,
         e * std::cos(ref.arg_perigee_rad),
         e * std::sin(ref.arg_perigee_rad),
         std::cos(ref.arg_perigee_rad),
         std::sin(ref.arg_perigee_rad),
         cot_i};
  m_g.row_scale = chief.semi_major_axis_m / ref.semi_major_axis_m;
  if (!planar && std::abs(si) > 1e-6) {
    m_g.iy_scale = std::sin(chief.inclination_rad) / si;
    m_g.l_normal = (std::cos(chief.inclination_rad) - std::cos(ref.inclination_rad)) / si;
  }
  m_reference_mean_motion = std::sqrt(constants::mu_earth / std::pow(ref.semi_major_axis_m, 3));
  m_mean_anomaly0 = ref.mean_anomaly_rad;
  m_strip = strip_half_width_of(e);
}

mat6 eccentric_model::transition(double t_s, double s_s) const {
  mat6 phi = mat6::Identity();
  phi(roe_l, roe_a) = -1.5 * mean_motion() * (t_s - s_s);
  return phi;
}

mat63 eccentric_model::final_influence(double t_s, double tf_s) const {
  mat63 m = control_matrix(t_s);
  m.row(roe_l) += -1.5 * mean_motion() * (tf_s - t_s) * m.row(roe_a);
  return m;
}

void eccentric_model::control_matrices(double t_s, mat63& b, mat63* b_rate, mat63* b_accel) const {
  const double n = m_reference_mean_motion, e = m_g.e, eta = m_eta;
  // Kepler's equation, then nu from E: cos nu = (cos E - e) / (1 - e cos E), sin nu =
  // eta sin E / (1 - e cos E).
  const double ea = eccentric_anomaly(mean_anomaly(t_s), e);
  const double ce = std::cos(ea), se = std::sin(ea), den = 1 - e * ce;
  const double cn = (ce - e) / den, sn = eta * se / den;
  b.setZero();
  if (!b_rate && !b_accel) {
    gauss_entries(m_g, cn, sn, [&](int row, int col, double value) { b(row, col) = value / n; });
  } else {
    // dnu/dt = n k^2 / eta^3 (from h = r^2 dnu/dt), d2nu/dt2 = -2 n e k sin nu (dnu/dt) / eta^3.
    const double k = 1 + e * cn;
    const double nu1 = n * k * k / (eta * eta * eta);
    const double nu2 = -2 * n * e * k * sn * nu1 / (eta * eta * eta);
    const jet cos_nu{cn, -sn * nu1, -cn * nu1 * nu1 - sn * nu2};
    const jet sin_nu{sn, cn * nu1, -sn * nu1 * nu1 + cn * nu2};
    if (b_rate) b_rate->setZero();
    if (b_accel) b_accel->setZero();
    gauss_entries(m_g, cos_nu, sin_nu, [&](int row, int col, const jet& value) {
      b(row, col) = value.v / n;
      if (b_rate) (*b_rate)(row, col) = value.d / n;
      if (b_accel) (*b_accel)(row, col) = value.dd / n;
    });
  }
  restrict_to_plane(b);
  if (b_rate) restrict_to_plane(*b_rate);
  if (b_accel) restrict_to_plane(*b_accel);
}

// THE BOUNDS (proof). Write M = x + i s for a complex mean anomaly and E = u + i v for
// the eccentric anomaly solving E - e sin E = M, continued from the real line along
// the vertical segment from x to x + i s (s > 0; s < 0 is its mirror image).
//
// 1. E(M) is analytic on the strip |Im M| < rho(e) = acosh(1/e) - eta. Im M = g_u(v) =
//    v - e cos u sinh v. Where cos u <= 0, g_u(v) >= v. Where c = e cos u > 0, g_u is
//    concave on v >= 0, increasing up to v*(c) = acosh(1/c), where g_u = rho(c) >= rho(e)
//    (rho decreases in c). dM/dE = 1 - e cos E has real part 1 - e cos u cosh v, which
//    is positive for v < v*: as s rises from 0 the continuation keeps dM/dE != 0 (so
//    E stays analytic, by the inverse function theorem) unless v reaches v*(c), where
//    s = rho(c) >= rho(e) > |s|: impossible inside the strip. The strip's edge is the
//    Kepler-equation singularity cos E = 1/e, M = +-i rho(e) (mod 2 pi).
// 2. |Im E| <= kappa |Im M| with kappa = acosh(1/e) / rho(e). Concavity on [0, v*]
//    puts g_u above its chord: s = g_u(v) >= v rho(c) / v*(c), so v <= s f(c) with
//    f(c) = acosh(1/c) / rho(c), which increases in c on (0, 1) (f' > 0 iff sqrt(1 - c^2)
//    > c^2 acosh(1/c): checked on a 2e6-point grid of (0, 1), and by its expansions at
//    both ends; this one step is verified numerically, not proven in closed form), so
//    f(c) <= f(e) = kappa. Where cos u <= 0, v <= s <= kappa s.
// 3. On |Im M| <= sigma < rho(e), with V = kappa sigma and C = cosh V (|cos E|, |sin E|
//    <= C): D = 1 - e cos E has |D| >= Re D >= 1 - e C = d > 0 and |D| <= 1 + e C. Then
//    cos nu = (cos E - e)/D, sin nu = eta sin E / D, k = eta^2 / D, 1/k = D / eta^2 give
//    |cos nu| <= (C + e)/d, |sin nu| <= eta C / d, |k| <= eta^2 / d, |1/k| <= (1 + e C)/
//    eta^2, and |cos theta|, |sin theta| <= sqrt(|cos nu|^2 + |sin nu|^2) (Cauchy-Schwarz,
//    real coefficients cos omega, sin omega). Each entry of B (model.md sec. 12) is
//    bounded by the same expression in these moduli (triangle inequality), and
//    strip_control_bound is the Frobenius norm of those entry bounds: |B(M)|_F <= K(sigma)
//    on the whole strip.
// 4. Cauchy's estimates: in time, M = M0 + n t, so B is analytic on the disc of radius
//    sigma / n about every real t, with |B| <= K there. Hence |B^(j)(t) / j!| <= K (n /
//    sigma)^j (in any norm), and for |z| <= r < sigma / n, with q = n r / sigma,
//    |B(t + z) - B(t) - z B'(t)| <= K q^2 / (1 - q); on the real line |B'| <= K n / sigma,
//    |B''| <= 2 K (n / sigma)^2. The costates are linear in t (A^2 = 0): lambda(t + z) =
//    lambda + z lambda', lambda' = -A^T lambda constant.
double eccentric_model::strip_control_bound(double sigma) const {
  const double e = m_g.e, eta = m_eta;
  const double kappa = e == 0 ? 1.0 : std::acosh(1 / e) / m_strip;
  const double big_c = std::cosh(kappa * sigma);
  const double d = 1 - e * big_c;
  if (!(sigma >= 0 && sigma < m_strip && d > 0)) return std::numeric_limits<double>::infinity();
  const double cos_nu = (big_c + e) / d, sin_nu = eta * big_c / d;
  const double inv_k = (1 + e * big_c) / (eta * eta), k = eta * eta / d;
  const double trig_th = std::hypot(cos_nu, sin_nu);
  const double two_plus = 2 + e * cos_nu;
  const double c = e * eta / (1 + eta);
  const double ex = std::abs(m_g.ex), ey = std::abs(m_g.ey), s = std::abs(m_g.row_scale);
  double sum = 0;
  auto add = [&](double entry) { sum += entry * entry; };
  add(2 * e / eta * sin_nu);                         // (a, R)
  add(2 / eta * k);                                  // (a, T)
  add(s * (2 * eta * eta * inv_k + c * cos_nu));     // (l, R)
  add(s * c * two_plus * sin_nu * inv_k);            // (l, T)
  add(s * eta * trig_th);                            // (ex, R)
  add(s * eta * (two_plus * trig_th + ex) * inv_k);  // (ex, T)
  add(s * eta * trig_th);                            // (ey, R)
  add(s * eta * (two_plus * trig_th + ey) * inv_k);  // (ey, T)
  if (!planar()) {
    const double cot = std::abs(m_g.cot_i);
    add(s * eta * std::abs(m_g.l_normal) * trig_th * inv_k);  // (l, N)
    add(s * eta * ey * cot * trig_th * inv_k);                // (ex, N)
    add(s * eta * ex * cot * trig_th * inv_k);                // (ey, N)
    add(s * eta * trig_th * inv_k);                           // (ix, N)
    add(s * eta * std::abs(m_g.iy_scale) * trig_th * inv_k);  // (iy, N)
  }
  return std::sqrt(sum) / m_reference_mean_motion * (1 + 1e-14);  // rounded up
}

namespace {

// The strip heights tried by the bounds: a few fractions of the way from `lowest` to
// rho (or multiples of `lowest`, at least `floor`, where rho is infinite, e = 0).
template <class Bound>
double best_over_heights(double lowest, double rho, double floor, const Bound& bound) {
  double best = std::numeric_limits<double>::infinity();
  for (double f : {0.15, 0.3, 0.45, 0.6, 0.75, 0.9}) {
    const double sigma = std::isinf(rho) ? std::max(floor, lowest) * (1 + 10 * f) : lowest + (rho - lowest) * f;
    best = std::min(best, bound(sigma));
  }
  return best;
}

}  // namespace

double eccentric_model::primer_remainder_bound(const primer_expansion& at, double r) const {
  if (!(r > 0)) return 0;
  const double n = m_reference_mean_motion;
  const double lowest = n * r;  // the disc's reach in Im M
  if (!(lowest < m_strip)) return std::numeric_limits<double>::infinity();
  const double eps_b = best_over_heights(lowest, m_strip, 0.5, [&](double sigma) {
    const double q = lowest / sigma;
    if (!(q < 1)) return std::numeric_limits<double>::infinity();
    return strip_control_bound(sigma) * q * q / (1 - q);
  });
  // p(t + z) - p - z p' = z^2 B'^T lambda' + R_B^T (lambda + z lambda') (step 4 above).
  return (r * r * at.control_rate_norm * at.costate_rate_norm + eps_b * (at.costate_norm + r * at.costate_rate_norm)) *
         (1 + 1e-14);
}

double eccentric_model::primer_accel_bound(const vec6& lambda0, double t0_s, double t1_s) const {
  // p'' = B''^T lambda + 2 B'^T lambda' (lambda'' = 0); |lambda(t)| is convex in t, so at
  // most its larger end value; lambda' = -A^T lambda0 is constant.
  const mat6 phi0_t = transition(0.0, t0_s), phi1_t = transition(0.0, t1_s);
  const double lambda_sup = std::max((phi0_t.transpose() * lambda0).norm(), (phi1_t.transpose() * lambda0).norm());
  const double lambda_rate = (state_matrix().transpose() * lambda0).norm();
  const double n = m_reference_mean_motion;
  return best_over_heights(0.0, m_strip, 1.0,
                           [&](double sigma) {
                             const double k = strip_control_bound(sigma), w = n / sigma;
                             return 2 * k * w * w * lambda_sup + 2 * k * w * lambda_rate;
                           }) *
         (1 + 1e-14);
}

double eccentric_model::quadrature_panel_limit() const {
  // 8-point Gauss on a panel of half-width h/2 in M converges like rho_B^-16 for the
  // Bernstein ellipse inside the strip: with its semi-minor axis rho/2, rho_B >= rho / h,
  // and h = rho / 4 gives rho_B >= 4, 4^-16 = 2e-10 of the integrand's size on the
  // ellipse at worst. Measured against the Odeint integration (eccentric_planner_test,
  // a 5-km transfer at e = 0.7): the final ROE agree to 1.1e-8 m with this limit, to
  // 1.0e-7 m with the default panels of a revolution / 32.
  return m_strip / 4;
}

}  // namespace roeopt
