// Truth flights (model.md sec. 9): Keplerian invariants in two-body, Gauss's da for a short
// tangential burn, mass flow, impact and budget statuses, samples, the second-order miss of
// the linear Keplerian model, and a J2 coast whose mean elements stay put.
#include "dynamics/truth_propagation.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/constants.hpp"
#include "dynamics/j2_gravity.hpp"
#include "dynamics/mean_osculating.hpp"
#include "dynamics/keplerian_model.hpp"

using namespace roeopt;
using constants::deg;
using constants::pi;

namespace {

const keplerian_elements thesis_chief{7121e3, 0.001, 80.0 * deg, 0.0, 0.0, 0.0};
const vec6 thesis_roe = (vec6() << 50, -10000, 230, -50, 89.986, 1.571).finished();
const double n_thesis = std::sqrt(constants::mu_earth / std::pow(7121e3, 3));
const double period = 2.0 * pi / n_thesis;

double angle_diff(double x, double y) { return std::abs(wrap_pi(x - y)); }

}  // namespace

TEST_CASE("the J2 acceleration is the gradient of the J2 potential", "[numeric][truth]") {
  auto potential = [](const vec3& r) {
    const double rn = r.norm(), s = r.z() / rn;
    return constants::mu_earth / rn *
           (1.0 - constants::j2 * std::pow(constants::earth_radius_m / rn, 2) * (1.5 * s * s - 0.5));
  };
  const vec3 r{4000e3, -3000e3, 5000e3};
  const double h = 1.0;  // [m]: central differences, truncation ~ h^2 |U'''| ~ 1e-12 m/s^2
  vec3 fd;
  for (int j = 0; j < 3; ++j) {
    vec3 p = r, m = r;
    p(j) += h;
    m(j) -= h;
    fd(j) = (potential(p) - potential(m)) / (2 * h);
  }
  const vec3 g = earth_j2_gravity_mps2(r);
  // Rounding of U ~ 5e7 m^2/s^2 over 2 h: ~1e-8 m/s^2 against |g| ~ 5 m/s^2.
  CHECK((g - fd).norm() < 1e-7);
  // The J2 part is ~1e-3 of the point mass.
  const double ratio = j2_acceleration(r, constants::mu_earth, constants::j2, constants::earth_radius_m).norm() /
                       point_mass_acceleration(r, constants::mu_earth).norm();
  CHECK(ratio > 1e-4);
  CHECK(ratio < 3e-3);
}

TEST_CASE("truth_model to_string / from_string round trip", "[unit][truth]") {
  for (truth_model m : {truth_model::two_body, truth_model::j2}) CHECK(truth_model_from_string(to_string(m)) == m);
  CHECK_FALSE(truth_model_from_string("J2").has_value());
  CHECK_FALSE(truth_model_from_string("").has_value());
}

