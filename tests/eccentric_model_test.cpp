// The eccentric Keplerian plant (dynamics/eccentric_model.hpp, model.md sec. 12): Gauss's
// B against finite differences of the osculating elements under a small velocity change,
// its reduction to the near-circular matrix at e = 0, its time derivatives against finite
// differences, and the strip bounds of its proof against B on the complex strip.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

#include "core/constants.hpp"
#include "dynamics/eccentric_model.hpp"
#include "dynamics/keplerian_model.hpp"
#include "dynamics/orbital_elements.hpp"

using namespace roeopt;

namespace {

// The chief of these tests: a = 12000 km (any a works: B scales as 1/n), omega and i
// away from special values so that every coupling is present.
chief_orbit eccentric_chief(double e, double theta0 = 0.4) {
  chief_orbit c = chief_orbit::from_semi_major_axis(12000e3, theta0);
  c.eccentricity = e;
  c.inclination_rad = 1.1;
  c.raan_rad = 0.3;
  c.arg_perigee_rad = 0.7;
  return c;
}

keplerian_elements elements_at(const chief_orbit& c, double true_anomaly) {
  return {c.semi_major_axis_m, c.eccentricity,    c.inclination_rad,
          c.raan_rad,          c.arg_perigee_rad, mean_anomaly_from_true(true_anomaly, c.eccentricity)};
}

// d X / d dv (6 x 3, [m per m/s]) by central differences of the exact two-body elements:
// the chief's state at nu, a velocity change h along each RTN axis, the ROE of the
// changed state relative to the chief.
mat63 finite_difference_response(const chief_orbit& c, double true_anomaly, double h) {
  const keplerian_elements chief = elements_at(c, true_anomaly);
  const cartesian_state state = to_cartesian(chief);
  const Eigen::Matrix3d rtn = rtn_basis(state);
  mat63 b;
  for (int k = 0; k < 3; ++k) {
    cartesian_state plus = state, minus = state;
    plus.velocity_mps += h * rtn.col(k);
    minus.velocity_mps -= h * rtn.col(k);
    b.col(k) = (roe_from_elements(chief, to_elements(plus)) - roe_from_elements(chief, to_elements(minus))) / (2 * h);
  }
  return b;
}

}  // namespace

TEST_CASE("eccentric B: Gauss's matrix equals finite differences of the osculating elements", "[unit][eccentric]") {
  for (double e : {0.0, 0.1, 0.5, 0.9}) {
    const chief_orbit c = eccentric_chief(e);
    double worst = 0, worst_public = 0;
    for (int j = 0; j < 36; ++j) {
      const double nu = constants::two_pi * (j + 0.37) / 36;  // all anomalies, none special
      const mat63 b =
          eccentric_model::gauss_control_matrix(c.mean_motion_rad_s, e, c.arg_perigee_rad, c.inclination_rad, nu);
      // h = 1e-3 m/s: truncation ~(h/v)^2 ~ 1e-14 of B, rounding of the ROE (1e-16 a = 1.2e-9 m)
      // over 2h is 6e-7 s, ~1e-9 of B's scale 1/n = 1900 s.
      const mat63 fd = finite_difference_response(c, nu, 1e-3);
      const double scale = fd.cwiseAbs().maxCoeff();
      worst = std::max(worst, (b - fd).cwiseAbs().maxCoeff() / scale);
      // The published dl row [-2 eta^2 / k, 0, 0] (next-wave.md sec. 5) drops O(e) radial and
      // tangential terms: it must be measurably wrong at e > 0 for this test to decide.
      mat63 published = b;
      const double k = 1 + e * std::cos(nu);
      published(roe_l, 0) = -2 * (1 - e * e) / k / c.mean_motion_rad_s;
      published(roe_l, 1) = 0;
      worst_public = std::max(worst_public, (published - fd).cwiseAbs().maxCoeff() / scale);
    }
    INFO("e = " << e << ": worst relative error " << worst << ", the published dl row's " << worst_public);
    // 1e-7 of the largest entry: 100 times the rounding estimate above, while a dropped O(e)
    // term is at least ~e/10 of it (measured: 0.02 at e = 0.1).
    CHECK(worst < 1e-7);
    if (e > 0) CHECK(worst_public > 1e-3);
  }
}

