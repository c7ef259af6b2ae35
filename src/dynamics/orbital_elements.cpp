#include "dynamics/orbital_elements.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/constants.hpp"

namespace roeopt {

namespace {

using constants::mu_earth;
using constants::pi;
using constants::two_pi;

[[noreturn]] void fail(const std::string& what) { throw std::domain_error(what); }

std::string num(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

void check_eccentricity(double e, const char* who) {
  if (!(e >= 0.0 && e < 1.0))
    fail(std::string(who) + ": eccentricity " + num(e) + " is not elliptic (need 0 <= e < 1)");
}

void check_elements(const keplerian_elements& k, const char* who) {
  if (!(k.semi_major_axis_m > 0.0) || !std::isfinite(k.semi_major_axis_m))
    fail(std::string(who) + ": semi-major axis " + num(k.semi_major_axis_m) + " m must be positive and finite");
  check_eccentricity(k.eccentricity, who);
  if (!std::isfinite(k.inclination_rad) || !std::isfinite(k.raan_rad) || !std::isfinite(k.arg_perigee_rad) ||
      !std::isfinite(k.mean_anomaly_rad))
    fail(std::string(who) + ": an angle is not finite");
}

// sqrt(1 - e^2) without the cancellation of 1 - e*e near e = 1.
double eta_of(double e) { return std::sqrt((1.0 - e) * (1.0 + e)); }

}  // namespace

double wrap_pi(double x_rad) {
  double y = std::remainder(x_rad, two_pi);  // in [-pi, pi]
  if (y <= -pi) y += two_pi;
  return y;
}

double wrap_two_pi(double x_rad) {
  double y = std::fmod(x_rad, two_pi);
  if (y < 0.0) y += two_pi;
  if (y >= two_pi) y -= two_pi;  // -tiny + 2 pi rounds to 2 pi
  return y;
}

double eccentric_anomaly(double mean_anomaly_rad, double eccentricity) {
  check_eccentricity(eccentricity, "Kepler's equation");
  if (!std::isfinite(mean_anomaly_rad)) fail("Kepler's equation: the mean anomaly is not finite");
  const double e = eccentricity;
  if (e == 0.0) return mean_anomaly_rad;
  // Solve in (-pi, pi] and shift back, so that E - M stays within e of 0 in any branch.
  const double m = wrap_pi(mean_anomaly_rad);
  const double base = mean_anomaly_rad - m;
  // Danby's start E0 = M + 0.85 e sgn(sin M): Newton converges from it for all 0 <= e < 1.
  double big_e = m + 0.85 * e * (std::sin(m) >= 0.0 ? 1.0 : -1.0);
  for (int k = 0; k < 60; ++k) {
    const double step = (big_e - e * std::sin(big_e) - m) / (1.0 - e * std::cos(big_e));
    big_e -= step;
    // Quadratic convergence: once a step is at 1e-15 the next one is below rounding.
    if (std::abs(step) <= 1e-15 * (1.0 + std::abs(big_e))) break;
  }
  return base + big_e;
}

double true_anomaly_from_mean(double mean_anomaly_rad, double eccentricity) {
  const double big_e = eccentric_anomaly(mean_anomaly_rad, eccentricity);
  const double m = wrap_pi(mean_anomaly_rad);
  const double base = mean_anomaly_rad - m;
  const double ew = big_e - base;  // within (-pi - e, pi + e): the half-angle form is continuous there
  const double e = eccentricity;
  return base + 2.0 * std::atan2(std::sqrt(1.0 + e) * std::sin(0.5 * ew), std::sqrt(1.0 - e) * std::cos(0.5 * ew));
}

double mean_anomaly_from_true(double true_anomaly_rad, double eccentricity) {
  check_eccentricity(eccentricity, "mean anomaly from true anomaly");
  if (!std::isfinite(true_anomaly_rad)) fail("mean anomaly from true anomaly: the true anomaly is not finite");
  const double e = eccentricity;
  const double fw = wrap_pi(true_anomaly_rad);
  const double base = true_anomaly_rad - fw;
  const double big_e =
      2.0 * std::atan2(std::sqrt(1.0 - e) * std::sin(0.5 * fw), std::sqrt(1.0 + e) * std::cos(0.5 * fw));
  return base + big_e - e * std::sin(big_e);
}

cartesian_state to_cartesian(const keplerian_elements& k) {
  check_elements(k, "to_cartesian");
  const double a = k.semi_major_axis_m, e = k.eccentricity;
  const double big_e = eccentric_anomaly(k.mean_anomaly_rad, e);
  const double ce = std::cos(big_e), se = std::sin(big_e), eta = eta_of(e);
  // Perifocal frame (x to perigee): Schaub and Junkins sec. 9.6.
  const double r = a * (1.0 - e * ce);
  const double n = std::sqrt(mu_earth / (a * a * a));
  const vec3 pos_pf{a * (ce - e), a * eta * se, 0.0};
  const vec3 vel_pf{-n * a * a / r * se, n * a * a / r * eta * ce, 0.0};
  // Perifocal -> ECI: R3(-Omega) R1(-i) R3(-omega).
  const Eigen::Matrix3d rot =
      (Eigen::AngleAxisd(k.raan_rad, vec3::UnitZ()) * Eigen::AngleAxisd(k.inclination_rad, vec3::UnitX()) *
       Eigen::AngleAxisd(k.arg_perigee_rad, vec3::UnitZ()))
          .toRotationMatrix();
  return {rot * pos_pf, rot * vel_pf};
}

keplerian_elements to_elements(const cartesian_state& s) {
  const vec3& rv = s.position_m;
  const vec3& vv = s.velocity_mps;
  if (!rv.allFinite() || !vv.allFinite()) fail("to_elements: the state is not finite");
  const double r = rv.norm();
  const vec3 h = rv.cross(vv);
  const double hn = h.norm();
  if (!(r > 0.0) || !(hn > 0.0))
    fail("to_elements: the state has zero radius or zero angular momentum (rectilinear), not an elliptic orbit");
  const double inv_a = 2.0 / r - vv.squaredNorm() / mu_earth;  // vis-viva
  if (!(inv_a > 0.0))
    fail("to_elements: the orbital energy is not negative (1/a = " + num(inv_a) +
         " 1/m): the state is not an elliptic orbit");
  keplerian_elements k;
  k.semi_major_axis_m = 1.0 / inv_a;
  const vec3 h_hat = h / hn;
  const double h_xy = std::hypot(h.x(), h.y());
  k.inclination_rad = std::atan2(h_xy, h.z());
  // Node direction p-hat; on an equatorial orbit (h along z to rounding) the node is
  // undefined and the convention raan = 0 (node on the x axis) applies.
  double raan = 0.0;
  if (h_xy > 1e-15 * hn) raan = std::atan2(h.x(), -h.y());
  const vec3 p_hat{std::cos(raan), std::sin(raan), 0.0};
  const vec3 q_hat = h_hat.cross(p_hat);
  // Eccentricity vector, then its components in the (node, in-plane normal) frame: these are
  // (e cos omega, e sin omega), smooth through e = 0 (Schaub and Junkins eq. 9.74).
  const vec3 e_vec = ((vv.squaredNorm() - mu_earth / r) * rv - rv.dot(vv) * vv) / mu_earth;
  const double ex = e_vec.dot(p_hat), ey = e_vec.dot(q_hat);
  const double e = std::hypot(ex, ey);
  if (!(e < 1.0)) fail("to_elements: eccentricity " + num(e) + " >= 1, not an elliptic orbit");
  const double omega = (e > 0.0) ? std::atan2(ey, ex) : 0.0;  // convention at e = 0
  // True argument of latitude, accurate whatever e: the true anomaly is u - omega.
  const double u = std::atan2(rv.dot(q_hat), rv.dot(p_hat));
  k.eccentricity = e;
  k.raan_rad = wrap_two_pi(raan);
  k.arg_perigee_rad = wrap_two_pi(omega);
  k.mean_anomaly_rad = wrap_two_pi(mean_anomaly_from_true(wrap_pi(u - omega), e));
  return k;
}

vec6 roe_from_elements(const keplerian_elements& c, const keplerian_elements& d) {
  check_elements(c, "roe_from_elements (chief)");
  check_elements(d, "roe_from_elements (deputy)");
  const double a = c.semi_major_axis_m;
  const double d_theta = wrap_pi((d.arg_perigee_rad + d.mean_anomaly_rad) - (c.arg_perigee_rad + c.mean_anomaly_rad));
  const double d_raan = wrap_pi(d.raan_rad - c.raan_rad);
  const double ci = std::cos(c.inclination_rad), si = std::sin(c.inclination_rad);
  vec6 x;
  x(roe_a) = d.semi_major_axis_m - a;  // a_c da
  x(roe_l) = a * (d_theta + d_raan * ci);
  x(roe_ex) = a * (d.eccentricity * std::cos(d.arg_perigee_rad) - c.eccentricity * std::cos(c.arg_perigee_rad));
  x(roe_ey) = a * (d.eccentricity * std::sin(d.arg_perigee_rad) - c.eccentricity * std::sin(c.arg_perigee_rad));
  x(roe_ix) = a * (d.inclination_rad - c.inclination_rad);
  x(roe_iy) = a * d_raan * si;
  return x;
}

keplerian_elements deputy_from_roe(const keplerian_elements& c, const vec6& roe_m) {
  check_elements(c, "deputy_from_roe (chief)");
  if (!roe_m.allFinite()) fail("deputy_from_roe: the ROE are not finite");
  const double a = c.semi_major_axis_m;
  const double si = std::sin(c.inclination_rad), ci = std::cos(c.inclination_rad);
  keplerian_elements d;
  d.semi_major_axis_m = a + roe_m(roe_a);
  if (!(d.semi_major_axis_m > 0.0))
    fail("deputy_from_roe: a_c da = " + num(roe_m(roe_a)) + " m gives a deputy semi-major axis <= 0");
  const double qx = c.eccentricity * std::cos(c.arg_perigee_rad) + roe_m(roe_ex) / a;
  const double qy = c.eccentricity * std::sin(c.arg_perigee_rad) + roe_m(roe_ey) / a;
  d.eccentricity = std::hypot(qx, qy);
  if (!(d.eccentricity < 1.0))
    fail("deputy_from_roe: the deputy's eccentricity " + num(d.eccentricity) + " is >= 1 (dex, dey too large)");
  d.arg_perigee_rad = (d.eccentricity > 0.0) ? std::atan2(qy, qx) : 0.0;  // convention at e = 0
  d.inclination_rad = c.inclination_rad + roe_m(roe_ix) / a;
  if (d.inclination_rad < 0.0 || d.inclination_rad > pi)
    fail("deputy_from_roe: the deputy's inclination " + num(d.inclination_rad) +
         " rad is outside [0, pi] (a_c dix = " + num(roe_m(roe_ix)) + " m)");
  // diy = dOmega sin i_c cannot be inverted on an equatorial chief (model.md sec. 9).
  double d_raan = 0.0;
  if (std::abs(si) < 1e-9) {
    if (roe_m(roe_iy) != 0.0)
      fail("deputy_from_roe: the chief is equatorial (sin i = " + num(si) + "), so a_c diy = " + num(roe_m(roe_iy)) +
           " m cannot be realised (diy = dOmega sin i_c)");
  } else {
    d_raan = roe_m(roe_iy) / (a * si);
  }
  d.raan_rad = c.raan_rad + d_raan;
  const double theta_d = c.arg_perigee_rad + c.mean_anomaly_rad + roe_m(roe_l) / a - d_raan * ci;
  d.mean_anomaly_rad = theta_d - d.arg_perigee_rad;
  return d;
}

Eigen::Matrix3d rtn_basis(const cartesian_state& s) {
  const vec3 h = s.position_m.cross(s.velocity_mps);
  const double r = s.position_m.norm(), hn = h.norm();
  if (!(r > 0.0) || !(hn > 0.0)) fail("rtn_basis: zero radius or zero angular momentum, RTN frame undefined");
  Eigen::Matrix3d m;
  m.col(0) = s.position_m / r;
  m.col(2) = h / hn;
  m.col(1) = m.col(2).cross(m.col(0));
  return m;
}

}  // namespace roeopt
