#include "dynamics/mean_osculating.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/constants.hpp"

namespace roeopt {

namespace {

using constants::deg;

std::string num(double x) {
  std::ostringstream s;
  s.precision(8);
  s << x;
  return s.str();
}

void check_input(const keplerian_elements& k, const char* who) {
  if (!(k.semi_major_axis_m > 0.0) || !std::isfinite(k.semi_major_axis_m))
    throw std::domain_error(std::string(who) + ": semi-major axis " + num(k.semi_major_axis_m) +
                            " m must be positive and finite");
  if (!(k.eccentricity >= 0.0 && k.eccentricity < 1.0))
    throw std::domain_error(std::string(who) + ": eccentricity " + num(k.eccentricity) +
                            " is not elliptic (need 0 <= e < 1)");
  if (!std::isfinite(k.inclination_rad) || !std::isfinite(k.raan_rad) || !std::isfinite(k.arg_perigee_rad) ||
      !std::isfinite(k.mean_anomaly_rad))
    throw std::domain_error(std::string(who) + ": an angle is not finite");
  if (!(k.inclination_rad >= 0.0 && k.inclination_rad <= constants::pi))
    throw std::domain_error(std::string(who) + ": inclination " + num(k.inclination_rad) + " rad is outside [0, pi]");
}

// The nonsingular variables of the iteration: (a, u = omega + M, e cos omega, e sin omega, i, Omega).
using nonsingular = std::array<double, 6>;

nonsingular to_nonsingular(const keplerian_elements& k) {
  return {k.semi_major_axis_m,
          wrap_pi(k.arg_perigee_rad + k.mean_anomaly_rad),
          k.eccentricity * std::cos(k.arg_perigee_rad),
          k.eccentricity * std::sin(k.arg_perigee_rad),
          k.inclination_rad,
          wrap_pi(k.raan_rad)};
}

keplerian_elements from_nonsingular(const nonsingular& y) {
  keplerian_elements k;
  k.semi_major_axis_m = y[0];
  k.eccentricity = std::hypot(y[2], y[3]);
  const double omega = (k.eccentricity > 0.0) ? std::atan2(y[3], y[2]) : 0.0;
  k.inclination_rad = y[4];
  k.raan_rad = wrap_two_pi(y[5]);
  k.arg_perigee_rad = wrap_two_pi(omega);
  k.mean_anomaly_rad = wrap_two_pi(y[1] - omega);
  return k;
}

}  // namespace

// One function of ~95 lines, over the project's ~80 on purpose: the map's short- and
// long-period terms in the reference's order (model.md sec. 11), sharing the same
// inclination and eccentricity powers; split, one formula would be scattered over
// helpers that each need most of those locals.
keplerian_elements brouwer_lyddane_map(const keplerian_elements& x, double sgn) {
  check_input(x, "mean/osculating map");
  if (sgn != 1.0 && sgn != -1.0) throw std::domain_error("mean/osculating map: sgn must be +1 or -1");
  const double a = x.semi_major_axis_m, e = x.eccentricity, inc = x.inclination_rad;
  const double ci = std::cos(inc), si = std::abs(std::sin(inc));
  const double c2 = ci * ci, c4 = c2 * c2, c6 = c4 * c2;
  const double crit = 1.0 - 5.0 * c2;  // zero at the critical inclination, 63.43 and 116.57 deg
  if (std::abs(crit) < 1e-6)
    throw std::domain_error("mean/osculating map: inclination " + num(inc / deg) +
                            " deg is at the critical inclination (1 - 5 cos^2 i = " + num(crit) +
                            "), where the first-order J2 map is singular");
  if (e > 0.0 && si < 1e-6)
    throw std::domain_error("mean/osculating map: near-equatorial orbit (sin i = " + num(si) + ") with e = " + num(e) +
                            " > 0, where the first-order J2 map's 1/tan(i) term is singular");
  // Angles to (-pi, pi] so that sums like M + omega + Omega keep their rounding small.
  const double raan = wrap_pi(x.raan_rad), omega = wrap_pi(x.arg_perigee_rad), m = wrap_pi(x.mean_anomaly_rad);
  const double f = true_anomaly_from_mean(m, e);

  const double gamma2 = sgn * 0.5 * constants::j2 * std::pow(constants::earth_radius_m / a, 2);  // F.1, F.2
  const double eta2 = (1.0 - e) * (1.0 + e), eta = std::sqrt(eta2), eta3 = eta2 * eta, eta6 = eta3 * eta3;
  const double gp = gamma2 / (eta2 * eta2);  // gamma2' (F.3)
  const double singular_size = std::abs(gp) * (40.0 * e * c4 / std::abs(crit) + 400.0 * e * e * c4 / (crit * crit));
  if (singular_size > 1e-2)
    throw std::domain_error("mean/osculating map: inclination " + num(inc / deg) + " deg with e = " + num(e) +
                            " is too close to the critical inclination: the terms in 1/(1 - 5 cos^2 i) are " +
                            num(singular_size) + ", not small, and the first-order J2 map is meaningless there");
  const double ar = (1.0 + e * std::cos(f)) / eta2;  // a/r (F.6)
  const double ar2 = ar * ar, ar3 = ar2 * ar;
  const double cf = std::cos(f), sf = std::sin(f);
  const double c2w = std::cos(2.0 * omega), s2w = std::sin(2.0 * omega);
  const double c2wf = std::cos(2.0 * omega + f), s2wf = std::sin(2.0 * omega + f);
  const double c2w2f = std::cos(2.0 * omega + 2.0 * f), s2w2f = std::sin(2.0 * omega + 2.0 * f);
  const double c2w3f = std::cos(2.0 * omega + 3.0 * f), s2w3f = std::sin(2.0 * omega + 3.0 * f);
  const double p3 = 3.0 * c2 - 1.0;                      // 3 cos^2 i - 1
  const double s2 = 1.0 - c2;                            // sin^2 i
  const double k1 = 1.0 - 11.0 * c2 - 40.0 * c4 / crit;  // recurring in F.8, F.11, F.12
  const double eq_center = f - m + e * sf;               // f - M + e sin f

  // F.7: semi-major axis.
  const double a_new = a + a * gamma2 * (p3 * (ar3 - 1.0 / eta3) + 3.0 * s2 * ar3 * c2w2f);
  // F.8, F.9: eccentricity.
  const double de1 = gp / 8.0 * e * eta2 * k1 * c2w;
  const double cubic = 3.0 * cf + 3.0 * e * cf * cf + e * e * cf * cf * cf;
  const double de =
      de1 + eta2 / 2.0 *
                (gamma2 * (p3 / eta6 * (e * eta + e / (1.0 + eta) + cubic) + 3.0 * s2 / eta6 * (e + cubic) * c2w2f) -
                 gp * s2 * (3.0 * c2wf + c2w3f));
  // F.10: inclination. e de1 / (eta^2 tan i) vanishes at e = 0 (and is excluded near i = 0 otherwise).
  const double di =
      (e > 0.0 ? -e * de1 / eta2 * ci / si : 0.0) + gp / 2.0 * ci * si * (3.0 * c2w2f + 3.0 * e * c2wf + e * c2w3f);
  // F.11: M + omega + Omega.
  const double short_sum = 3.0 * s2w2f + 3.0 * e * s2wf + e * s2w3f;
  const double crit2 = crit * crit;
  const double mwo = m + omega + raan + gp / 8.0 * eta3 * k1 * s2w -
                     gp / 16.0 *
                         (2.0 + e * e - 11.0 * (2.0 + 3.0 * e * e) * c2 - 40.0 * (2.0 + 5.0 * e * e) * c4 / crit -
                          400.0 * e * e * c6 / crit2) *
                         s2w +
                     gp / 4.0 * (-6.0 * crit * eq_center + (3.0 - 5.0 * c2) * short_sum) -
                     gp / 8.0 * e * e * ci * (11.0 + 80.0 * c2 / crit + 200.0 * c4 / crit2) * s2w -
                     gp / 2.0 * ci * (6.0 * eq_center - short_sum);
  // F.12: e dM.
  const double ar2eta2 = ar2 * eta2;
  const double e_dm = gp / 8.0 * e * eta3 * k1 * s2w -
                      gp / 4.0 * eta3 *
                          (2.0 * p3 * (ar2eta2 + ar + 1.0) * sf +
                           3.0 * s2 * ((-ar2eta2 - ar + 1.0) * s2wf + (ar2eta2 + ar + 1.0 / 3.0) * s2w3f));
  // F.13: node.
  const double d_raan = -gp / 8.0 * e * e * ci * (11.0 + 80.0 * c2 / crit + 200.0 * c4 / crit2) * s2w -
                        gp / 2.0 * ci * (6.0 * eq_center - short_sum);
  // F.14-F.22: Lyddane's recombination, nonsingular at e = 0 and i = 0.
  const double sm = std::sin(m), cm = std::cos(m);
  const double d1 = (e + de) * sm + e_dm * cm;
  const double d2 = (e + de) * cm - e_dm * sm;
  const double sh = std::sin(0.5 * inc), ch = std::cos(0.5 * inc);
  const double sr = std::sin(raan), cr = std::cos(raan);
  const double d3 = (sh + ch * di / 2.0) * sr + sh * d_raan * cr;
  const double d4 = (sh + ch * di / 2.0) * cr - sh * d_raan * sr;

  keplerian_elements y;
  y.semi_major_axis_m = a_new;
  y.eccentricity = std::hypot(d1, d2);
  const double m_new = (y.eccentricity > 0.0) ? std::atan2(d1, d2) : 0.0;
  const double raan_new = (d3 != 0.0 || d4 != 0.0) ? std::atan2(d3, d4) : 0.0;
  y.inclination_rad = 2.0 * std::asin(std::min(1.0, std::hypot(d3, d4)));
  if (!(y.semi_major_axis_m > 0.0) || !(y.eccentricity < 1.0) || !std::isfinite(mwo))
    throw std::domain_error("mean/osculating map: the J2 correction of a = " + num(a) + " m, e = " + num(e) +
                            " gives no elliptic orbit (a = " + num(y.semi_major_axis_m) +
                            " m, e = " + num(y.eccentricity) + ")");
  y.raan_rad = wrap_two_pi(raan_new);
  y.mean_anomaly_rad = wrap_two_pi(m_new);
  y.arg_perigee_rad = (y.eccentricity > 0.0) ? wrap_two_pi(mwo - m_new - raan_new) : 0.0;
  if (y.eccentricity == 0.0) y.mean_anomaly_rad = wrap_two_pi(mwo - raan_new);
  return y;
}

keplerian_elements mean_to_osculating(const keplerian_elements& mean) { return brouwer_lyddane_map(mean, +1.0); }

keplerian_elements osculating_to_mean(const keplerian_elements& osc, mean_conversion_info* info) {
  check_input(osc, "osculating_to_mean");
  if (std::abs(std::sin(osc.inclination_rad)) < 1e-6)
    throw std::domain_error(
        "osculating_to_mean: near-equatorial orbit (sin i = " + num(std::abs(std::sin(osc.inclination_rad))) +
        "): its mean orbit has e > 0, where the first-order J2 map's 1/tan(i) term is singular");
  const nonsingular target = to_nonsingular(osc);
  nonsingular y = to_nonsingular(brouwer_lyddane_map(osc, -1.0));
  // Stopping thresholds: rounding of the map's evaluation is ~1e-16 a in a and a few 1e-16
  // rad in angles summed to ~3 pi (F.11); 1e-15 and 1e-14 sit just above it.
  const double tol_a = 1e-15 * osc.semi_major_axis_m, tol = 1e-14;
  double worst = 0;
  for (int k = 1; k <= 30; ++k) {
    const nonsingular now = to_nonsingular(mean_to_osculating(from_nonsingular(y)));
    nonsingular d;
    for (int j = 0; j < 6; ++j) d[j] = target[j] - now[j];
    d[1] = wrap_pi(d[1]);
    d[5] = wrap_pi(d[5]);
    bool done = std::abs(d[0]) <= tol_a;
    worst = std::abs(d[0]) / osc.semi_major_axis_m;
    for (int j = 1; j < 6; ++j) {
      done = done && std::abs(d[j]) <= tol;
      worst = std::max(worst, std::abs(d[j]));
    }
    for (int j = 0; j < 6; ++j) y[j] += d[j];
    if (done) {
      if (info) *info = {k, worst};
      return from_nonsingular(y);
    }
  }
  throw std::runtime_error(
      "osculating_to_mean: the fixed-point iteration did not converge in 30 iterations "
      "(last correction " +
      num(worst) + ")");
}

vec6 nonsingular_elements(const keplerian_elements& elements) {
  const nonsingular y = to_nonsingular(elements);
  return (vec6() << y[0], y[1], y[2], y[3], y[4], y[5]).finished();
}

mat6 mean_to_osculating_jacobian(const keplerian_elements& mean) {
  check_input(mean, "mean_to_osculating_jacobian");
  const nonsingular y0 = to_nonsingular(mean);
  const vec6 center = nonsingular_elements(mean_to_osculating(mean));
  const double inclination_step = std::min({2e-3, 0.25 * y0[4], 0.25 * (constants::pi - y0[4])});
  const std::array<double, 6> steps = {2e-3 * y0[0], 2e-3, 2e-3, 2e-3, inclination_step, 2e-3};
  mat6 jacobian;
  for (int j = 0; j < 6; ++j) {
    // The image at y0 + m h e_j, as its offset from the image at y0 (u and Omega wrapped).
    const auto image = [&](double m) {
      nonsingular y = y0;
      y[static_cast<std::size_t>(j)] += m * steps[static_cast<std::size_t>(j)];
      vec6 d = nonsingular_elements(mean_to_osculating(from_nonsingular(y))) - center;
      d(1) = wrap_pi(d(1));
      d(5) = wrap_pi(d(5));
      return d;
    };
    jacobian.col(j) =
        (image(-2) - 8.0 * image(-1) + 8.0 * image(1) - image(2)) / (12 * steps[static_cast<std::size_t>(j)]);
  }
  return jacobian;
}

}  // namespace roeopt