TEST_CASE("two-body coast keeps the Keplerian elements of both spacecraft", "[numeric][truth]") {
  truth_settings settings;
  settings.sample_times_s = {0.0, 0.5 * period, 2.0 * period};
  const truth_result r = fly_truth(thesis_chief, thesis_roe, 350.0, 2.0 * period, {}, settings);
  REQUIRE(r.ok);
  REQUIRE(r.samples.size() == 3);
  const keplerian_elements dep0 = deputy_from_roe(thesis_chief, thesis_roe);
  for (const truth_sample& s : r.samples) {
    for (int who = 0; who < 2; ++who) {
      const keplerian_elements k0 = who == 0 ? thesis_chief : dep0;
      const keplerian_elements k = to_elements(who == 0 ? s.chief : s.deputy);
      // 1e-9 relative (the brief): rel_tol 1e-12 per step over ~200 steps; measured ~1e-12.
      CHECK(std::abs(k.semi_major_axis_m / k0.semi_major_axis_m - 1.0) < 1e-9);
      // e ~ 1e-3 is itself a small quantity: a position error dx changes it by ~dx / a, so it is
      // checked in absolute terms. The integration error peaks at ~2e-4 m (1.7e-12 in e, at
      // half a period); 1e-11 is 70 micrometres of a 7121 km orbit.
      CHECK(std::abs(k.eccentricity - k0.eccentricity) < 1e-11);
      CHECK(std::abs(k.inclination_rad - k0.inclination_rad) < 1e-9);
      CHECK(angle_diff(k.raan_rad, k0.raan_rad) < 1e-9);
      // omega of an e = 1e-3 orbit: a position error dx moves it by dx / (a e); measured
      // 2.2e-10 rad at half a period, so 1e-9 rad holds with a margin of 4.
      CHECK(angle_diff(k.arg_perigee_rad, k0.arg_perigee_rad) < 1e-9);
    }
    CHECK(s.mass_kg == 350.0);
  }
  // Two-body: mean = osculating, so the ROE at t = 0 are the configured ones, and after two
  // revolutions only dlambda has moved, by -1.5 n t X_a to first order (model.md sec. 3).
  CHECK((r.samples[0].mean_roe_m - thesis_roe).cwiseAbs().maxCoeff() < 1e-8);
  const vec6 change = r.final_roe_m - thesis_roe;
  CHECK(change(roe_l) == Approx(-1.5 * n_thesis * 2.0 * period * 50.0).epsilon(1e-3));      // second order: 1e-5
  for (int j : {roe_a, roe_ex, roe_ey, roe_ix, roe_iy}) CHECK(std::abs(change(j)) < 1e-4);  // ~1e-6 m measured
  CHECK((r.samples[2].mean_roe_m - r.final_roe_m).cwiseAbs().maxCoeff() == 0.0);
  CHECK(r.final_mass_kg == 350.0);
  CHECK(r.delta_v_mps == 0.0);
  CHECK(r.samples[1].t_s == 0.5 * period);
  // The chief's RTN offset at t = 0: 10 km behind along-track to first order (model.md sec. 7
  // with dlambda = -10000 m and 2 dex sin(theta) - 2 dey cos(theta) = +100 m at theta = 0).
  CHECK(r.samples[0].relative_rtn_m(1) == Approx(-10000 + 100).margin(30));
  UNSCOPED_INFO("two-body 2-rev coast: " << r.steps << " steps");
  CHECK(r.steps < 2000);
}

TEST_CASE("a short tangential burn changes a by (2/n)(T/m) dt; the mass falls by T dt / c", "[numeric][truth]") {
  // Circular chief, deputy on it (zero ROE): Gauss da/dt = 2 a^2 v_t / mu = (2/n) u_t at e = 0.
  const keplerian_elements chief{7121e3, 0.0, 80.0 * deg, 0.0, 0.0, 0.0};
  const double thrust = 0.1, c = 762.6568 * constants::g0, m0 = 350.0;
  const double t_on = 1000.0, dt = 300.0;
  thrust_schedule schedule;
  schedule.switch_times_s = {t_on, t_on + dt};
  schedule.direction_rtn = [](double) { return vec3(0, 1, 0); };
  schedule.thrust_N = thrust;
  schedule.exhaust_velocity_mps = c;
  truth_settings settings;
  settings.sample_times_s = {t_on, t_on + dt};
  const truth_result r = fly_truth(chief, vec6::Zero(), m0, 3000.0, schedule, settings);
  REQUIRE(r.ok);
  const double da =
      to_elements(r.samples[1].deputy).semi_major_axis_m - to_elements(r.samples[0].deputy).semi_major_axis_m;
  const double gauss = 2.0 / n_thesis * thrust / m0 * dt;  // 163 m
  // Relative 1e-4: the burn's own e ~ 2 dv / v ~ 4e-5 enters da/dt at first order, the mass
  // at 2.5e-5 (T dt / (c m0)); measured agreement 3.4e-5.
  CHECK(da == Approx(gauss).epsilon(1e-4));
  // The chief does not thrust; X_a at tf is the deputy's da (two-body: a constant after the burn).
  CHECK(r.final_roe_m(roe_a) == Approx(da).epsilon(1e-9));
  // dm/dt = -T/c exactly on the arc: only the integrator tolerance (1e-12) remains.
  CHECK(r.final_mass_kg == Approx(m0 - thrust * dt / c).epsilon(1e-12));
  CHECK(r.samples[0].mass_kg == m0);
  // The delta-v, the integral of T/m integrated with the state (1e-12 of a n per step,
  // ~10 steps on the burn, of a 0.09 m/s figure): 1e-10 relative.
  CHECK(r.delta_v_mps == Approx(c * std::log(m0 / (m0 - thrust * dt / c))).epsilon(1e-10));
  CHECK(r.delta_v_mps == Approx(thrust / m0 * dt).epsilon(1e-4));  // rocket equation vs T dt / m0
}

