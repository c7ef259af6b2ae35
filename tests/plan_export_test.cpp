// What the flight-dynamics exports read from a plan (solve/plan_export.hpp): the burns'
// integrals against their sums and an independent quadrature of the sampled trajectory,
// the deputy's state at the epoch against the truth flight's start, the J2 chief's
// secular rates against the planner's, and the plan's ephemeris against the truth flight.
// The KVN messages themselves are read back by tests/python/test_ccsds.py.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/constants.hpp"
#include "solve/plan_export.hpp"
#include "solve/truth_check.hpp"
#include "test_problems.hpp"

using namespace roeopt;

TEST_CASE("plan export: the burns' integrals sum to the result and match the sampled trajectory", "[numeric][export]") {
  const transfer_problem p = test::thesis_rendezvous(2e-4, true);
  const solver_options options;
  const solve_result r = solve(p, options);
  REQUIRE(r.status == solve_status::converged);
  const auto intervals = burn_intervals_s(r, p.duration_s);
  const auto burns = burn_records(p, options, r, intervals);
  REQUIRE(burns.size() == static_cast<std::size_t>(r.burn_arcs));
  double duration = 0, spent = 0, dv = 0;
  for (const auto& b : burns) {
    duration += b.duration_s;
    spent += b.mass_before_kg - b.mass_after_kg;
    dv += b.dv_mps;
    CHECK(b.dv_rtn_mps.norm() <= b.dv_mps * (1 + 1e-14));
  }
  // The sums telescope (masses of one propagation): rounding only. delta_v_mps = c ln(m0 /
  // mf) itself carries eps / (propellant / m0) = 1e-16 / 5.6e-5 = 2e-12 relative.
  CHECK(duration == Approx(r.burn_time_s).epsilon(1e-12));
  CHECK(spent == Approx(r.propellant_kg).epsilon(1e-12));
  CHECK(dv == Approx(r.delta_v_mps).epsilon(1e-10));
  // The Gauss quadrature at twice the panels: the same vectors to rounding.
  const auto finer = burn_records(p, options, r, intervals, 128);
  for (std::size_t k = 0; k < burns.size(); ++k)
    CHECK((finer[k].dv_rtn_mps - burns[k].dv_rtn_mps).norm() <= 1e-13 * burns[k].dv_mps);
  // An independent quadrature: the trapezoid rule over 200001 trajectory samples of the
  // thrust direction (alpha, beta) and mass. Its error is h^2/12 |f''| T ~ (0.06 s)^2 /
  // 12 * (n^2 ~ 1e-6) * 0.2 m/s, far below the 1e-7 relative checked; the samples'
  // switch instants put the burn edges on the grid.
  const trajectory_samples tr = sample_trajectory(p, options, r, 200001);
  for (const auto& b : burns) {
    vec3 sum = vec3::Zero();
    for (std::size_t i = 0; i + 1 < tr.t_s.size(); ++i) {
      const double t0 = tr.t_s[i], t1 = tr.t_s[i + 1];
      if (t1 <= t0 || t0 < b.start_s - 1e-9 || t1 > b.end_s + 1e-9) continue;
      const auto f = [&](std::size_t j) -> vec3 {
        const double a = tr.alpha_rad[j], be = tr.beta_rad[j];
        return vec3(std::sin(a) * std::cos(be), std::cos(a) * std::cos(be), std::sin(be)) * p.thrust_N / tr.mass_kg[j];
      };
      sum += 0.5 * (t1 - t0) * (f(i) + f(i + 1));
    }
    INFO("burn [" << b.start_s << ", " << b.end_s << "]: " << b.dv_rtn_mps.transpose() << " vs " << sum.transpose());
    CHECK((sum - b.dv_rtn_mps).norm() <= 1e-7 * b.dv_mps);
  }
}

TEST_CASE("plan export: the deputy's state at the epoch is the truth flight's start", "[numeric][export]") {
  transfer_problem p = test::thesis_rendezvous(2e-4, true);
  p.chief.inclination_rad = 80 * constants::pi / 180;
  p.chief.raan_rad = 0.3;
  const solve_result r = solve(p, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  for (truth_model model : {truth_model::two_body, truth_model::j2}) {
    const truth_report flight = fly_plan(p, r, model, std::vector<double>{0.0});
    REQUIRE(flight.flown);
    REQUIRE(flight.samples.size() == 1);
    const cartesian_state s = deputy_cartesian_state(chief_elements(p.chief), p.roe_initial_m, model);
    CHECK((s.position_m - flight.samples[0].deputy.position_m).norm() < 1e-6);
    CHECK((s.velocity_mps - flight.samples[0].deputy.velocity_mps).norm() < 1e-9);
  }
}

TEST_CASE("plan export: the J2 chief's secular argument of latitude is the planner's", "[unit][export]") {
  transfer_problem p = test::thesis_rendezvous(2e-4, true);
  p.model = planner_model_kind::j2;
  p.chief.inclination_rad = 98 * constants::pi / 180;
  const auto planner = p.planner();
  const double t = 5000;
  const keplerian_elements e0 = chief_mean_elements_at(p, 0), e1 = chief_mean_elements_at(p, t);
  const double theta_rate =
      ((e1.arg_perigee_rad + e1.mean_anomaly_rad) - (e0.arg_perigee_rad + e0.mean_anomaly_rad)) / t;
  CHECK(theta_rate == Approx(planner->arg_latitude_rate()).epsilon(1e-13));
  // Omega regresses for i < 90 deg and advances for i > 90 deg (98 deg: sun-synchronous-like).
  CHECK(e1.raan_rad > e0.raan_rad);
}

TEST_CASE("plan export: the plan's ephemeris follows the two-body truth flight", "[numeric][export]") {
  transfer_problem p = test::thesis_rendezvous(2e-4, true);
  p.chief.inclination_rad = 80 * constants::pi / 180;  // (an equatorial chief has no diy to fly)
  const solver_options options;
  const solve_result r = solve(p, options);
  REQUIRE(r.status == solve_status::converged);
  const auto plan = plan_ephemeris(p, options, r, 300);
  const auto truth = truth_ephemeris(p, r, truth_model::two_body, 300);
  REQUIRE(plan.size() == truth.size());
  REQUIRE(plan.size() == static_cast<std::size_t>(std::floor(p.duration_s / 300)) + 2);
  CHECK(plan.back().t_s == p.duration_s);
  double worst = 0;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    CHECK(plan[i].t_s == truth[i].t_s);
    worst = std::max(worst, (plan[i].deputy.position_m - truth[i].deputy.position_m).norm());
  }
  // The linear ROE model against nonlinear two-body: the thesis case's truth miss is
  // metres (README, "Real dynamics"); 100 m bounds it along the way.
  INFO("largest plan - truth position difference " << worst << " m");
  CHECK(worst < 100.0);
  CHECK((plan.front().deputy.position_m - truth.front().deputy.position_m).norm() < 1e-6);
}
