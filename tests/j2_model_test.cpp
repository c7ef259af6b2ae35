// The J2 mean-ROE planner (model.md sec. 10-11): the plant against finite differences
// of the exact secular J2 flow of mean elements, Phi against integration, the
// mean-consistent control matrix against an independent route and against Gauss's,
// an impulse in J2 truth against B_mean dv, and the no-thrust drift against J2 truth.
// Each tolerance has its reason beside it.
#include <catch2/catch.hpp>

#include <boost/numeric/odeint.hpp>
#include <cmath>

#include "core/constants.hpp"
#include "dynamics/j2_mean_model.hpp"
#include "dynamics/keplerian_model.hpp"
#include "dynamics/mean_osculating.hpp"
#include "dynamics/orbital_elements.hpp"
#include "dynamics/truth_propagation.hpp"
#include "integrated_transition.hpp"
#include "solve/truth_check.hpp"

using namespace roeopt;

namespace {

chief_orbit chief_at(double a_m, double e, double i_deg, double omega_deg = 0, double theta0_deg = 0) {
  chief_orbit c = chief_orbit::from_semi_major_axis(a_m, theta0_deg * constants::deg);
  c.eccentricity = e;
  c.inclination_rad = i_deg * constants::deg;
  c.arg_perigee_rad = omega_deg * constants::deg;
  return c;
}

// The exact secular J2 flow of mean elements (first-order theory, Schaub & Junkins
// sec. 9.3): a, e, i constant; Omega, omega and M move at their secular rates.
keplerian_elements secular_flow(const keplerian_elements& x, double t) {
  const double a = x.semi_major_axis_m, e = x.eccentricity, i = x.inclination_rad;
  const double n = std::sqrt(constants::mu_earth / (a * a * a));
  const double p = a * (1 - e * e), eta = std::sqrt(1 - e * e);
  const double k = 0.75 * constants::j2 * std::pow(constants::earth_radius_m / p, 2) * n;
  const double c = std::cos(i);
  keplerian_elements y = x;
  y.raan_rad += -2 * k * c * t;
  y.arg_perigee_rad += k * (5 * c * c - 1) * t;
  y.mean_anomaly_rad += (n + k * eta * (3 * c * c - 1)) * t;
  return y;
}

}  // namespace

TEST_CASE("J2 plant: Phi against finite differences of the exact secular J2 flow", "[numeric][j2]") {
  // A circular chief (the near-circular plant, constant A) and chiefs at e = 0.05 and 0.1
  // (the perigee-frame plant, A varying with the chief's omega): the STM of Koenig et al.
  // with eta = sqrt(1 - e^2), every e-term included.
  for (double e : {0.0, 0.05, 0.1})
    for (double i_deg : {80.0, 30.0, 98.0}) {
      const chief_orbit chief = chief_at(7121e3 / (1 - e), e, i_deg, 40.0, 20.0);
      const j2_mean_model model(chief, 10000.0);
      CHECK(model.state_matrix_varies() == (e > 0));
      const keplerian_elements c0 = chief_elements(chief);
      // About the chief itself, the plant's linearisation point: about a nonzero ROE the
      // flow's Jacobian differs by O(|X| / a) (e.g. 15/4 da / a in the dl-da entry).
      const vec6 x0 = vec6::Zero();
      for (double t : {3000.0, 6.0e4}) {
        const keplerian_elements ct = secular_flow(c0, t);
        mat6 fd;
        // Central differences with 1 m steps: the flow is smooth in the ROE and second
        // order terms (~1 m / a = 1e-7 relative) cancel; rounding of the ROE is 1e-16 a.
        for (int j = 0; j < 6; ++j) {
          vec6 plus = x0, minus = x0;
          plus(j) += 1.0;
          minus(j) -= 1.0;
          const vec6 xp = roe_from_elements(ct, secular_flow(deputy_from_roe(c0, plus), t));
          const vec6 xm = roe_from_elements(ct, secular_flow(deputy_from_roe(c0, minus), t));
          fd.col(j) = (xp - xm) / 2.0;
        }
        const mat6 phi = model.transition(t, 0.0);
        INFO("e = " << e << ", i = " << i_deg << " deg, t = " << t << " s\nfd =\n" << fd << "\nphi =\n" << phi);
        // 1e-6 relative: the linearisation's own error at these ROE is ~|X| / a ~ 1e-6
        // relative in the drift entries, which the central difference removes.
        CHECK((fd - phi).cwiseAbs().maxCoeff() < 1e-6 * phi.cwiseAbs().maxCoeff());
        // Entry by entry where the J2 terms live (each far above that bound), and at e > 0
        // the e-terms of Koenig et al. (the chief's e-vector at both ends).
        for (auto [r, c] : {std::pair{roe_l, roe_a},
                            {roe_l, roe_ix},
                            {roe_iy, roe_a},
                            {roe_iy, roe_ix},
                            {roe_ex, roe_ey},
                            {roe_ey, roe_ex},
                            {roe_l, roe_ex},
                            {roe_l, roe_ey},
                            {roe_ex, roe_a},
                            {roe_ey, roe_a},
                            {roe_ex, roe_ix},
                            {roe_ey, roe_ix},
                            {roe_iy, roe_ex},
                            {roe_iy, roe_ey},
                            {roe_ex, roe_ex},
                            {roe_ey, roe_ey}})
          // The margin: the ROE's rounding from the deputy's and chief's angles, which grow
          // to n t rad, 1e-16 n t a over the 2-m step: 3.5e-10 n t (2e-8 at 10 revolutions).
          CHECK(fd(r, c) == Approx(phi(r, c)).epsilon(1e-6).margin(2e-9 + 1e-9 * model.mean_motion() * t));
        // The e-terms are really there at e > 0: the near-circular plant (eta = 1, no
        // e-terms) misses the flow by more than 1e-4 of it.
        if (e > 0) {
          chief_orbit circular = chief;
          circular.eccentricity = 0;
          const j2_mean_model near_circular(circular, 10000.0);
          CHECK((fd - near_circular.transition(t, 0.0)).cwiseAbs().maxCoeff() > 20e-6 * phi.cwiseAbs().maxCoeff());
        }
      }
    }
}