TEST_CASE("the flight's delta-v is the integral of nu T / m with the deputy's own mass and shadow",
          "[numeric][truth]") {
  // truth_result::delta_v_mps integrates nu T / m along the flight (a state of its own),
  // nu from the deputy's own position: here a "shadow" where its ECI y < 0 (nu = 1/4
  // there), crossed once by a burn of 3000 s (the chief at y = 0 at half a revolution).
  // Against the same integral built from where the flight's deputy itself crosses y = 0
  // (its samples every 10 ms there, interpolated): T/m of the always-on mass, full
  // before the crossing and a quarter after. Two deputies, one 20 km ahead of
  // the other, cross at different times, so get different delta-v.
  const keplerian_elements chief{7121e3, 0.0, 80.0 * deg, 0.0, 0.0, 0.0};
  const double thrust = 0.1, c = 762.6568 * constants::g0, m0 = 350.0;
  const double revolution_s = constants::two_pi / n_thesis;
  const double t_on = 0.3 * revolution_s, dt = 3000.0;
  thrust_schedule schedule;
  schedule.switch_times_s = {t_on, t_on + dt};
  schedule.direction_rtn = [](double) { return vec3(0, 1, 0); };
  schedule.thrust_N = thrust;
  schedule.exhaust_velocity_mps = c;
  schedule.availability = [](double, const vec3& r) { return r.y() < 0 ? 0.25 : 1.0; };
  std::vector<double> delta_v;
  for (const double along_m : {0.0, 20000.0}) {
    vec6 roe = vec6::Zero();
    roe(roe_l) = along_m;
    // Where this deputy crosses y = 0: the flight sampled every 10 ms there, so that its
    // steps there are 10 ms at most (nu's jump falls inside one).
    truth_settings sampled;
    for (int k = -2000; k <= 2000; ++k) sampled.sample_times_s.push_back(0.5 * revolution_s + 0.01 * k);
    const truth_result first = fly_truth(chief, roe, m0, 2 * revolution_s, schedule, sampled);
    REQUIRE(first.ok);
    double crossing = NAN;
    for (std::size_t k = 1; k < first.samples.size() && std::isnan(crossing); ++k) {
      const double y0 = first.samples[k - 1].deputy.position_m.y(), y1 = first.samples[k].deputy.position_m.y();
      if (y0 >= 0 && y1 < 0) crossing = first.samples[k - 1].t_s + 0.01 * y0 / (y0 - y1);
    }
    REQUIRE(std::isfinite(crossing));
    const truth_result& r = first;
    const double mass_at_crossing = m0 - thrust * (crossing - t_on) / c;
    const double expected =
        c * std::log(m0 / mass_at_crossing) +
        c * std::log(mass_at_crossing / (mass_at_crossing - 0.25 * thrust * (t_on + dt - crossing) / c));
    INFO("along-track " << along_m << " m: crosses y = 0 at " << crossing << " s; delta-v " << r.delta_v_mps
                        << " m/s, expected " << expected << ", c ln(m0/mf) " << c * std::log(m0 / r.final_mass_kg));
    // The step holding nu's jump integrates it with its stages' weights, off by at most
    // a stage weight (< 0.1) x 10 ms x 3/4 T/m = 2e-7 m/s: 5e-7 relative (1.3e-7
    // measured); the crossing's interpolation (~1e-9 s) adds nothing visible.
    CHECK(r.delta_v_mps == Approx(expected).epsilon(5e-7));
    // The same ODE's mass gives it by the rocket equation: mass and delta-v see the same
    // jump through different integrands (5e-9 measured).
    CHECK(r.delta_v_mps == Approx(c * std::log(m0 / r.final_mass_kg)).epsilon(1e-7));
    delta_v.push_back(r.delta_v_mps);
  }
  // The deputy ahead enters the shadow earlier: less delta-v (by 3/4 T/m for ~3 s).
  CHECK(delta_v[0] - delta_v[1] > 0.75 * thrust / m0 * 2.0);
}