TEST_CASE("eccentric B on a reference deputy orbit: finite differences of the ROE relative to the chief",
          "[unit][eccentric]") {
  // B(t) of the model with reference ROE X_r: the response of X (relative to the chief at
  // its own state at t) to a velocity change of the reference deputy at t. Chief and
  // deputy elements at t: the mean anomalies advance at their own n.
  for (double e : {0.0, 0.1, 0.7}) {
    const chief_orbit c = eccentric_chief(e);
    vec6 reference;
    reference << 120, -9000, 300, -200, 150, 80;
    for (bool planar : {false, true}) {
      vec6 ref = reference;
      if (planar) ref.tail<2>().setZero();
      const eccentric_model model(c, planar, ref);
      const keplerian_elements chief0 = {
          c.semi_major_axis_m, e, c.inclination_rad, c.raan_rad, c.arg_perigee_rad, c.theta0_rad - c.arg_perigee_rad};
      const keplerian_elements deputy0 = deputy_from_roe(chief0, ref);
      const double nd = std::sqrt(constants::mu_earth / std::pow(deputy0.semi_major_axis_m, 3));
      double worst = 0;
      for (int j = 0; j < 24; ++j) {
        const double t = 1.3 * constants::two_pi / c.mean_motion_rad_s * j / 24;
        keplerian_elements chief_t = chief0, deputy_t = deputy0;
        chief_t.mean_anomaly_rad += c.mean_motion_rad_s * t;
        deputy_t.mean_anomaly_rad += nd * t;
        const cartesian_state state = to_cartesian(deputy_t);
        const Eigen::Matrix3d rtn = rtn_basis(state);
        const double h = 1e-3;
        mat63 fd;
        for (int k = 0; k < 3; ++k) {
          cartesian_state plus = state, minus = state;
          plus.velocity_mps += h * rtn.col(k);
          minus.velocity_mps -= h * rtn.col(k);
          fd.col(k) = (roe_from_elements(chief_t, to_elements(plus)) - roe_from_elements(chief_t, to_elements(minus))) /
                      (2 * h);
        }
        if (planar) {
          fd.col(2).setZero();
          fd.bottomRows<2>().setZero();
        }
        const mat63 b = model.control_matrix(t);
        worst = std::max(worst, (b - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff());
      }
      INFO("e = " << e << (planar ? " planar" : " 3D") << ": worst relative error " << worst);
      // As for the chief's B above (rounding of the ROE over the step, ~1e-9 of B); the
      // chief's B instead of the deputy's is off by ~separation / a ~ 1e-3 here.
      CHECK(worst < 1e-7);
    }
  }
}

TEST_CASE("eccentric B: at e = 0 the model is the near-circular keplerian_model", "[unit][eccentric]") {
  for (bool planar : {false, true}) {
    const chief_orbit c = eccentric_chief(0.0);
    const keplerian_model kep(c, planar);
    const eccentric_model ecc(c, planar);
    const double period = constants::two_pi / c.mean_motion_rad_s;
    for (int j = 0; j <= 20; ++j) {
      const double t = 1.7 * period * j / 20;
      mat63 bk, rk, ak, be, re, ae;
      kep.control_matrices(t, bk, &rk, &ak);
      ecc.control_matrices(t, be, &re, &ae);
      if (planar)  // keplerian_model leaves the decoupled normal entries in; the planner ignores them
        for (mat63* m : {&bk, &rk, &ak}) {
          m->col(2).setZero();
          m->bottomRows<2>().setZero();
        }
      // Rounding only: the same formulas with e = 0, eta = 1 (B ~ 1/n, dB/dt ~ 1, d2B ~ n).
      CHECK((bk - be).cwiseAbs().maxCoeff() <= 1e-12 * bk.cwiseAbs().maxCoeff());
      CHECK((rk - re).cwiseAbs().maxCoeff() <= 1e-12 * rk.cwiseAbs().maxCoeff());
      CHECK((ak - ae).cwiseAbs().maxCoeff() <= 1e-12 * ak.cwiseAbs().maxCoeff());
      CHECK((kep.transition(t, 0.3 * t) - ecc.transition(t, 0.3 * t)).cwiseAbs().maxCoeff() == 0);
      if (!planar)
        CHECK((kep.final_influence(t, period) - ecc.final_influence(t, period)).cwiseAbs().maxCoeff() <=
              1e-12 * bk.cwiseAbs().maxCoeff() * 10);
    }
  }
}

TEST_CASE("eccentric B: dB/dt and d2B/dt2 equal finite differences of B", "[unit][eccentric]") {
  for (double e : {0.1, 0.5, 0.9}) {
    const eccentric_model model(eccentric_chief(e));
    const double n = model.mean_motion(), period = constants::two_pi / n;
    double worst_rate = 0, worst_accel = 0;
    for (int j = 0; j < 200; ++j) {
      const double t = 1.3 * period * j / 200;
      mat63 b, rate, accel, bp, bm, rp, rm;
      model.control_matrices(t, b, &rate, &accel);
      // A step of 1e-5 of a revolution: near perigee at e = 0.9 B changes on a time scale
      // of (1 - e)^1.5 / n ~ 0.03 / n, so the central differences' truncation stays ~1e-7.
      const double h = 1e-5 * period * std::pow(1 - e, 1.5);
      model.control_matrices(t + h, bp, &rp, nullptr);
      model.control_matrices(t - h, bm, &rm, nullptr);
      worst_rate = std::max(worst_rate, ((bp - bm) / (2 * h) - rate).cwiseAbs().maxCoeff() /
                                            std::max(rate.cwiseAbs().maxCoeff(), 1e-300));
      worst_accel = std::max(worst_accel, ((rp - rm) / (2 * h) - accel).cwiseAbs().maxCoeff() /
                                              std::max(accel.cwiseAbs().maxCoeff(), 1e-300));
    }
    INFO("e = " << e << ": dB/dt worst " << worst_rate << ", d2B/dt2 worst " << worst_accel);
    // Truncation ~(h / time scale)^2 ~ 1e-9, rounding ~1e-16 / 1e-5 ~ 1e-11: 1e-6 is slack,
    // a wrong chain-rule factor is O(1).
    CHECK(worst_rate < 1e-6);
    CHECK(worst_accel < 1e-6);
  }
}

TEST_CASE("eccentric B: the strip bound holds on the complex strip of the proof", "[unit][eccentric]") {
  // B evaluated at complex mean anomalies by Newton on Kepler's equation in complex
  // arithmetic, along the lines Im M = +-sigma: |B|_F must stay below
  // strip_control_bound(sigma), and up to 0.6 rho it must come within a modest factor
  // of it (a bound far above B would be useless for the certificate). Closer to the edge
  // the bound's kappa sigma overestimates Im E and the ratio grows (measured: 39 at 0.9
  // rho and e = 0.3, 275 at e = 0.7).
  using cx = std::complex<double>;
  for (double e : {0.1, 0.3, 0.5, 0.7}) {
    const eccentric_model model(eccentric_chief(e));
    const chief_orbit& c = model.chief();
    const double eta = std::sqrt(1 - e * e), n = c.mean_motion_rad_s;
    const double cw = std::cos(c.arg_perigee_rad), sw = std::sin(c.arg_perigee_rad);
    const double ex = e * cw, ey = e * sw, cot = std::cos(c.inclination_rad) / std::sin(c.inclination_rad);
    for (double fraction : {0.3, 0.6, 0.9}) {
      const double sigma = fraction * model.strip_half_width();
      const double bound = model.strip_control_bound(sigma);
      double largest = 0;
      for (int j = 0; j < 720; ++j) {
        for (double sign : {1.0, -1.0}) {
          const cx m(constants::two_pi * j / 720, sign * sigma);
          cx ea = m;  // Newton from E = M, continued in small steps of Im M for safety
          for (int step = 1; step <= 20; ++step) {
            const cx mm(m.real(), m.imag() * step / 20);
            for (int it = 0; it < 50; ++it) ea -= (ea - e * std::sin(ea) - mm) / (1.0 - e * std::cos(ea));
          }
          REQUIRE(std::abs(ea - e * std::sin(ea) - m) < 1e-12);
          const cx d = 1.0 - e * std::cos(ea);
          const cx cn = (std::cos(ea) - e) / d, sn = eta * std::sin(ea) / d;
          const cx k = 1.0 + e * cn, two = 2.0 + e * cn;
          const cx ct = cw * cn - sw * sn, st = sw * cn + cw * sn;
          const double cc = e * eta / (1 + eta);
          const cx entries[] = {2 * e / eta * sn,         2 / eta * k,  -2 * eta * eta / k - cc * cn,
                                cc * two * sn / k,        eta * st,     eta * (two * ct + ex) / k,
                                eta * ey * cot * st / k,  -eta * ct,    eta * (two * st + ey) / k,
                                -eta * ex * cot * st / k, eta * ct / k, eta * st / k};
          double sum = 0;
          for (const cx& x : entries) sum += std::norm(x);
          largest = std::max(largest, std::sqrt(sum) / n);
        }
      }
      INFO("e = " << e << ", sigma = " << fraction << " rho: sup |B| on the line " << largest << ", bound " << bound);
      CHECK(largest <= bound);
      if (fraction < 0.7) CHECK(bound <= 60 * largest);
    }
  }
}

TEST_CASE("eccentric B: remainder and switch-search bounds hold on sampled primers", "[unit][eccentric]") {
  for (double e : {0.0, 0.1, 0.3, 0.7}) {
    const eccentric_model model(eccentric_chief(e));
    const double n = model.mean_motion(), period = constants::two_pi / n;
    vec6 lambda0;
    lambda0 << 0.3, -0.8, 0.5, 0.2, -0.4, 0.6;
    // The switch-search bound against |d2p/dt2| from d2B/dt2 on a fine grid of 3 revolutions.
    const double accel_bound = model.primer_accel_bound(lambda0, 0.0, 3 * period);
    double accel_max = 0, keplerian_bound = 0;
    for (int j = 0; j <= 6000; ++j) {
      const double t = 3 * period * j / 6000;
      mat63 b, rate, accel;
      model.control_matrices(t, b, &rate, &accel);
      const vec6 lambda = model.transition(0.0, t).transpose() * lambda0;
      const vec6 lambda_rate = -model.state_matrix().transpose() * lambda;
      accel_max = std::max(accel_max, (accel.transpose() * lambda + 2 * rate.transpose() * lambda_rate).norm());
    }
    // The near-circular search's bound, |d2q/dtau2| <= 4 |w| with q = n primer_map w, in these units.
    keplerian_bound = 4 * (model.transition(0.0, 3 * period).transpose() * lambda0).norm() * n;
    INFO("e = " << e << ": max |p''| " << accel_max << ", bound " << accel_bound << ", Keplerian 4|w| "
                << keplerian_bound);
    CHECK(accel_max <= accel_bound);
    if (e >= 0.7) CHECK(accel_max > keplerian_bound);  // why this model needs its own bound
    // The certificate's remainder bound against the real remainder on discs of a few sizes.
    for (double t_mid : {0.0, 0.25 * period, 0.5 * period, 1.1 * period}) {
      const auto mid = model.expand_primer(lambda0, t_mid);
      for (double r : {0.002 * period, 0.01 * period, 0.02 * period}) {
        const double bound = model.primer_remainder_bound(mid, r);
        for (double z : {-r, -0.5 * r, 0.5 * r, r}) {
          const vec3 p = model.primer_map(t_mid + z) * lambda0;
          const double remainder = (p - mid.value - z * mid.rate).norm();
          INFO("t_mid " << t_mid << " r " << r << " z " << z << ": remainder " << remainder << " bound " << bound);
          CHECK(remainder <= bound);
        }
      }
    }
  }
}

TEST_CASE("eccentric model: bad chiefs are refused", "[unit][eccentric]") {
  chief_orbit c = eccentric_chief(1.0);
  CHECK_THROWS_AS(eccentric_model(c), std::domain_error);
  c = eccentric_chief(0.1);
  c.inclination_rad = 0;
  CHECK_THROWS_AS(eccentric_model(c, false), std::domain_error);
  CHECK_NOTHROW(eccentric_model(c, true));  // planar: no normal thrust
}