TEST_CASE("J2 plant at e = 0.05: the mean ROE of the exact secular flow against Phi X0", "[numeric][j2]") {
  // The check: integrate nothing but the secular J2 rates of the chief's and the
  // deputy's mean elements (closed form, secular_flow) from a few-km ROE and compare the
  // ROE at t with Phi(t, 0) X0: the difference is the linearisation's, second order in
  // X0 (|X0|^2 / a ~ 1e-3 m per km^2 times the drift), and halves by four when X0 halves.
  const chief_orbit chief = chief_at(7500e3, 0.05, 98.0, 40.0, 20.0);
  const j2_mean_model model(chief, 6.0e4);
  const keplerian_elements c0 = chief_elements(chief);
  const vec6 x0 = (vec6() << 120.0, -2000.0, 300.0, -250.0, 400.0, -150.0).finished();
  double previous = 0;
  for (double scale : {1.0, 0.5}) {
    const vec6 x = scale * x0;
    const double t = 6.0e4;  // 10 revolutions
    const keplerian_elements ct = secular_flow(c0, t);
    const vec6 exact = roe_from_elements(ct, secular_flow(deputy_from_roe(c0, x), t));
    const vec6 linear = model.transition(t, 0.0) * x;
    const double miss = (exact - linear).cwiseAbs().maxCoeff();
    INFO("scale " << scale << ": exact " << exact.transpose() << "\nlinear " << linear.transpose());
    // Second order: 0.5 m at the full ROE (measured 0.2), a quarter of it at half.
    CHECK(miss < 0.5 * scale * scale);
    if (previous > 0) CHECK(miss == Approx(previous / 4).epsilon(0.1));
    previous = miss;
    // The near-circular plant is off by more (the e-terms and eta: first order in X0,
    // 1.2 m measured at the full ROE, 0.6 m at half, against 0.21 m and 0.05 m).
    chief_orbit circular = chief;
    circular.eccentricity = 0;
    const j2_mean_model near_circular(circular, 6.0e4);
    CHECK((exact - near_circular.transition(t, 0.0) * x).cwiseAbs().maxCoeff() > 5 * miss / scale);
  }
}

