// The certificate's proven quadrature bound (method.md, step 6): the primer's
// analytic remainder bound against the primer evaluated at complex times by an
// independent route, and the Gauss error bound against the true error on pieces long
// enough for 8-point Gauss to err visibly.
#include <catch2/catch.hpp>

#include <complex>
#include <random>

#include "core/constants.hpp"
#include "dynamics/j2_mean_model.hpp"
#include "dynamics/keplerian_model.hpp"
#include "ocp/shooting_detail.hpp"
#include "solve/gauss_error_bound.hpp"

using namespace roeopt;

namespace {

using cplx = std::complex<double>;
using cvec3 = Eigen::Matrix<cplx, 3, 1>;
using cmat6 = Eigen::Matrix<cplx, 6, 6>;
using cmat63 = Eigen::Matrix<cplx, 6, 3>;

// The primer of a planner model at complex times, built independently of the model's
// own formulas: B(theta)'s Fourier coefficients by a discrete Fourier transform of the
// model's B at 96 real angles (its harmonics stop at 20, so the transform is exact to
// rounding), and Phi(0, t) = exp(-A t) by its power series. The J2 plant of an
// eccentric chief (A varying, B interpolated in the chief's omega(t)) is built from its
// published pieces instead: B = sum_j s(t)^j F_j(theta(t)) with s affine in t, and
// Phi(0, t) = T(0)^T (I - A_Y t) T(t), T(t) the rotation R(-omega(t)) of the (ex, ey) pair,
// every one evaluated at the complex time.
struct complex_primer {
  const planner_model& model;
  mat63 c0 = mat63::Zero();
  std::vector<mat63> cos_k, sin_k;
  const j2_mean_model* varying_j2 = nullptr;

  explicit complex_primer(const planner_model& m) : model(m) {
    if (model.state_matrix_varies()) {
      varying_j2 = dynamic_cast<const j2_mean_model*>(&model);
      REQUIRE(varying_j2);
      return;
    }
    constexpr int samples = 96, harmonics = 24;
    std::vector<mat63> b(samples);
    for (int j = 0; j < samples; ++j) {
      const double theta = constants::two_pi * j / samples;
      b[j] = model.control_matrix((theta - model.chief().theta0_rad) / model.arg_latitude_rate());
      c0 += b[j] / samples;
    }
    for (int k = 1; k <= harmonics; ++k) {
      mat63 c = mat63::Zero(), s = mat63::Zero();
      for (int j = 0; j < samples; ++j) {
        const double angle = constants::two_pi * k * j / samples;
        c += b[j] * (2 * std::cos(angle) / samples);
        s += b[j] * (2 * std::sin(angle) / samples);
      }
      cos_k.push_back(c);
      sin_k.push_back(s);
    }
  }
  static cmat63 series_at(const fourier_control_matrix& f, cplx theta) {
    cmat63 b = f.c0.cast<cplx>();
    for (std::size_t k = 1; k <= f.cos_k.size(); ++k)
      b += f.cos_k[k - 1].cast<cplx>() * std::cos(double(k) * theta) +
           f.sin_k[k - 1].cast<cplx>() * std::sin(double(k) * theta);
    return b;
  }
  static cmat6 rotation(cplx omega) {  // R(-omega) on (ex, ey)
    cmat6 t = cmat6::Identity();
    t(roe_ex, roe_ex) = std::cos(omega);
    t(roe_ex, roe_ey) = std::sin(omega);
    t(roe_ey, roe_ex) = -std::sin(omega);
    t(roe_ey, roe_ey) = std::cos(omega);
    return t;
  }
  cvec3 at(cplx t, const vec6& lambda0) const {
    const cplx theta = model.chief().theta0_rad + model.arg_latitude_rate() * t;
    if (varying_j2) {
      const j2_mean_model& j2 = *varying_j2;
      const double s0 = j2.interpolation_variable(0.0), s1 = j2.interpolation_variable(1.0) - s0;
      const cplx s = s0 + s1 * t;
      cmat63 b = cmat63::Zero();
      cplx power = 1;
      for (const auto& f : j2.control_series()) {
        b += power * series_at(*f, theta);
        power *= s;
      }
      if (model.planar()) {
        b.col(2).setZero();
        b.bottomRows<2>().setZero();
      }
      const double w0 = j2.arg_perigee(0.0), w1 = j2.arg_perigee(1.0) - w0;
      const cmat6 phi = rotation(w0).transpose() *
                        (cmat6::Identity() - j2.perigee_frame_state_matrix().cast<cplx>() * t) * rotation(w0 + w1 * t);
      return b.transpose() * (phi.transpose() * lambda0.cast<cplx>());
    }
    cmat63 b = c0.cast<cplx>();
    for (std::size_t k = 1; k <= cos_k.size(); ++k)
      b += cos_k[k - 1].cast<cplx>() * std::cos(double(k) * theta) +
           sin_k[k - 1].cast<cplx>() * std::sin(double(k) * theta);
    const cmat6 a = -model.state_matrix().cast<cplx>() * t;
    cmat6 phi = cmat6::Identity(), term = cmat6::Identity();
    for (int j = 1; j < 60; ++j) {
      term = term * a / double(j);
      phi += term;
    }
    return b.transpose() * (phi.transpose() * lambda0.cast<cplx>());
  }
};

chief_orbit j2_chief() {
  chief_orbit c = chief_orbit::from_semi_major_axis(constants::earth_radius_m + 700e3, 0.3);
  c.eccentricity = 0.005;
  c.inclination_rad = 97.8 * constants::deg;
  c.arg_perigee_rad = 1.1;
  return c;
}

}  // namespace

