#include "dynamics/j2_mean_model.hpp"

#include <cmath>
#include <stdexcept>

#include "core/constants.hpp"
#include "dynamics/mean_osculating.hpp"
#include "dynamics/orbital_elements.hpp"

namespace roeopt {
namespace {

mat6 j2_state_matrix(const chief_orbit& chief, const j2_secular_terms& j) {
  mat6 a = mat6::Zero();
  const double k = j.kappa;
  a(roe_l, roe_a) = -1.5 * chief.mean_motion_rad_s - 7.0 * k * j.p;
  a(roe_l, roe_ix) = -7.0 * k * j.s;
  a(roe_ex, roe_ey) = -k * j.q;
  a(roe_ey, roe_ex) = k * j.q;
  a(roe_iy, roe_a) = 3.5 * k * j.s;
  a(roe_iy, roe_ix) = 2.0 * k * j.t;
  return a;
}

// 64 samples a revolution resolve every harmonic of B_mean that matters: its
// coefficients fall below 1e-16 of B's size well before k = 16 (measured in
// j2_model_test), so aliasing is at rounding level.
constexpr int fourier_samples = 64;
constexpr int max_harmonic = 20;

std::shared_ptr<const fourier_control_matrix> build_control(const chief_orbit& chief, double arg_perigee_rad) {
  struct cache_entry {
    double a, e, i, omega;
    std::shared_ptr<const fourier_control_matrix> value;
  };
  thread_local std::vector<cache_entry> cache;
  for (const auto& c : cache)
    if (c.a == chief.semi_major_axis_m && c.e == chief.eccentricity && c.i == chief.inclination_rad &&
        c.omega == arg_perigee_rad)
      return c.value;
  std::array<mat63, fourier_samples> samples;
  for (int j = 0; j < fourier_samples; ++j)
    samples[j] = mean_roe_velocity_response(chief, arg_perigee_rad, constants::two_pi * j / fourier_samples);
  auto out = std::make_shared<fourier_control_matrix>();
  double scale = 0;
  for (const auto& s : samples) out->c0 += s / fourier_samples;
  scale = out->c0.cwiseAbs().maxCoeff();
  for (int k = 1; k <= max_harmonic; ++k) {
    mat63 ck = mat63::Zero(), sk = mat63::Zero();
    for (int j = 0; j < fourier_samples; ++j) {
      const double angle = constants::two_pi * k * j / fourier_samples;
      ck += samples[j] * (2.0 * std::cos(angle) / fourier_samples);
      sk += samples[j] * (2.0 * std::sin(angle) / fourier_samples);
    }
    out->cos_k.push_back(ck);
    out->sin_k.push_back(sk);
  }
  // Drop the trailing harmonics below 1e-17 of B's scale: they are rounding noise.
  while (!out->cos_k.empty() && out->cos_k.back().cwiseAbs().maxCoeff() < 1e-17 * scale &&
         out->sin_k.back().cwiseAbs().maxCoeff() < 1e-17 * scale) {
    out->cos_k.pop_back();
    out->sin_k.pop_back();
  }
  if (cache.size() >= 4) cache.erase(cache.begin());
  cache.push_back({chief.semi_major_axis_m, chief.eccentricity, chief.inclination_rad, arg_perigee_rad, out});
  return out;
}

}  // namespace

j2_secular_terms j2_secular_terms::of(double a, double i) {
  j2_secular_terms j;
  const double n = std::sqrt(constants::mu_earth / (a * a * a));
  const double r = constants::earth_radius_m / a;
  j.kappa = 0.75 * constants::j2 * r * r * n;  // = 3 J2 R_E^2 sqrt(mu) / (4 a^(7/2))
  const double c = std::cos(i), s = std::sin(i);
  j.p = 3 * c * c - 1;
  j.q = 5 * c * c - 1;
  j.s = std::sin(2 * i);
  j.t = s * s;
  return j;
}

mat63 mean_roe_velocity_response(const chief_orbit& chief, double arg_perigee_rad, double theta_rad) {
  keplerian_elements mean{chief.semi_major_axis_m, chief.eccentricity, chief.inclination_rad,
                          chief.raan_rad,          arg_perigee_rad,    theta_rad - arg_perigee_rad};
  const keplerian_elements osc = mean_to_osculating(mean);
  const cartesian_state state = to_cartesian(osc);
  const Eigen::Matrix3d rtn = rtn_basis(state);
  // Central differences in the velocity: a step of 1e-3 m/s (1.3e-7 of the orbital speed)
  // puts the truncation at ~1e-14 and the rounding of the ROE (1e-16 a = 7e-10 m over a
  // 2e-3 m/s step) at ~4e-10 of B's entries (~1/n = 1000 s).
  const double h = 1e-3;
  mat63 b;
  for (int k = 0; k < 3; ++k) {
    cartesian_state plus = state, minus = state;
    plus.velocity_mps += h * rtn.col(k);
    minus.velocity_mps -= h * rtn.col(k);
    const vec6 xp = roe_from_elements(mean, osculating_to_mean(to_elements(plus)));
    const vec6 xm = roe_from_elements(mean, osculating_to_mean(to_elements(minus)));
    b.col(k) = (xp - xm) / (2 * h);
  }
  return b;
}

j2_mean_model::j2_mean_model(const chief_orbit& chief, double duration_s, bool planar)
    : j2_mean_model(chief, duration_s, planar, j2_secular_terms::of(chief.semi_major_axis_m, chief.inclination_rad)) {}

j2_mean_model::j2_mean_model(const chief_orbit& chief, double duration_s, bool planar, const j2_secular_terms& terms)
    : planner_model(chief, j2_state_matrix(chief, terms), chief.mean_motion_rad_s + terms.kappa * (terms.p + terms.q),
                    planar),
      m_terms(terms) {
  // omega moves at kappa Q (eta = 1): tabulate at mid-transfer.
  m_frozen_arg_perigee_rad = chief.arg_perigee_rad + m_terms.kappa * m_terms.q * 0.5 * duration_s;
  m_control = build_control(chief, m_frozen_arg_perigee_rad);
  // B_mean is this Fourier series exactly (control_matrices), every harmonic kept (up
  // to max_harmonic = 20, less the trailing rounding noise dropped above).
  set_control_harmonics(m_control->c0, m_control->cos_k, m_control->sin_k);
}

mat6 j2_mean_model::transition(double t_s, double s_s) const {
  const mat6& a = state_matrix();
  const double dt = t_s - s_s;
  mat6 phi = mat6::Identity();
  phi(roe_l, roe_a) = a(roe_l, roe_a) * dt;
  phi(roe_l, roe_ix) = a(roe_l, roe_ix) * dt;
  phi(roe_iy, roe_a) = a(roe_iy, roe_a) * dt;
  phi(roe_iy, roe_ix) = a(roe_iy, roe_ix) * dt;
  const double angle = m_terms.kappa * m_terms.q * dt;  // the e-vector's rotation
  const double c = std::cos(angle), s = std::sin(angle);
  phi(roe_ex, roe_ex) = c;
  phi(roe_ex, roe_ey) = -s;
  phi(roe_ey, roe_ex) = s;
  phi(roe_ey, roe_ey) = c;
  return phi;
}

namespace {

// The Fourier sum of B_mean and its derivatives on the top-left rows x cols block (a
// planar plant keeps 4 x 2: the Fourier sum is most of a J2 solve's work). Each entry is
// the same expression, in the same order, as over the whole matrix.
template <int rows, int cols>
void add_harmonics(const fourier_control_matrix& f, double theta, double rate, mat63& b, mat63* b_rate,
                   mat63* b_accel) {
  const double c1 = std::cos(theta), s1 = std::sin(theta);
  double ck = 1, sk = 0;  // cos k theta, sin k theta by the angle-addition recurrence
  for (std::size_t k = 1; k <= f.cos_k.size(); ++k) {
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
    const auto ak = f.cos_k[k - 1].topLeftCorner<rows, cols>();
    const auto bk = f.sin_k[k - 1].topLeftCorner<rows, cols>();
    b.topLeftCorner<rows, cols>() += ck * ak + sk * bk;
    const double w = static_cast<double>(k) * rate;
    if (b_rate) b_rate->topLeftCorner<rows, cols>() += w * (ck * bk - sk * ak);
    if (b_accel) b_accel->topLeftCorner<rows, cols>() -= (w * w) * (ck * ak + sk * bk);
  }
}

}  // namespace

void j2_mean_model::control_matrices(double t_s, mat63& b, mat63* b_rate, mat63* b_accel) const {
  const fourier_control_matrix& f = *m_control;
  const double theta = arg_latitude(t_s), rate = arg_latitude_rate();
  b = f.c0;
  if (b_rate) b_rate->setZero();
  if (b_accel) b_accel->setZero();
  if (planar())
    add_harmonics<4, 2>(f, theta, rate, b, b_rate, b_accel);
  else
    add_harmonics<6, 3>(f, theta, rate, b, b_rate, b_accel);
  restrict_to_plane(b);
  if (b_rate) restrict_to_plane(*b_rate);
  if (b_accel) restrict_to_plane(*b_accel);
}

}  // namespace roeopt