TEST_CASE("J2 plant: Phi(t, s) matches integration of dX/dt = A X, and A^2 != 0", "[numeric][j2]") {
  {
    const j2_mean_model model(chief_at(7121e3, 0.0, 80.0), 12000.0);
    const mat6 a = model.state_matrix();
    CHECK(!model.state_matrix_varies());
    CHECK(!(a * a).isZero(0));          // the e-vector rotation: nothing may assume A^2 = 0
    const double s = 100.0, t = 9.0e4;  // 15 revolutions
    const mat6 integrated = roeopt::test::integrated_transition(a, s, t);
    // Integration tolerance 1e-13 on entries of order 1..150: 1e-9 absolute is ample.
    CHECK((integrated - model.transition(t, s)).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((model.transition(t, s) * model.transition(s, t) - mat6::Identity()).cwiseAbs().maxCoeff() < 1e-12);
  }
  for (double e : {0.001, 0.1}) {
    // The eccentric chief: A(t) varies with omega(t); dPhi/dt = A(t) Phi integrated.
    const j2_mean_model model(chief_at(7121e3 / (1 - e), e, 80.0, 30.0), 12000.0);
    REQUIRE(model.state_matrix_varies());
    const double s = 100.0, t = 9.0e4;
    const mat6 integrated =
        roeopt::test::integrated_varying_transition([&](double time) { return model.state_matrix_at(time); }, s, t);
    INFO("e = " << e << "\nintegrated\n" << integrated << "\nclosed form\n" << model.transition(t, s));
    CHECK((integrated - model.transition(t, s)).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((model.transition(t, s) * model.transition(s, t) - mat6::Identity()).cwiseAbs().maxCoeff() < 1e-12);
    // dA/dt against a central difference (A turns at omega' ~ 1e-6 rad/s: truncation ~1e-16).
    const double h = 10.0, tm = 5000.0;
    const mat6 fd = (model.state_matrix_at(tm + h) - model.state_matrix_at(tm - h)) / (2 * h);
    CHECK((fd - model.state_matrix_rate_at(tm)).cwiseAbs().maxCoeff() <=
          1e-6 * model.state_matrix_rate_at(tm).cwiseAbs().maxCoeff() + 1e-20);
    CHECK(model.state_matrix_rate_at(tm).cwiseAbs().maxCoeff() > 0);
  }
  // theta advances at n + kappa (eta P + Q) (model.md sec. 10).
  const j2_mean_model model(chief_at(7500e3, 0.05, 80.0), 12000.0);
  const auto& j = model.secular();
  CHECK(j.eta == Approx(std::sqrt(1 - 0.05 * 0.05)).epsilon(1e-15));
  CHECK(model.arg_latitude_rate() == Approx(model.mean_motion() + j.kappa * (j.eta * j.p + j.q)).epsilon(1e-15));
}

TEST_CASE("J2 control matrix: the Fourier series reproduces the mean response and its derivatives", "[numeric][j2]") {
  // e = 0.001 over 2 revolutions (the thesis's chiefs), and e = 0.1 over 15 (the
  // chief's perigee turns by 0.03 rad at i = 80 deg: B is interpolated in omega).
  for (auto [e, tf] : {std::pair{0.001, 12000.0}, {0.1, 9.6e4}}) {
    const chief_orbit chief = chief_at(7121e3 / (1 - e), e, 80.0, 30.0, 10.0);
    const j2_mean_model model(chief, tf);
    for (double f : {0.0103, 0.3807, 0.5, 0.9259, 1.0}) {
      const double t = f * tf;
      // Off the 64-point grid: the series must be the function, not an interpolant of
      // it; at the chief's omega(t), not a frozen one.
      const mat63 direct = mean_roe_velocity_response(chief, model.arg_perigee(t), model.arg_latitude(t));
      mat63 b, rate, accel;
      model.control_matrices(t, b, &rate, &accel);
      // The response is computed by central differences to ~1e-9 relative (see
      // mean_roe_velocity_response): 1e-8 of B's size. The quadratic interpolation in
      // omega adds at most h^3 / (9 sqrt 3) |d3B/domega3| ~ 0.06 h^3 e |B| (B depends
      // on omega at O(e)): 1e-7 at e = 0.1, h = 0.015 rad (measured 4e-9).
      const double interpolation = e * std::pow(model.arg_perigee_half_span_rad(), 3) * 0.1;
      INFO("e = " << e << " t = " << t
                  << ": |B - direct| / |B| = " << (b - direct).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff());
      CHECK((b - direct).cwiseAbs().maxCoeff() < (1e-8 + interpolation) * b.cwiseAbs().maxCoeff());
      // Without the omega motion (B frozen at omega_m), the error is first order in
      // omega - omega_m: far above at the transfer's ends, where e > 0.01.
      if (e > 0.01 && (f < 0.05 || f > 0.95)) {
        const mat63 frozen = mean_roe_velocity_response(chief, model.frozen_arg_perigee_rad(), model.arg_latitude(t));
        CHECK((frozen - direct).cwiseAbs().maxCoeff() > 100 * (b - direct).cwiseAbs().maxCoeff());
      }
      const double h = 0.5;
      mat63 bp, bm, rp, rm;
      model.control_matrices(t + h, bp, &rp, nullptr);
      model.control_matrices(t - h, bm, &rm, nullptr);
      // Central differences over 1 s of a function with period ~6000 s: error ~ (n h)^2 / 6 ~ 1e-7.
      CHECK(((bp - bm) / (2 * h) - rate).cwiseAbs().maxCoeff() < 1e-6 * rate.cwiseAbs().maxCoeff());
      CHECK(((rp - rm) / (2 * h) - accel).cwiseAbs().maxCoeff() < 1e-6 * accel.cwiseAbs().maxCoeff());
    }
  }
}

TEST_CASE("J2 control matrix: the tabulated route (forward map's Jacobian) against the iterated inverse map",
          "[numeric][j2]") {
  // B_mean is tabulated from mean_roe_velocity_response_by_forward_map (the inverse
  // function theorem on mean_to_osculating); mean_roe_velocity_response iterates
  // osculating_to_mean on each differenced state instead: independent routes to one
  // derivative. Thesis-like chiefs and e up to 0.1, several perigees, inclinations and
  // latitudes.
  double worst = 0;
  for (double e : {0.0, 0.001, 0.01, 0.1})
    for (double i_deg : {45.0, 80.0, 98.4})
      for (double omega : {0.0, 0.5, 2.0, 4.0})
        for (int j = 0; j < 16; ++j) {
          const chief_orbit chief = chief_at(7121e3, e, i_deg);
          const double theta = 0.1 + constants::two_pi * j / 16;
          const mat63 iterated = mean_roe_velocity_response(chief, omega, theta);
          const mat63 tabulated = mean_roe_velocity_response_by_forward_map(chief, omega, theta);
          const double difference = (iterated - tabulated).cwiseAbs().maxCoeff() / iterated.cwiseAbs().maxCoeff();
          worst = std::max(worst, difference);
          INFO("e = " << e << " i = " << i_deg << " omega = " << omega << " theta = " << theta);
          // Each route's noise: 7e-13 (iterated) and 2e-13 (tabulated) of B's scale in the
          // harmonics, up to ~1e-11 in a single entry at one latitude (measured 1.1e-11 at
          // most); 3e-11 leaves a factor 3 for the rounding of other platforms.
          CHECK(difference < 3e-11);
        }
  // Not the same computation: the routes differ by their noise.
  CHECK(worst > 0);
}

TEST_CASE("J2 control matrix: mean-consistent, O(J2) away from Gauss's, by two routes", "[numeric][j2]") {
  const chief_orbit chief = chief_at(7121e3, 0.001, 80.0);
  const j2_mean_model j2(chief, 12000.0);
  const keplerian_model kep(chief);
  double largest_difference = 0;
  for (double t : {0.0, 1500.0, 3000.0, 4500.0}) {
    // Gauss's B at the same mean argument of latitude: J2 changes B by O(gamma2) ~ 5e-4.
    mat63 bj, bk;
    j2.control_matrices(t, bj, nullptr, nullptr);
    bk = kep.control_matrix(0.0);
    // Same theta for both (the Keplerian model's theta0 + n t differs from J2's).
    {
      const double theta = j2.arg_latitude(t);
      const keplerian_model at_theta(chief_orbit::from_semi_major_axis(chief.semi_major_axis_m, theta));
      bk = at_theta.control_matrix(0.0);
    }
    const double scale = bk.cwiseAbs().maxCoeff();
    largest_difference = std::max(largest_difference, (bj - bk).cwiseAbs().maxCoeff() / scale);
    CHECK((bj - bk).cwiseAbs().maxCoeff() < 5e-3 * scale);

    // The second route: B_mean = (d mean / d osc) (d osc / d v) with the Jacobian of the
    // osculating -> mean map taken as the inverse of the FORWARD map's Jacobian (central
    // differences of mean_to_osculating in nonsingular elements), against the response
    // through the iterated inverse map that the model uses.
    const double theta = j2.arg_latitude(t);
    const double omega = j2.frozen_arg_perigee_rad();
    auto nonsingular = [](const keplerian_elements& x) {
      vec6 y;
      y << x.semi_major_axis_m, x.arg_perigee_rad + x.mean_anomaly_rad, x.eccentricity * std::cos(x.arg_perigee_rad),
          x.eccentricity * std::sin(x.arg_perigee_rad), x.inclination_rad, x.raan_rad;
      return y;
    };
    auto elements = [](const vec6& y) {
      keplerian_elements x;
      x.semi_major_axis_m = y(0);
      x.eccentricity = std::hypot(y(2), y(3));
      x.arg_perigee_rad = std::atan2(y(3), y(2));
      x.mean_anomaly_rad = y(1) - x.arg_perigee_rad;
      x.inclination_rad = y(4);
      x.raan_rad = y(5);
      return x;
    };
    keplerian_elements mean{
        chief.semi_major_axis_m, chief.eccentricity, chief.inclination_rad, 0.0, omega, theta - omega};
    const vec6 y0 = nonsingular(mean);
    mat6 forward;
    const vec6 steps = (vec6() << 1.0, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7).finished();
    for (int j = 0; j < 6; ++j) {
      vec6 yp = y0, ym = y0;
      yp(j) += steps(j);
      ym(j) -= steps(j);
      vec6 diff = nonsingular(mean_to_osculating(elements(yp))) - nonsingular(mean_to_osculating(elements(ym)));
      diff(1) = wrap_pi(diff(1));
      diff(5) = wrap_pi(diff(5));
      forward.col(j) = diff / (2 * steps(j));
    }
    const keplerian_elements osc = mean_to_osculating(mean);
    const cartesian_state state = to_cartesian(osc);
    const Eigen::Matrix3d rtn = rtn_basis(state);
    Eigen::Matrix<double, 6, 3> gauss;  // d(osc nonsingular)/dv_rtn
    for (int k = 0; k < 3; ++k) {
      cartesian_state plus = state, minus = state;
      plus.velocity_mps += 1e-3 * rtn.col(k);
      minus.velocity_mps -= 1e-3 * rtn.col(k);
      vec6 diff = nonsingular(to_elements(plus)) - nonsingular(to_elements(minus));
      diff(1) = wrap_pi(diff(1));
      diff(5) = wrap_pi(diff(5));
      gauss.col(k) = diff / 2e-3;
    }
    const Eigen::Matrix<double, 6, 3> mean_rates = forward.inverse() * gauss;
    // Nonsingular element rates -> ROE rates at the chief (model.md sec. 2), times a.
    const double a = chief.semi_major_axis_m, ci = std::cos(chief.inclination_rad),
                 si = std::sin(chief.inclination_rad);
    mat63 route2;
    route2.row(roe_a) = mean_rates.row(0);
    route2.row(roe_l) = a * (mean_rates.row(1) + ci * mean_rates.row(5));
    route2.row(roe_ex) = a * mean_rates.row(2);
    route2.row(roe_ey) = a * mean_rates.row(3);
    route2.row(roe_ix) = a * mean_rates.row(4);
    route2.row(roe_iy) = a * si * mean_rates.row(5);
    const mat63 route1 = mean_roe_velocity_response(chief, omega, theta);
    INFO("t = " << t << "\nroute1 =\n" << route1 << "\nroute2 =\n" << route2);
    // Both routes are central differences (1e-7 steps in the elements: truncation ~1e-14,
    // rounding ~1e-9 relative); the forward-map Jacobian's inverse reproduces the iterated
    // inverse map's response to ~1e-7 of B's scale.
    CHECK((route1 - route2).cwiseAbs().maxCoeff() < 1e-6 * scale);
  }
  // The correction is really there: far above the routes' agreement.
  CHECK(largest_difference > 1e-5);
}

TEST_CASE("no-thrust drift: J2 truth against the J2 model, and the Keplerian model's miss", "[numeric][j2][truth]") {
  // Case B/C chief, the thesis's initial ROE (3D).
  const chief_orbit chief = chief_at(7121e3, 0.001, 80.0);
  vec6 x0;
  x0 << 50, -10000, 230, -50, 0, 0;
  thrust_schedule coast;
  truth_settings j2_truth;
  j2_truth.model = truth_model::j2;
  struct span {
    double revolutions, j2_bound_m;
  };
  // The stated bounds: 5 cm over 2 orbits and 0.5 m over 15 orbits.
  for (const span s : {span{2, 0.05}, span{15, 0.5}}) {
    const double tf = s.revolutions * constants::two_pi / chief.mean_motion_rad_s;
    const j2_mean_model j2(chief, tf);
    const keplerian_model kep(chief);
    const truth_result flown = fly_truth(chief_elements(chief), x0, 350.0, tf, coast, j2_truth);
    REQUIRE(flown.ok);
    const double j2_miss = (flown.final_roe_m - j2.transition(tf, 0) * x0).lpNorm<Eigen::Infinity>();
    const double kep_miss = (flown.final_roe_m - kep.transition(tf, 0) * x0).lpNorm<Eigen::Infinity>();
    INFO(s.revolutions << " rev: J2 model miss " << j2_miss << " m, Keplerian model miss " << kep_miss << " m");
    CHECK(j2_miss < s.j2_bound_m);
    CHECK(kep_miss > 1.0);  // metres: J2 is what the Keplerian model leaves out
    // The residual has two parts. The linearisation's, second order in the ROE (e.g.
    // (15/8) n da^2 t in dl, 6 cm over 15 revolutions at da = 50 m), is the two-body
    // truth's miss against the Keplerian model, and halving the ROE quarters it. The
    // rest is the first-order J2 theory's own error (second-order J2, the eta = 1 plant,
    // the frozen chief eccentricity), linear in the ROE: halving them halves it.
    truth_settings two_body;
    two_body.model = truth_model::two_body;
    auto residuals = [&](const vec6& x) {
      const truth_result j = fly_truth(chief_elements(chief), x, 350.0, tf, coast, j2_truth);
      const truth_result k = fly_truth(chief_elements(chief), x, 350.0, tf, coast, two_body);
      REQUIRE(j.ok);
      REQUIRE(k.ok);
      const vec6 nonlinear = k.final_roe_m - kep.transition(tf, 0) * x;
      const vec6 theory = (j.final_roe_m - j2.transition(tf, 0) * x) - nonlinear;
      return std::pair{nonlinear.lpNorm<Eigen::Infinity>(), theory.lpNorm<Eigen::Infinity>()};
    };
    const auto [nonlinear_full, theory_full] = residuals(x0);
    const auto [nonlinear_half, theory_half] = residuals(0.5 * x0);
    INFO("linearisation " << nonlinear_full << " -> " << nonlinear_half << " m, J2 theory " << theory_full << " -> "
                          << theory_half << " m");
    // Ratios within 10 %: each part's other-order remainder is a few percent of it.
    CHECK(nonlinear_full / nonlinear_half == Approx(4.0).epsilon(0.1));
    CHECK(theory_full / theory_half == Approx(2.0).epsilon(0.1));
  }
}

TEST_CASE("J2 control matrix: an impulse in J2 truth moves the mean ROE by B_mean dv", "[numeric][j2][truth]") {
  // The physical check of B_mean, sharing nothing with its construction but the
  // osculating -> mean map: the chief is flown in J2 truth (osculating Cartesian, mu +
  // J2), an impulse dv is applied to a copy of its state along each RTN axis at several
  // times, and the mean ROE of that copy against the chief (osculating_to_mean of both,
  // roe_from_elements) is compared with B_mean dv. Central in dv (+-1 mm/s), so the
  // jump's second order (dv / v ~ 1e-7 of it) cancels.
  // B_mean is that of a J2 model of the chief as truth has it at that moment (its mean
  // elements, theta and omega; a 1-s transfer, so omega is frozen where it is), and the
  // two agree to 1e-7 of B's scale (~2 / n = 1.9e3 m per m/s): the Fourier series'
  // truncation (~1e-5 m per m/s, 5e-9) and the rounding of the impulse's ROE (~2 m out
  // of elements of 7e6 m: 1e-9), with a margin of 10 (measured 7e-9 at most).
  // The transfer's own model (omega frozen at mid-transfer) differs from it by e times
  // omega's motion since (1e-5 of the scale over 1.5 revolutions): reported, not checked
  // here (the plant's documented approximation, dynamics/j2_mean_model.hpp).
  for (const double i_deg : {80.0, 98.0}) {
    const chief_orbit chief = chief_at(7121e3, 0.001, i_deg, 30.0, 10.0);
    const double revolution_s = constants::two_pi / chief.mean_motion_rad_s;
    const double tf = 3 * revolution_s;
    const j2_mean_model j2(chief, tf);
    truth_settings settings;
    settings.model = truth_model::j2;
    for (int k = 0; k <= 12; ++k) settings.sample_times_s.push_back(tf * k / 12.0);
    const truth_result flown = fly_truth(chief_elements(chief), vec6::Zero(), 350.0, tf, thrust_schedule{}, settings);
    REQUIRE(flown.ok);
    double worst_here = 0, worst_transfer = 0;
    for (const auto& sample : flown.samples) {
      const cartesian_state& c = sample.chief;
      const keplerian_elements chief_mean = osculating_to_mean(to_elements(c));
      const double theta = chief_mean.arg_perigee_rad + chief_mean.mean_anomaly_rad;
      const Eigen::Matrix3d rtn = rtn_basis(c);
      constexpr double dv = 1e-3;  // [m/s]
      mat63 measured;
      for (int axis = 0; axis < 3; ++axis) {
        cartesian_state plus = c, minus = c;
        plus.velocity_mps += dv * rtn.col(axis);
        minus.velocity_mps -= dv * rtn.col(axis);
        measured.col(axis) = (roe_from_elements(chief_mean, osculating_to_mean(to_elements(plus))) -
                              roe_from_elements(chief_mean, osculating_to_mean(to_elements(minus)))) /
                             (2 * dv);
      }
      chief_orbit here = chief_orbit::from_semi_major_axis(chief_mean.semi_major_axis_m, theta);
      here.eccentricity = chief_mean.eccentricity;
      here.inclination_rad = chief_mean.inclination_rad;
      here.raan_rad = chief_mean.raan_rad;
      here.arg_perigee_rad = chief_mean.arg_perigee_rad;
      const mat63 b_here = j2_mean_model(here, 1.0).control_matrix(0.0);
      // The transfer model's time at which its theta(t) is this chief's mean theta (the
      // first-order theta rate differs from truth's at O(J2^2)).
      const double rate = j2.arg_latitude(1.0) - j2.arg_latitude(0.0);
      const double t_model = sample.t_s + wrap_pi(theta - j2.arg_latitude(sample.t_s)) / rate;
      const mat63 b_transfer = j2.control_matrix(t_model);
      const double scale = b_here.cwiseAbs().maxCoeff();
      const double omega_moved = std::abs(wrap_pi(chief_mean.arg_perigee_rad - j2.frozen_arg_perigee_rad()));
      const double here_error = (measured - b_here).cwiseAbs().maxCoeff() / scale;
      const double transfer_error = (measured - b_transfer).cwiseAbs().maxCoeff() / scale;
      INFO("i " << i_deg << " t " << sample.t_s << " s: |measured - B_mean| " << here_error << " (this chief's), "
                << transfer_error << " (the transfer's; e |d omega| " << chief_mean.eccentricity * omega_moved
                << ")\nmeasured\n"
                << measured << "\nB_mean\n"
                << b_here);
      CHECK(here_error < 1e-7);
      worst_here = std::max(worst_here, here_error);
      worst_transfer = std::max(worst_transfer, transfer_error);
    }
    // The J2 part of B_mean is what the impulse measures: Gauss's B at the same theta
    // misses it by ~5e-4 of the scale, far more than the agreement above.
    const keplerian_model kep(chief_orbit::from_semi_major_axis(chief.semi_major_axis_m, j2.arg_latitude(0.0)));
    const mat63 b0 = j2.control_matrix(0.0);
    CHECK((b0 - kep.control_matrix(0.0)).cwiseAbs().maxCoeff() > 100 * worst_here * b0.cwiseAbs().maxCoeff());
    UNSCOPED_INFO("i " << i_deg << ": largest |measured - B_mean| " << worst_here << " (this chief's), "
                       << worst_transfer << " (the transfer's) of B's scale");
  }
}