TEST_CASE("the primer's remainder bound holds at complex times: Keplerian and J2", "[numeric][certificate]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1, 1);
  const chief_orbit kepler_chief = chief_orbit::from_semi_major_axis(constants::earth_radius_m + 750e3, 0.4);
  // Keplerian, J2 with an eccentric chief (A varying: its own bound) and J2 with a
  // circular one (the base class's bound).
  for (const int which : {0, 1, 2}) {
    const bool j2 = which > 0;
    chief_orbit chief = j2_chief();
    if (which == 2) chief.eccentricity = 0;
    const auto model = j2 ? make_planner_model(planner_model_kind::j2, chief, 3 * 5900.0, false)
                          : make_planner_model(planner_model_kind::keplerian, kepler_chief, 3 * 5900.0, false);
    const complex_primer reference(*model);
    // The transform reproduces the model's B at a real time off its samples (rounding:
    // 1e-13 of B's size, ~1/n = 1000 s).
    const double t_check = 1234.5;
    CHECK((reference.at(t_check, vec6::Unit(roe_ex)).real() - model->primer_map(t_check).col(roe_ex)).norm() <
          1e-13 * model->primer_map(t_check).norm());
    const double n = model->mean_motion();
    for (int trial = 0; trial < 40; ++trial) {
      vec6 lambda0;
      for (int i = 0; i < 6; ++i) lambda0(i) = uniform(rng) * 1e-3;
      const double t = 3 * 5900.0 * (0.5 + 0.5 * uniform(rng));
      const double radius = (0.05 + 0.5 * (1 + uniform(rng))) / n;  // 0.05 to 1.05 rad of theta
      const auto e = model->expand_primer(lambda0, t);
      // The expansion's own value and rate against the model's maps.
      CHECK((e.value - model->primer_map(t) * lambda0).norm() <= 1e-13 * e.costate_norm * e.control_norm * 10);
      CHECK((e.rate - model->primer_rate_map(t) * lambda0).norm() <= 1e-13 * n * e.costate_norm * e.control_norm * 10);
      const double bound = model->primer_remainder_bound(e, radius);
      double worst = 0;
      for (int j = 0; j < 32; ++j)  // the remainder is analytic: its largest modulus is on the circle
        for (double scale : {1.0, 0.5}) {
          const cplx z = std::polar(scale * radius, constants::two_pi * j / 32);
          const cvec3 remainder = reference.at(t + z, lambda0) - e.value.cast<cplx>() - z * e.rate.cast<cplx>();
          worst = std::max(worst, remainder.norm());
        }
      INFO((j2 ? (which == 2 ? "J2 circular" : "J2 eccentric") : "Keplerian")
           << " trial " << trial << " radius " << radius * n << " rad: remainder " << worst << ", bound " << bound);
      // The reference's own rounding: 1e-13 of |p| (its transform and series).
      CHECK(worst <= bound + 1e-13 * e.control_norm * e.costate_norm);
      // And the bound is not vacuous: measured within a factor 131 of the worst remainder
      // (the triangle inequalities over the harmonics, Frobenius norms for spectral ones,
      // |lambda| of all six components where a harmonic meets only some): 300.
      CHECK(bound <= 300 * worst);
    }
  }
}