TEST_CASE("an orbit reaching the Earth stops with a status, not a crash", "[numeric][truth]") {
  // Perigee 6500 km x 0.9 = 5850 km < R_E; start at apogee (M = pi), so it crashes ~ half a period later.
  const keplerian_elements low{6500e3, 0.1, 50.0 * deg, 0.0, 0.0, pi};
  truth_settings settings;
  settings.sample_times_s = {10.0, 5000.0};
  const truth_result r = fly_truth(low, vec6::Zero(), 350.0, 6000.0, {}, settings);
  CHECK_FALSE(r.ok);
  CHECK_THAT(r.message, Catch::Contains("reaches the Earth's surface at t ="));
  CHECK(r.samples.size() == 1);  // the one before the impact
  CHECK(std::isnan(r.final_mass_kg));
  CHECK(std::isnan(r.delta_v_mps));
  // The impact time: r(E) = a (1 - e cos E) = R_E, after the apogee passage (E from pi on).
  const double e_hit = 2.0 * pi - std::acos((1.0 - constants::earth_radius_m / 6500e3) / 0.1);
  const double m_hit = e_hit - 0.1 * std::sin(e_hit);
  const double t_hit = (m_hit - pi) / std::sqrt(constants::mu_earth / std::pow(6500e3, 3));
  INFO(r.message);
  const std::size_t at = r.message.find("t = ");
  REQUIRE(at != std::string::npos);
  // Located by bisection within the step: the integration error (sub-millisecond) only.
  CHECK(std::stod(r.message.substr(at + 4)) == Approx(t_hit).margin(1e-3));
}

TEST_CASE("step budget and bad inputs", "[unit][truth]") {
  truth_settings few;
  few.max_steps = 5;
  const truth_result r = fly_truth(thesis_chief, thesis_roe, 350.0, period, {}, few);
  CHECK_FALSE(r.ok);
  CHECK_THAT(r.message, Catch::Contains("step budget"));
  CHECK(r.steps == 5);

  thrust_schedule s;
  s.thrust_N = 0.1;
  s.exhaust_velocity_mps = 7000;
  s.direction_rtn = [](double) { return vec3(0, 1, 0); };
  s.switch_times_s = {200.0, 100.0};
  CHECK_THROWS_AS(fly_truth(thesis_chief, thesis_roe, 350.0, 1000.0, s, {}), std::invalid_argument);
  s.switch_times_s = {100.0, 2000.0};  // beyond tf
  CHECK_THROWS_AS(fly_truth(thesis_chief, thesis_roe, 350.0, 1000.0, s, {}), std::invalid_argument);
  s.switch_times_s = {100.0};
  s.direction_rtn = [](double) { return vec3(0, 2, 0); };  // not a unit vector
  CHECK_THROWS_AS(fly_truth(thesis_chief, thesis_roe, 350.0, 1000.0, s, {}), std::invalid_argument);
  s.direction_rtn = nullptr;
  CHECK_THROWS_AS(fly_truth(thesis_chief, thesis_roe, 350.0, 1000.0, s, {}), std::invalid_argument);
  truth_settings bad_samples;
  bad_samples.sample_times_s = {500.0, 100.0};
  CHECK_THROWS_AS(fly_truth(thesis_chief, thesis_roe, 350.0, 1000.0, {}, bad_samples), std::invalid_argument);
  CHECK_THROWS_AS(fly_truth(thesis_chief, thesis_roe, -1.0, 1000.0, {}, {}), std::invalid_argument);
  // An impossible deputy is a domain error of the inputs (deputy_from_roe).
  const keplerian_elements equatorial{7121e3, 0.001, 0.0, 0.0, 0.0, 0.0};
  CHECK_THROWS_AS(fly_truth(equatorial, thesis_roe, 350.0, 1000.0, {}, {}), std::domain_error);
}

