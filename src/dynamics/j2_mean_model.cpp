#include "dynamics/j2_mean_model.hpp"

#include <cmath>
#include <stdexcept>

#include "core/constants.hpp"
#include "dynamics/mean_osculating.hpp"
#include "dynamics/orbital_elements.hpp"

namespace roeopt {
namespace {

// A_Y, the plant in the perigee-frame coordinates Y (j2_mean_model.hpp).
mat6 perigee_frame_state_matrix_of(const chief_orbit& chief, const j2_secular_terms& j) {
  const double k = j.kappa, e = chief.eccentricity, eta = j.eta;
  const double big_e = 1 + eta, big_f = 4 + 3 * eta, big_g = 1 / (eta * eta);
  mat6 a = mat6::Zero();
  a(roe_l, roe_a) = -1.5 * chief.mean_motion_rad_s - 3.5 * k * big_e * j.p;
  a(roe_l, roe_ex) = k * e * big_f * big_g * j.p;
  a(roe_l, roe_ix) = -k * big_f * j.s;
  a(roe_ey, roe_a) = -3.5 * k * j.q * e;
  a(roe_ey, roe_ex) = 4 * k * j.q * big_g * e * e;
  a(roe_ey, roe_ix) = -5 * k * j.s * e;
  a(roe_iy, roe_a) = 3.5 * k * j.s;
  a(roe_iy, roe_ex) = -4 * k * big_g * j.s * e;
  a(roe_iy, roe_ix) = 2 * k * j.t;
  return a;
}

// T(omega): R(-omega) on the (ex, ey) pair, Y = T X.
mat6 perigee_rotation_at(double omega) {
  mat6 t = mat6::Identity();
  const double c = std::cos(omega), s = std::sin(omega);
  t(roe_ex, roe_ex) = c;
  t(roe_ex, roe_ey) = s;
  t(roe_ey, roe_ex) = -s;
  t(roe_ey, roe_ey) = c;
  return t;
}

// T(omega_left)^T M T(omega_right), by turning only the (ex, ey) rows and columns: T is
// the identity off that pair, so each entry is the one, or the sum of the two, non-zero
// products of the full matrix product, and rounds the same.
mat6 rotate_pair(double omega_left, const mat6& m, double omega_right) {
  mat6 out = m;
  const double cr = std::cos(omega_right), sr = std::sin(omega_right);
  // M T(omega_right): columns ex' = c ex - s ey, ey' = s ex + c ey (T[ex][ey] = s, T[ey][ex] = -s).
  for (int r = 0; r < 6; ++r) {
    const double x = m(r, roe_ex), y = m(r, roe_ey);
    out(r, roe_ex) = x * cr - y * sr;
    out(r, roe_ey) = x * sr + y * cr;
  }
  const double cl = std::cos(omega_left), sl = std::sin(omega_left);
  // T(omega_left)^T (M T): rows ex' = c ex - s ey, ey' = s ex + c ey.
  for (int c = 0; c < 6; ++c) {
    const double x = out(roe_ex, c), y = out(roe_ey, c);
    out(roe_ex, c) = cl * x - sl * y;
    out(roe_ey, c) = sl * x + cl * y;
  }
  return out;
}

// A(omega) = omega' J + T^T A_Y T, J the rotation generator of (ex, ey) (dR(omega)/domega
// = J R(omega): J[ex][ey] = -1, J[ey][ex] = 1).
mat6 roe_state_matrix(const mat6& a_perigee, double omega, double omega_rate) {
  mat6 a = rotate_pair(omega, a_perigee, omega);
  a(roe_ex, roe_ey) -= omega_rate;
  a(roe_ey, roe_ex) += omega_rate;
  return a;
}

mat6 initial_state_matrix(const chief_orbit& chief, const j2_secular_terms& j) {
  mat6 a = roe_state_matrix(perigee_frame_state_matrix_of(chief, j), chief.arg_perigee_rad, j.arg_perigee_rate());
  // At e = 0 the e-columns and rows of A_Y vanish and A is the constant near-circular plant:
  // exact zeros there (rotation rounding aside), so the base class sees its structure.
  if (chief.eccentricity == 0) {
    const double w = j.arg_perigee_rate();
    for (int r : {roe_ex, roe_ey})
      for (int c = 0; c < 6; ++c) a(r, c) = 0, a(c, r) = 0;
    a(roe_ex, roe_ey) = -w;
    a(roe_ey, roe_ex) = w;
  }
  return a;
}

// The samples a revolution: enough to resolve every harmonic of B_mean that matters. They
// fall like e^k from 1 to 5e-4 (k = 2, the J2 short-period terms) and 2e-7 (k = 5) at e = 0,
// and reach the tabulation's noise (2e-13 of B) by k = 10 at e <= 0.01, k = 12 at e = 0.05
// and k = 16 at e = 0.1 (measured at i = 80 and 98.4 deg). B at mid-transfer, F_0, takes 64
// (k <= 20 kept, aliasing from k >= 44: 0.3^44 = 1e-23 at e = 0.3). The two side
// tabulations that give F_1 and F_2 (B's motion with the perigee) are on a coarser grid,
// with F_2's F(0) from the middle one's samples on that grid, so that what aliases cancels
// in F(+) - F(-) and F(+) + F(-) - 2 F(0) but for its motion with omega, of order h times
// the aliased harmonics; and F_1, F_2 (O(e h) and O(e h^2) of B, their harmonics ~h k c_k)
// keep fewer harmonics above the trimming than F_0: 5 and 3 at e = 0.001, 11 and 9 at
// e = 0.1 (i = 80 deg, 2 revolutions). 16 samples (k <= 7) up to e = 0.01, where the
// harmonics from k = 9 are below 3e-12 of B (their aliases in F_1, times h, below 1e-14);
// 32 (k <= 15) up to e = 0.1, where those from k = 17 are at the noise; 64 above.
// Measured: 32 samples for F_0 too change the sampled B by its noise only, yet move the
// solver's path on the SSO map's near-degenerate points (two came back failed).
constexpr int largest_harmonic = 20;
constexpr int middle_samples = 64;
int side_samples_for(double e) { return e <= 0.01 ? 16 : e <= 0.1 ? 32 : middle_samples; }
int max_harmonic_for(int samples) { return samples >= 64 ? largest_harmonic : samples / 2 - 1; }

// B_mean at theta_j = 2 pi j / n, j < n, at perigee omega. Cached per thread (a sweep's
// points share their chief): a request for n samples is served from a cached tabulation
// of m n samples at the same omega (its every m-th sample: the same angles, to the bit).
std::vector<mat63> tabulated_samples(const chief_orbit& chief, double arg_perigee_rad, int n) {
  struct cache_entry {
    double a, e, i, omega;
    std::shared_ptr<const std::vector<mat63>> samples;
  };
  thread_local std::vector<cache_entry> cache;
  for (const auto& c : cache)
    if (c.a == chief.semi_major_axis_m && c.e == chief.eccentricity && c.i == chief.inclination_rad &&
        c.omega == arg_perigee_rad && static_cast<int>(c.samples->size()) % n == 0) {
      const std::size_t stride = c.samples->size() / static_cast<std::size_t>(n);
      std::vector<mat63> out;
      for (std::size_t j = 0; j < c.samples->size(); j += stride) out.push_back((*c.samples)[j]);
      return out;
    }
  auto samples = std::make_shared<std::vector<mat63>>(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j)
    (*samples)[static_cast<std::size_t>(j)] =
        mean_roe_velocity_response_by_forward_map(chief, arg_perigee_rad, constants::two_pi * j / n);
  if (cache.size() >= 4) cache.erase(cache.begin());
  cache.push_back({chief.semi_major_axis_m, chief.eccentricity, chief.inclination_rad, arg_perigee_rad, samples});
  return *samples;
}

// The Fourier series of B_mean at perigee omega from n samples a revolution, cached per
// thread as the samples are.
std::shared_ptr<const fourier_control_matrix> build_control(const chief_orbit& chief, double arg_perigee_rad,
                                                            int fourier_samples) {
  struct cache_entry {
    double a, e, i, omega;
    int samples;
    std::shared_ptr<const fourier_control_matrix> value;
  };
  thread_local std::vector<cache_entry> cache;
  for (const auto& c : cache)
    if (c.a == chief.semi_major_axis_m && c.e == chief.eccentricity && c.i == chief.inclination_rad &&
        c.omega == arg_perigee_rad && c.samples == fourier_samples)
      return c.value;
  const int max_harmonic = max_harmonic_for(fourier_samples);
  const std::vector<mat63> samples = tabulated_samples(chief, arg_perigee_rad, fourier_samples);
  auto out = std::make_shared<fourier_control_matrix>();
  double scale = 0;
  for (const auto& s : samples) out->c0 += s / fourier_samples;
  scale = out->c0.cwiseAbs().maxCoeff();
  for (int k = 1; k <= max_harmonic; ++k) {
    mat63 ck = mat63::Zero(), sk = mat63::Zero();
    for (int j = 0; j < fourier_samples; ++j) {
      const double angle = constants::two_pi * k * j / fourier_samples;
      ck += samples[static_cast<std::size_t>(j)] * (2.0 * std::cos(angle) / fourier_samples);
      sk += samples[static_cast<std::size_t>(j)] * (2.0 * std::sin(angle) / fourier_samples);
    }
    out->cos_k.push_back(ck);
    out->sin_k.push_back(sk);
  }
  // Drop the trailing harmonics below 1e-11 of B's scale, fifty times the response's own
  // noise floor (2e-13, mean_roe_velocity_response_by_forward_map): B changes by about its
  // own error. At e = 0 this keeps k <= 7, at e = 0.1 k <= 13 (the harmonics fall like
  // e^k); each harmonic kept is work in every evaluation of B.
  while (!out->cos_k.empty() && out->cos_k.back().cwiseAbs().maxCoeff() < 1e-11 * scale &&
         out->sin_k.back().cwiseAbs().maxCoeff() < 1e-11 * scale) {
    out->cos_k.pop_back();
    out->sin_k.pop_back();
  }
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.push_back(
      {chief.semi_major_axis_m, chief.eccentricity, chief.inclination_rad, arg_perigee_rad, fourier_samples, out});
  return out;
}

}  // namespace

j2_secular_terms j2_secular_terms::of(double a, double e, double i) {
  j2_secular_terms j;
  const double n = std::sqrt(constants::mu_earth / (a * a * a));
  const double r = constants::earth_radius_m / a;
  j.eta = std::sqrt(1 - e * e);
  const double eta2 = j.eta * j.eta;
  j.kappa = 0.75 * constants::j2 * r * r * n / (eta2 * eta2);  // = 3 J2 R_E^2 sqrt(mu) / (4 a^(7/2) eta^4)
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
  // Fourth-order central differences in the velocity, (f(-2h) - 8 f(-h) + 8 f(h) - f(2h))
  // / 12h, with h = 1 m/s (1.3e-4 of the orbital speed): the truncation, h^4 / 30 times
  // the fifth derivative, ~ (h / v)^4 ~ 3e-16 of B; the rounding of the ROE (1e-16 a =
  // 7e-10 m) and the iterated inverse map's residual (below 1e-8 m) over the stencil's
  // 12h / 18 = 0.7 m/s, ~1e-11 of B's entries (~1/n = 1000 s); measured: a flat floor of
  // 1e-12 of B under the harmonics from k = 8 on at e = 0. A step of 1e-3 m/s with
  // second-order differences left 5e-10 of B as noise there, from k = 6 on.
  const double h = 1.0;
  mat63 b;
  for (int k = 0; k < 3; ++k) {
    const auto response = [&](double step) {
      cartesian_state moved = state;
      moved.velocity_mps += step * rtn.col(k);
      return roe_from_elements(mean, osculating_to_mean(to_elements(moved)));
    };
    b.col(k) = (response(-2 * h) - 8.0 * response(-h) + 8.0 * response(h) - response(2 * h)) / (12 * h);
  }
  return b;
}

mat63 mean_roe_velocity_response_by_forward_map(const chief_orbit& chief, double arg_perigee_rad, double theta_rad) {
  const keplerian_elements mean{chief.semi_major_axis_m, chief.eccentricity, chief.inclination_rad,
                                chief.raan_rad,          arg_perigee_rad,    theta_rad - arg_perigee_rad};
  const cartesian_state state = to_cartesian(mean_to_osculating(mean));
  const Eigen::Matrix3d rtn = rtn_basis(state);
  // d osc / d v: fourth-order central differences of to_elements in the velocity, h = 2 m/s
  // (2.7e-4 of the orbital speed): truncation ~ (h / v)^4 / 30 ~ 2e-16 of the entries; the
  // rounding of u (~1e-15 rad, the sum of omega and M) over 12h / 18 against du/dv ~ 1/v,
  // ~5e-13. Measured: a flat floor of 2e-13 of B under the harmonics from k = 10 on at
  // e <= 0.1 (the iterated route's, mean_roe_velocity_response: 7e-13); the two routes
  // agree to 1e-11 of B's largest entry at e <= 0.1 (j2_model_test).
  const vec6 center = nonsingular_elements(to_elements(state));
  const double h = 2.0;
  Eigen::Matrix<double, 6, 3> osculating_response;
  for (int k = 0; k < 3; ++k) {
    const auto image = [&](double m) {
      cartesian_state moved = state;
      moved.velocity_mps += (m * h) * rtn.col(k);
      vec6 d = nonsingular_elements(to_elements(moved)) - center;
      d(1) = wrap_pi(d(1));
      d(5) = wrap_pi(d(5));
      return d;
    };
    osculating_response.col(k) = (image(-2) - 8.0 * image(-1) + 8.0 * image(1) - image(2)) / (12 * h);
  }
  const Eigen::Matrix<double, 6, 3> mean_response =
      mean_to_osculating_jacobian(mean).partialPivLu().solve(osculating_response);
  // The ROE of the deputy's mean elements (roe_from_elements) are linear in their
  // nonsingular variables: a_c da = da, a dl = a (du + cos i dOmega), a de = a dq, a dix =
  // a di, a diy = a sin i dOmega.
  const double a = chief.semi_major_axis_m, ci = std::cos(chief.inclination_rad), si = std::sin(chief.inclination_rad);
  mat63 b;
  b.row(roe_a) = mean_response.row(0);
  b.row(roe_l) = a * (mean_response.row(1) + ci * mean_response.row(5));
  b.row(roe_ex) = a * mean_response.row(2);
  b.row(roe_ey) = a * mean_response.row(3);
  b.row(roe_ix) = a * mean_response.row(4);
  b.row(roe_iy) = (a * si) * mean_response.row(5);
  return b;
}

namespace {

// a F + b G + c H, harmonic by harmonic (a shorter series counts as zero beyond its end).
std::shared_ptr<const fourier_control_matrix> combine(double a, const fourier_control_matrix& f, double b,
                                                      const fourier_control_matrix& g, double c,
                                                      const fourier_control_matrix& h) {
  auto out = std::make_shared<fourier_control_matrix>();
  out->c0 = a * f.c0 + b * g.c0 + c * h.c0;
  const std::size_t k_max = std::max({f.cos_k.size(), g.cos_k.size(), h.cos_k.size()});
  const auto term = [](const std::vector<mat63>& v, std::size_t k) { return k < v.size() ? v[k] : mat63::Zero(); };
  for (std::size_t k = 0; k < k_max; ++k) {
    out->cos_k.push_back(a * term(f.cos_k, k) + b * term(g.cos_k, k) + c * term(h.cos_k, k));
    out->sin_k.push_back(a * term(f.sin_k, k) + b * term(g.sin_k, k) + c * term(h.sin_k, k));
  }
  return out;
}

}  // namespace

j2_mean_model::j2_mean_model(const chief_orbit& chief, double duration_s, bool planar)
    : j2_mean_model(chief, duration_s, planar,
                    j2_secular_terms::of(chief.semi_major_axis_m, chief.eccentricity, chief.inclination_rad)) {}

j2_mean_model::j2_mean_model(const chief_orbit& chief, double duration_s, bool planar, const j2_secular_terms& terms)
    : planner_model(chief, initial_state_matrix(chief, terms),
                    chief.mean_motion_rad_s + terms.kappa * (terms.eta * terms.p + terms.q), planar),
      m_terms(terms),
      m_a_perigee(perigee_frame_state_matrix_of(chief, terms)) {
  m_mid_time_s = 0.5 * duration_s;
  m_mid_arg_perigee_rad = arg_perigee(m_mid_time_s);
  m_half_span_rad = std::abs(m_terms.arg_perigee_rate()) * m_mid_time_s;
  const auto mid = build_control(chief, m_mid_arg_perigee_rad, middle_samples);
  if (chief.eccentricity > 0 && m_half_span_rad > 0) {
    // Quadratic interpolation through omega_m - h, omega_m, omega_m + h: B = F_0 + s F_1 +
    // s^2 F_2 with F_1 = (F(+) - F(-)) / 2, F_2 = (F(+) + F(-)) / 2 - F(0), the three on
    // the side tabulations' grid.
    const int side = side_samples_for(chief.eccentricity);
    const auto low = build_control(chief, m_mid_arg_perigee_rad - m_half_span_rad, side);
    const auto high = build_control(chief, m_mid_arg_perigee_rad + m_half_span_rad, side);
    const auto mid_on_side_grid = build_control(chief, m_mid_arg_perigee_rad, side);
    // F_1 and F_2 are O(e h) and O(e h^2) of B: their trailing harmonics below 1e-11 of
    // B's scale (ten times the tabulation's noise, as there) are dropped.
    const double scale = mid->c0.cwiseAbs().maxCoeff();
    const auto trimmed = [scale](std::shared_ptr<const fourier_control_matrix> f) {
      auto out = std::make_shared<fourier_control_matrix>(*f);
      while (!out->cos_k.empty() && out->cos_k.back().cwiseAbs().maxCoeff() < 1e-11 * scale &&
             out->sin_k.back().cwiseAbs().maxCoeff() < 1e-11 * scale) {
        out->cos_k.pop_back();
        out->sin_k.pop_back();
      }
      return std::shared_ptr<const fourier_control_matrix>(out);
    };
    m_series = {mid, trimmed(combine(0.5, *high, -0.5, *low, 0, *mid)),
                trimmed(combine(0.5, *high, 0.5, *low, -1, *mid_on_side_grid))};
    set_varying_state_matrix();
  } else {
    m_half_span_rad = 0;
    m_series = {mid};
  }
  // The harmonic content of F_0 (B at mid-transfer): the base class's bounds where A is
  // constant (e = 0: B_mean is this series exactly, every harmonic kept up to
  // largest_harmonic, less the trailing rounding noise dropped above).
  set_control_harmonics(mid->c0, mid->cos_k, mid->sin_k);
  for (const auto& f : m_series) {
    series_norms norms;
    mat63 c0 = f->c0;
    restrict_to_plane(c0);
    for (int i = 0; i < 6; ++i) norms.c0[static_cast<std::size_t>(i)] = c0.row(i).norm() * (1 + 1e-15);
    norms.c0[6] = std::hypot(norms.c0[roe_ex], norms.c0[roe_ey]) * (1 + 1e-15);
    for (std::size_t i = 0; i < 7; ++i) norms.sums[i][0] = norms.c0[i];
    for (std::size_t k = 1; k <= f->cos_k.size(); ++k) {
      mat63 ck = f->cos_k[k - 1], sk = f->sin_k[k - 1];
      restrict_to_plane(ck);
      restrict_to_plane(sk);
      std::array<double, 7> beta{};
      for (int i = 0; i < 6; ++i)
        beta[static_cast<std::size_t>(i)] = std::sqrt(ck.row(i).squaredNorm() + sk.row(i).squaredNorm()) * (1 + 1e-15);
      beta[6] = std::hypot(beta[roe_ex], beta[roe_ey]) * (1 + 1e-15);
      const double kd = static_cast<double>(k);
      const double frequency = kd * std::abs(arg_latitude_rate());
      for (std::size_t i = 0; i < 7; ++i) {
        norms.sums[i][0] += beta[i];
        norms.sums[i][1] += kd * beta[i];
        norms.sums[i][2] += kd * kd * beta[i];
        norms.rate_sums[i] += beta[i] * frequency;
      }
      norms.beta.push_back(beta);
    }
    m_norms.push_back(std::move(norms));
  }
}

double j2_mean_model::interpolation_variable(double t_s) const {
  return m_half_span_rad > 0 ? (arg_perigee(t_s) - m_mid_arg_perigee_rad) / m_half_span_rad : 0.0;
}

mat6 j2_mean_model::perigee_rotation(double t_s) const { return perigee_rotation_at(arg_perigee(t_s)); }

mat6 j2_mean_model::state_matrix_at(double t_s) const {
  if (!state_matrix_varies()) return state_matrix();
  return roe_state_matrix(m_a_perigee, arg_perigee(t_s), m_terms.arg_perigee_rate());
}

mat6 j2_mean_model::state_matrix_rate_at(double t_s) const {
  if (!state_matrix_varies()) return mat6::Zero();
  // d/dt (T^T A_Y T) = omega' (J C - C J), C = T^T A_Y T (dT/dt = -omega' J T).
  const double omega = arg_perigee(t_s);
  const mat6 c = rotate_pair(omega, m_a_perigee, omega);
  mat6 j = mat6::Zero();
  j(roe_ex, roe_ey) = -1;
  j(roe_ey, roe_ex) = 1;
  return m_terms.arg_perigee_rate() * (j * c - c * j);
}

mat6 j2_mean_model::transition(double t_s, double s_s) const {
  const double dt = t_s - s_s;
  if (state_matrix_varies()) {
    // Phi(t, s) = T(t)^T (I + A_Y (t - s)) T(s) (A_Y^2 = 0).
    const mat6 phi_y = mat6::Identity() + m_a_perigee * dt;
    return rotate_pair(arg_perigee(t_s), phi_y, arg_perigee(s_s));
  }
  const mat6& a = state_matrix();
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

void evaluate_series(const fourier_control_matrix& f, bool planar, double theta, double rate, mat63& b, mat63* b_rate,
                     mat63* b_accel) {
  b = f.c0;
  if (b_rate) b_rate->setZero();
  if (b_accel) b_accel->setZero();
  if (planar)
    add_harmonics<4, 2>(f, theta, rate, b, b_rate, b_accel);
  else
    add_harmonics<6, 3>(f, theta, rate, b, b_rate, b_accel);
}

}  // namespace

namespace {

// F_0 + s F_1 + s^2 F_2 and their theta-derivatives times rate, one pass over the harmonics
// (cos k theta and sin k theta by one recurrence for every series).
template <int rows, int cols>
void add_series_harmonics(const std::vector<std::shared_ptr<const fourier_control_matrix>>& series, double theta,
                          double rate, std::array<mat63, 3>& f, std::array<mat63, 3>* f_rate,
                          std::array<mat63, 3>* f_accel) {
  std::size_t k_max = 0;
  for (const auto& s : series) k_max = std::max(k_max, s->cos_k.size());
  const double c1 = std::cos(theta), s1 = std::sin(theta);
  double ck = 1, sk = 0;
  for (std::size_t k = 1; k <= k_max; ++k) {
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
    const double w = static_cast<double>(k) * rate;
    for (std::size_t j = 0; j < series.size(); ++j) {
      const fourier_control_matrix& fj = *series[j];
      if (k > fj.cos_k.size()) continue;
      const auto ak = fj.cos_k[k - 1].topLeftCorner<rows, cols>();
      const auto bk = fj.sin_k[k - 1].topLeftCorner<rows, cols>();
      f[j].topLeftCorner<rows, cols>() += ck * ak + sk * bk;
      if (f_rate) (*f_rate)[j].topLeftCorner<rows, cols>() += w * (ck * bk - sk * ak);
      if (f_accel) (*f_accel)[j].topLeftCorner<rows, cols>() -= (w * w) * (ck * ak + sk * bk);
    }
  }
}

}  // namespace

void j2_mean_model::control_matrices(double t_s, mat63& b, mat63* b_rate, mat63* b_accel) const {
  const double theta = arg_latitude(t_s), rate = arg_latitude_rate();
  if (m_series.size() == 1) {
    evaluate_series(*m_series[0], planar(), theta, rate, b, b_rate, b_accel);
  } else {
    // B = sum_j s^j F_j(theta): B' = sum_j (j s^(j-1) s' F_j + s^j dF_j/dt), B'' = sum_j
    // (j (j-1) s^(j-2) s'^2 F_j + 2 j s^(j-1) s' dF_j/dt + s^j d2F_j/dt2), s' = omega' / h.
    const bool derivatives = b_rate || b_accel;
    std::array<mat63, 3> f, fr, fa;
    for (std::size_t j = 0; j < 3; ++j) {
      f[j] = m_series[j]->c0;
      fr[j].setZero();
      fa[j].setZero();
    }
    if (planar())
      add_series_harmonics<4, 2>(m_series, theta, rate, f, derivatives ? &fr : nullptr, b_accel ? &fa : nullptr);
    else
      add_series_harmonics<6, 3>(m_series, theta, rate, f, derivatives ? &fr : nullptr, b_accel ? &fa : nullptr);
    const double s = interpolation_variable(t_s), sr = m_terms.arg_perigee_rate() / m_half_span_rad;
    b = f[0] + s * f[1] + (s * s) * f[2];
    if (b_rate) *b_rate = fr[0] + sr * f[1] + s * fr[1] + (2 * s * sr) * f[2] + (s * s) * fr[2];
    if (b_accel)
      *b_accel = fa[0] + 2 * sr * fr[1] + s * fa[1] + (2 * sr * sr) * f[2] + (4 * s * sr) * fr[2] + (s * s) * fa[2];
  }
  restrict_to_plane(b);
  if (b_rate) restrict_to_plane(*b_rate);
  if (b_accel) restrict_to_plane(*b_accel);
}

// The switch search's and the certificate's bounds where A varies (e > 0). In Y = T(t) X
// the costates are mu(t) = T(t) lambda(t) = mu0 - t A_Y^T mu0 (A_Y^2 = 0): affine in t,
// mu' = -A_Y^T mu0 constant, and the primer is p = B^T lambda = B_Y^T mu with B_Y = T(t) B:
// the rows of B off the (ex, ey) pair unchanged, the pair's rows G turned by R(-omega(t)).
// So p'' = sum_{i off pair} (mu_i r_i'' + 2 mu_i' r_i') + mu_e . (R G)'' + 2 mu_e' . (R G)',
// with (R G)' = R (G' - omega' J G) and (R G)'' = R (G'' - 2 omega' J G' - omega'^2 G)
// (J orthogonal, commuting with R). Row i of B is sum_j s^j f_ji(theta), each f_ji a
// trigonometric polynomial whose harmonic k has norm at most beta_kji for real theta;
// its m-th t-derivative is at most (k theta')^m beta_kji (Bernstein, a single harmonic).
// With K_m,ji = sum_k k^m beta_kji (plus |C_0ji| for m = 0), S >= |s| and sigma = |s'|:
//   |r_i|   <= sum_j S^j K_0,
//   |r_i'|  <= sum_j (j S^(j-1) sigma K_0 + S^j theta' K_1),
//   |r_i''| <= sum_j (j (j-1) S^(j-2) sigma^2 K_0 + 2 j S^(j-1) sigma theta' K_1 + S^j theta'^2 K_2),
// the pair's likewise with the joint norm of its two rows (Cauchy-Schwarz on mu_e . g).
// On a real interval: |mu_i| and |mu_e| are convex in t (affine), so at most their
// larger end values, and S = max |s| at the ends. On the complex disc |z| <= r about t
// (the remainder): |cos k theta|, |sin k theta| at most e^(k theta' r), so beta_kji is
// weighted by e^(k theta' r); |R(-omega(t + z))| <= e^(|omega'| r) (a complex rotation's
// norm); |mu(t + z)| <= |mu(t)| + r |mu'| and S = |s(t)| + sigma r (so r^2 / 2 times it
// bounds the Taylor remainder too; primer_remainder_bound uses a tighter majorant).
// Rounded up by 1e-12 relative.
double j2_mean_model::second_derivative_bound(const vec6& mu_low, const vec6& mu_high, const vec6& mu_rate,
                                              double s_max, double radius_s) const {
  const double w = std::abs(arg_latitude_rate()), omega_rate = std::abs(m_terms.arg_perigee_rate());
  const double sigma = m_half_span_rad > 0 ? omega_rate / m_half_span_rad : 0.0;
  // K_m for each series j and each row (0..5), and for the pair (index 6): the
  // precomputed sums on the real line, each beta_k weighted by e^(k theta' r) on a disc.
  const std::size_t series = m_series.size();
  std::array<std::array<std::array<double, 3>, 7>, 3> k_sum{};
  for (std::size_t j = 0; j < series; ++j) {
    const series_norms& norms = m_norms[j];
    if (!(radius_s > 0)) {
      k_sum[j] = norms.sums;
      continue;
    }
    const double growth = std::exp(w * radius_s);
    for (std::size_t i = 0; i < 7; ++i) k_sum[j][i][0] = norms.c0[i];
    double weight = 1;
    for (std::size_t k = 1; k <= norms.beta.size(); ++k) {
      weight *= growth;
      const double kd = static_cast<double>(k);
      for (std::size_t i = 0; i < 7; ++i) {
        const double b = weight * norms.beta[k - 1][i];
        k_sum[j][i][0] += b;
        k_sum[j][i][1] += kd * b;
        k_sum[j][i][2] += kd * kd * b;
      }
    }
  }
  // sup |row^(m)| for m = 0, 1, 2 of row (or pair) i.
  const auto derivative_bounds = [&](std::size_t i) {
    std::array<double, 3> d{};
    for (std::size_t j = 0; j < series; ++j) {
      const double jd = static_cast<double>(j);
      const std::array<double, 3> powers = {1.0, s_max, s_max * s_max};  // s^0, s^1, s^2 (j <= 2)
      const double sj = powers[j], sj1 = j >= 1 ? powers[j - 1] : 0.0, sj2 = j >= 2 ? powers[j - 2] : 0.0;
      const auto& kk = k_sum[j][i];
      d[0] += sj * kk[0];
      d[1] += jd * sj1 * sigma * kk[0] + sj * w * kk[1];
      d[2] += jd * (jd - 1) * sj2 * sigma * sigma * kk[0] + 2 * jd * sj1 * sigma * w * kk[1] + sj * w * w * kk[2];
    }
    return d;
  };
  double bound = 0;
  for (int i = 0; i < 6; ++i) {
    if (i == roe_ex || i == roe_ey) continue;
    const auto d = derivative_bounds(static_cast<std::size_t>(i));
    const double l = std::max(std::abs(mu_low(i)), std::abs(mu_high(i))) + radius_s * std::abs(mu_rate(i));
    bound += l * d[2] + 2 * std::abs(mu_rate(i)) * d[1];
  }
  const auto g = derivative_bounds(6);
  const double rho = std::exp(omega_rate * radius_s);
  const double g1 = rho * (g[1] + omega_rate * g[0]);
  const double g2 = rho * (g[2] + 2 * omega_rate * g[1] + omega_rate * omega_rate * g[0]);
  const double e_rate = std::hypot(mu_rate(roe_ex), mu_rate(roe_ey));
  const double e_sup =
      std::max(std::hypot(mu_low(roe_ex), mu_low(roe_ey)), std::hypot(mu_high(roe_ex), mu_high(roe_ey))) +
      radius_s * e_rate;
  bound += e_sup * g2 + 2 * e_rate * g1;
  return bound * (1 + 1e-12);
}

double j2_mean_model::primer_accel_bound(const vec6& lambda0, double t0_s, double t1_s) const {
  if (!state_matrix_varies()) return planner_model::primer_accel_bound(lambda0, t0_s, t1_s);
  const vec6 mu0 = perigee_rotation(0.0) * lambda0;
  const vec6 mu_rate = -m_a_perigee.transpose() * mu0;
  const vec6 mu_t0 = mu0 + t0_s * mu_rate, mu_t1 = mu0 + t1_s * mu_rate;
  const double s_max = std::max(std::abs(interpolation_variable(t0_s)), std::abs(interpolation_variable(t1_s)));
  return second_derivative_bound(mu_t0, mu_t1, mu_rate, s_max, 0.0);
}

namespace {

// e^x - 1 - x for x >= 0, by its series below 1 (expm1(x) - x cancels there), rounded up
// (the tail after the last term is below that term).
double exp_remainder(double x) {
  if (x >= 1) return (std::expm1(x) - x) * (1 + 1e-15);
  double term = 0.5 * x * x, sum = 0;
  for (int j = 3; term > 1e-17 * sum; ++j) {
    sum += term;
    term *= x / j;
  }
  return (sum + 2 * term) * (1 + 1e-15);
}

// A majorant of a function's Taylor series about t on the disc |z| <= r, split as v + l r
// + tail: v >= |f(t)|, l >= |f'(t)|, tail >= sum_{m >= 2} |f^(m)(t)| r^m / m!. Sums and
// products of majorants majorise sums and products (the Cauchy product of the
// coefficients), all terms non-negative, so nothing cancels.
struct majorant {
  double v = 0, l = 0, tail = 0;
};
majorant operator+(const majorant& a, const majorant& b) { return {a.v + b.v, a.l + b.l, a.tail + b.tail}; }
majorant times(const majorant& a, const majorant& b, double r) {
  return {a.v * b.v, a.v * b.l + a.l * b.v,
          a.l * b.l * r * r + a.v * b.tail + a.tail * b.v + r * (a.l * b.tail + a.tail * b.l) + a.tail * b.tail};
}

}  // namespace

// The remainder |p(t + z) - p(t) - z p'(t)| <= the tail of a majorant of p's Taylor series
// about t (the coefficients of order >= 2 bound the remainder's). p = sum_{i off pair}
// mu_i r_i + mu_e . R(-omega) G, with (the notation of second_derivative_bound):
// mu_i(t + z) = mu_i + z mu_i' exactly (majorant |mu_i| + |mu_i'| r); s^j with s affine
// ((S + sigma r)^j, expanded); a harmonic of norm beta at frequency k theta' (majorant
// beta e^(k theta' r): its m-th coefficient is at most beta (k theta')^m / m!); C_0 (its
// norm); R(-omega(t + z)) = R(-omega(t)) exp(-omega' z J) (majorant e^(|omega'| r), J
// orthogonal). Rounded up by 1e-12 relative.
double j2_mean_model::primer_remainder_bound(const primer_expansion& at, double radius_s) const {
  if (!state_matrix_varies()) return planner_model::primer_remainder_bound(at, radius_s);
  if (!(radius_s > 0)) return 0;
  const double r = radius_s;
  const vec6 mu = perigee_rotation(at.t_s) * at.costate;
  const vec6 mu_rate = -m_a_perigee.transpose() * mu;
  const double w = std::abs(arg_latitude_rate()), omega_rate = std::abs(m_terms.arg_perigee_rate());
  const double sigma = omega_rate / m_half_span_rad, s_abs = std::abs(interpolation_variable(at.t_s));
  const std::array<majorant, 3> s_power = {majorant{1, 0, 0}, majorant{s_abs, sigma, 0},
                                           majorant{s_abs * s_abs, 2 * s_abs * sigma, sigma * sigma * r * r}};
  // The harmonic majorants of each series j, per row (0..5) and for the pair (6); the
  // tail of harmonic k is the same in every series (computed once, up to the longest).
  std::size_t k_max = 0;
  for (const series_norms& norms : m_norms) k_max = std::max(k_max, norms.beta.size());
  std::array<double, largest_harmonic + 1> tails{};  // k <= max_harmonic_for(samples)
  for (std::size_t k = 1; k <= k_max; ++k) tails[k] = exp_remainder(static_cast<double>(k) * w * r);
  std::array<majorant, 7> rows{};
  for (std::size_t j = 0; j < m_series.size(); ++j) {
    const series_norms& norms = m_norms[j];
    // Harmonic k's majorant is beta (1, k theta', its tail): the first two sums do not
    // depend on the radius (the construction's sums, added in the same order); the tails'
    // sum does.
    std::array<majorant, 7> series{};
    for (std::size_t i = 0; i < 7; ++i) series[i] = {norms.sums[i][0], norms.rate_sums[i], 0.0};
    for (std::size_t k = 1; k <= norms.beta.size(); ++k) {
      const double tail = tails[k];
      const auto& beta = norms.beta[k - 1];
      for (std::size_t i = 0; i < 7; ++i) series[i].tail += beta[i] * tail;
    }
    for (std::size_t i = 0; i < 7; ++i) rows[i] = rows[i] + times(s_power[j], series[i], r);
  }
  majorant primer;
  for (int i = 0; i < 6; ++i) {
    if (i == roe_ex || i == roe_ey) continue;
    const auto iu = static_cast<std::size_t>(i);
    primer = primer + times(majorant{std::abs(mu(i)), std::abs(mu_rate(i)), 0}, rows[iu], r);
  }
  const majorant pair_costate{std::hypot(mu(roe_ex), mu(roe_ey)), std::hypot(mu_rate(roe_ex), mu_rate(roe_ey)), 0};
  const majorant rotation{1, omega_rate, exp_remainder(omega_rate * r)};
  primer = primer + times(pair_costate, times(rotation, rows[6], r), r);
  return primer.tail * (1 + 1e-12);
}

}  // namespace roeopt