TEST_CASE("the Gauss error bound holds where 8-point Gauss errs visibly", "[numeric][certificate]") {
  // Pieces of 0.02 to 0.2 rad, the certificate's own (at most 1/32 revolution), with the
  // integrand phi (s - 1), phi = 1 or the burn's umax - T/m(t), and nu scaled so that
  // s = |p| > 1 throughout. Half of them random: Gauss errs at rounding level there and
  // the bound must be small. Half near a zero of the primer just past the piece's end
  // (p(t*) = 0 at t* = b + delta (b - a), s rising from it past 1 inside the piece): the
  // branch point of |p| next to the piece makes Gauss err visibly, and the bound must
  // hold there. The
  // reference: 256 Gauss panels (the near-zero pieces' panels then see the branch point
  // from ~100 panel lengths: ~1e-16 relative).
  using shooting_detail::gauss_nodes;
  using shooting_detail::gauss_weights;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(0, 1);
  const chief_orbit kepler_chief = chief_orbit::from_semi_major_axis(constants::earth_radius_m + 600e3, 0.0);
  int visible = 0;
  double loosest = 0;
  // Keplerian, J2 with an eccentric chief (A varying: its own bound) and J2 with a
  // circular one (the base class's bound).
  for (const int which : {0, 1, 2}) {
    const bool j2 = which > 0;
    chief_orbit chief = j2_chief();
    if (which == 2) chief.eccentricity = 0;
    const auto model = j2 ? make_planner_model(planner_model_kind::j2, chief, 4 * 5900.0, false)
                          : make_planner_model(planner_model_kind::keplerian, kepler_chief, 4 * 5900.0, false);
    const double n = model->mean_motion();
    for (int trial = 0; trial < 80; ++trial) {
      const bool near_zero = trial >= 40;
      const double length = (0.02 + 0.18 * uniform(rng)) / n;
      const double a = 4 * 5900.0 * 0.8 * uniform(rng), b = a + length;
      vec6 lambda0;
      for (int i = 0; i < 6; ++i) lambda0(i) = uniform(rng) - 0.5;
      if (near_zero) {
        // p(t*) = eta w with w across p'(t*): |p|^2 = |p'|^2 (t - t*)^2 + eta^2 + ..., whose
        // zeros t* +- i eta / |p'| are the branch points of s, a tenth of delta (b - a) off
        // the real axis.
        const double delta = (0.05 + 0.3 * uniform(rng)) * length, t_star = b + delta;
        const mat36 g = model->primer_map(t_star);
        const auto to_lambda = [&](const vec3& p) { return vec6(g.transpose() * (g * g.transpose()).ldlt().solve(p)); };
        lambda0 -= to_lambda(g * lambda0);  // p(t*) = 0
        const vec3 v = model->primer_rate_map(t_star) * lambda0;
        vec3 w = vec3(uniform(rng) - 0.5, uniform(rng) - 0.5, uniform(rng) - 0.5);
        w = (w - w.dot(v) / v.squaredNorm() * v).normalized();
        lambda0 += to_lambda(0.1 * delta * v.norm() * w);
      }
      const auto s_at = [&](double t) { return (model->primer_map(t) * lambda0).norm(); };
      double s_min = INFINITY;
      for (int j = 0; j <= 400; ++j) s_min = std::min(s_min, s_at(a + length * j / 400));
      lambda0 *= (1.02 + 0.5 * uniform(rng)) / s_min;  // s >= ~1.02 on the piece
      piece_factor phi;
      if (trial % 2) {  // a burn: umax - T/m(t), umax = T / (the mass at the piece's end)
        phi.thrust_N = 0.05;
        phi.flow_kg_s = phi.thrust_N / 15000.0;
        phi.mass_mid_kg = 200;
        phi.thrust_coefficient = -1;
        phi.constant = phi.thrust_N / (phi.mass_mid_kg - phi.flow_kg_s * 0.5 * length);
      } else {
        phi.constant = 1;
      }
      const double mid = 0.5 * (a + b);
      const auto f = [&](double t) { return phi.value(t, mid) * (s_at(t) - 1); };
      const auto gauss = [&](double lo, double hi) {
        double sum = 0;
        for (std::size_t j = 0; j < gauss_nodes.size(); ++j)
          sum += gauss_weights[j] * f(0.5 * (lo + hi) + 0.5 * (hi - lo) * gauss_nodes[j]);
        return 0.5 * (hi - lo) * sum;
      };
      double reference = 0;
      for (int k = 0; k < 256; ++k) reference += gauss(a + length * k / 256, a + length * (k + 1) / 256);
      // The scale of the rounding: the integral of (|constant| + T/m) |s - 1|, the terms of phi
      // (they cancel on a burn) times s - 1 (trapezoid on 400 nodes: a scale, not a value).
      double rounding_scale = 0;
      for (int j = 0; j <= 400; ++j) {
        const double t = a + length * j / 400;
        const double terms = std::abs(phi.constant) + std::abs(phi.thrust_coefficient) * phi.thrust_N /
                                                          (phi.mass_mid_kg - phi.flow_kg_s * (t - mid));
        rounding_scale += (j == 0 || j == 400 ? 0.5 : 1.0) * length / 400 * terms * std::abs(s_at(t) - 1);
      }
      const double error = std::abs(gauss(a, b) - reference);
      const double bound =
          gauss_error_bound(*model, model->expand_primer(lambda0, mid), lambda0.norm(), gauss_piece{a, b, 0, 0.0}, phi);
      INFO((j2 ? (which == 2 ? "J2 circular" : "J2 eccentric") : "Keplerian")
           << " trial " << trial << " piece " << length * n << " rad: error " << error << ", bound " << bound
           << ", scale " << rounding_scale);
      // The reference's own rounding: 256 panels of 8 nodes, each node's value within a few
      // ulps of its terms: 1e-15 of the rounding scale.
      CHECK(error <= bound + 1e-15 * rounding_scale);
      if (!near_zero) {
        // Measured 2e-15 to 2e-11 of the scale, 6e-8 on a steep piece (s from 1.2 to 1.8
        // across it, where the linear part of the remainder bound is loosest): 1e-6 still
        // certifies delta-v to 1e-6 on such a piece.
        CHECK(bound <= 1e-6 * rounding_scale);
      } else if (error > 1e-12 * rounding_scale) {
        ++visible;
        loosest = std::max(loosest, bound / error);
      }
    }
  }
  // Of 80 near-zero pieces the branch point makes about half the errors visible (up to
  // 7e-8 of the scale). The bound is loose there, by 1e7 to 5e10 (measured): its
  // ellipses must keep Re p^T p > 0 with a remainder bounded from the middle's value
  // and rate alone, so next to a zero of p it falls back on the real-line bound. It
  // holds; it is not tight, and the README says so.
  INFO("near-zero pieces with a visible error: " << visible << ", the bound at most " << loosest << " times it");
  CHECK(visible >= 30);
}