TEST_CASE("thrust switches exactly at the scheduled times; samples at the requested times", "[numeric][truth]") {
  const keplerian_elements chief{7121e3, 0.0, 80.0 * deg, 0.0, 0.0, 0.0};
  thrust_schedule s;
  s.on_at_start = true;
  s.switch_times_s = {100.0, 250.0, 400.0};  // on [0,100), off, on [250, 400), off
  s.thrust_N = 0.05;
  s.exhaust_velocity_mps = 7000.0;
  s.direction_rtn = [](double t) { return vec3(std::cos(1e-3 * t), 0.0, std::sin(1e-3 * t)); };
  truth_settings settings;
  settings.sample_times_s = {0.0, 50.0, 100.0, 175.0, 250.0, 325.0, 400.0, 400.0, 600.0};
  const truth_result r = fly_truth(chief, vec6::Zero(), 100.0, 600.0, s, settings);
  REQUIRE(r.ok);
  REQUIRE(r.samples.size() == settings.sample_times_s.size());
  const double mdot = 0.05 / 7000.0;
  // Mass is piecewise linear in t with kinks exactly at the switches: integrator error only.
  const double expected[] = {100,
                             100 - 50 * mdot,
                             100 - 100 * mdot,
                             100 - 100 * mdot,
                             100 - 100 * mdot,
                             100 - 175 * mdot,
                             100 - 250 * mdot,
                             100 - 250 * mdot,
                             100 - 250 * mdot};
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    CHECK(r.samples[k].t_s == settings.sample_times_s[k]);
    CHECK(r.samples[k].mass_kg == Approx(expected[k]).epsilon(1e-13));
  }
}

TEST_CASE("two-body truth vs the linear Keplerian model: the miss is second order", "[numeric][truth]") {
  // Circular chief, no thrust. In two-body dynamics a, e, i, Omega, omega of both spacecraft
  // are constant, so the exact ROE differ from Phi(tf) X0 = X0 + A X0 tf only in dlambda:
  //   X_l(tf) - X_l(0) = a n tf [(1 + da)^(-3/2) - 1]  vs the linear  -1.5 n tf X_a,
  // a miss a n tf (15/8) da^2 + O(da^3): halving X0 divides it by 4 (plus 3rd order, da ~ 1e-4).
  const double theta0 = 0.3;
  const keplerian_elements chief{7121e3, 0.0, 80.0 * deg, 0.0, 0.0, theta0};
  const keplerian_model model(chief_orbit::from_semi_major_axis(7121e3, theta0));
  const vec6 x0 = (vec6() << 500, -2000, 400, -300, 200, 300).finished();
  const double tf = 2.0 * period;
  double miss[2];
  for (int k = 0; k < 2; ++k) {
    const vec6 x = x0 / (k == 0 ? 1.0 : 2.0);
    const truth_result r = fly_truth(chief, x, 350.0, tf, {}, {});
    REQUIRE(r.ok);
    const vec6 diff = r.final_roe_m - model.transition(tf, 0.0) * x;
    miss[k] = diff.norm();
    const double da = x(roe_a) / 7121e3;
    const double exact_l = 7121e3 * n_thesis * tf * (std::pow(1.0 + da, -1.5) - 1.0 + 1.5 * da);
    // The integration error (~1e-6 m after 2 revolutions) is all that separates them.
    CHECK(diff(roe_l) == Approx(exact_l).margin(1e-4));
    for (int j : {roe_a, roe_ex, roe_ey, roe_ix, roe_iy}) CHECK(std::abs(diff(j)) < 1e-4);
  }
  UNSCOPED_INFO("miss " << miss[0] << " m, half ROE " << miss[1] << " m");
  CHECK(miss[0] > 0.5);                                   // 0.827 m at X_a = 500 m, 0.207 m at 250 m (ratio 3.9999)
  CHECK(miss[0] / miss[1] == Approx(4.0).epsilon(1e-3));  // third order: da ~ 7e-5
}

TEST_CASE("J2 coast: mean elements stay constant while the osculating ones oscillate", "[numeric][truth]") {
  // The chief's mean a read back along a J2 coast is constant except for the residual of a
  // FIRST-order theory, O(gamma2^2 a): it must shrink as a^-3 when a doubles (gamma2 ~ a^-2).
  // A sign or factor error in the map or in the J2 acceleration would leave a first-order,
  // km-size residual instead. Measured: 29.08 m at 7121 km, 3.64 m at 14242 km (ratio 7.99).
  double span_at[2];
  for (int k = 0; k < 2; ++k) {
    const double a = 7121e3 * (k + 1);
    const keplerian_elements chief{a, 0.001, 80.0 * deg, 0.0, 0.0, 0.0};
    const double p = 2.0 * pi * std::sqrt(std::pow(a, 3) / constants::mu_earth);
    truth_settings settings;
    settings.model = truth_model::j2;
    for (int j = 0; j <= 40; ++j) settings.sample_times_s.push_back(j * 0.05 * p);
    const truth_result r = fly_truth(chief, thesis_roe, 350.0, 2.0 * p, {}, settings);
    REQUIRE(r.ok);
    // At t = 0 the mean ROE are the configured ones: mean -> osc -> mean is exact (1e-9 m measured).
    CHECK((r.samples[0].mean_roe_m - thesis_roe).cwiseAbs().maxCoeff() < 1e-6);
    double osc_span = 0, mean_span = 0;
    for (const truth_sample& s : r.samples) {
      const keplerian_elements osc = to_elements(s.chief);
      osc_span = std::max(osc_span, std::abs(osc.semi_major_axis_m - a));
      mean_span = std::max(mean_span, std::abs(osculating_to_mean(osc).semi_major_axis_m - a));
      // Mean da and dix have no secular J2 drift (model.md sec. 10), and the second-order
      // residual nearly cancels between two spacecraft 10 km apart: well below a metre.
      CHECK(std::abs(s.mean_roe_m(roe_a) - thesis_roe(roe_a)) < 1.0);
      CHECK(std::abs(s.mean_roe_m(roe_ix) - thesis_roe(roe_ix)) < 1.0);
    }
    const double g2 = 0.5 * constants::j2 * std::pow(constants::earth_radius_m / a, 2);
    UNSCOPED_INFO("a = " << a << " m: osculating a span " << osc_span << " m, mean a span " << mean_span << " m");
    CHECK(osc_span > 0.5 * 3.0 * g2 * a);   // km-level short-period oscillation (up to 3 gamma2 a sin^2 i)
    CHECK(mean_span < 30.0 * g2 * g2 * a);  // measured 21.7 gamma2^2 a at both a
    span_at[k] = mean_span;
  }
  CHECK(span_at[0] / span_at[1] == Approx(8.0).epsilon(0.03));  // third order and sampling: < 1%
}
