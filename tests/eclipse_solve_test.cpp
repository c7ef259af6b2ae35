// Solves with the Earth's shadow (README, "Eclipses"): the shooting map's Jacobian with
// fixed edges against finite differences, the semi-analytic map against the Odeint
// cross-check, case B's burns outside the umbra with the delta-v between the masked dual
// bounds, a transfer the shadow makes infeasible, and the config's rules.
#include <catch2/catch.hpp>

#include <string>
#include <utility>

#include "io/case_config.hpp"
#include "io/sweep_config.hpp"
#include "ocp/shooting.hpp"
#include "solve/convex_dual.hpp"
#include "solve/solver.hpp"
#include "solve/truth_check.hpp"
#include "solve/verification.hpp"
#include "eclipse_cases.hpp"

using namespace roeopt;

namespace {

using test::case_b_eclipse_text;

case_config case_b(double raan_deg, double accel, const std::string& eclipse = "conical") {
  return test::case_b_eclipse(raan_deg, accel, eclipse);
}

// Overlap [s] of two sorted interval lists.
double overlap_s(const std::vector<std::array<double, 2>>& a, const std::vector<std::array<double, 2>>& b) {
  double sum = 0;
  for (const auto& x : a)
    for (const auto& y : b) sum += std::max(0.0, std::min(x[1], y[1]) - std::max(x[0], y[0]));
  return sum;
}

}  // namespace

TEST_CASE("eclipse: Jacobian with fixed shadow edges matches finite differences", "[numeric][eclipse]") {
  // RAAN 120 and 150 put burns across penumbrae, which the map integrates as one panel of
  // product weights each (tests/penumbra_quadrature_test.cpp).
  for (const auto& [model, raan] :
       {std::pair<std::string, double>{"conical", 0.0}, {"conical", 120.0}, {"conical", 150.0}, {"cylindrical", 0.0}}) {
    const case_config c = case_b(raan, 1e-4, model);
    REQUIRE(c.problem.thrust_restricted());
    const auto r = solve(c.problem, solver_options{});
    REQUIRE(r.status == solve_status::converged);
    const shooting_problem sh(c.problem, integration_settings{});
    vecx u = sh.unknowns_from_costates({r.lambda0, r.lambda_m0});
    for (int i = 0; i < u.size(); ++i) u(i) *= 1.0 + 1e-3 * ((i % 3) - 1 + 0.37 * i);
    const auto ev = sh.evaluate(u, true);
    REQUIRE(ev.ok);
    const matx fd = sh.finite_difference_jacobian(u, 1e-6);
    // As for the plain map (shooting_test.cpp): 1e-5 of the column norm, while a Leibniz
    // term at a fixed edge (or a missing nu in a root's jump) is an O(1) error, and a
    // product weight used for the values but not for the sensitivities O(1e-3) at least.
    for (int col = 0; col < fd.cols(); ++col) {
      INFO(model << " raan " << raan << " column " << col);
      CHECK((ev.jacobian.col(col) - fd.col(col)).norm() <= 1e-5 * fd.col(col).norm());
    }
  }
}

TEST_CASE("eclipse: the semi-analytic map agrees with the Odeint cross-check", "[crosscheck][eclipse]") {
  const case_config c = case_b(30, 2e-4);
  const auto r = solve(c.problem, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  const shooting_problem sh(c.problem, integration_settings{});
  vecx u = sh.unknowns_from_costates({r.lambda0, r.lambda_m0});
  for (int i = 0; i < u.size(); ++i) u(i) *= 1.0 + 2e-4 * (i + 1);
  const auto a = sh.evaluate(u, true), b = sh.evaluate_integrated(u, true);
  REQUIRE(a.ok);
  REQUIRE(b.ok);
  REQUIRE(a.switch_times_s.size() == b.switch_times_s.size());
  for (std::size_t i = 0; i < a.switch_times_s.size(); ++i)
    CHECK(std::abs(a.switch_times_s[i] - b.switch_times_s[i]) < 1e-5);
  // Odeint at 1e-11 on the scaled state: 1e-6 m at 10 km (the plain cross-check's margin).
  CHECK((a.residual - b.residual).head(4).cwiseAbs().maxCoeff() < 1e-5);
  CHECK(std::abs(a.residual(4) - b.residual(4)) < 1e-9);
  CHECK((a.jacobian - b.jacobian).norm() <= 1e-5 * a.jacobian.norm());
  CHECK(a.burn_time_s == Approx(b.burn_time_s).epsilon(1e-9));
}

TEST_CASE("eclipse: case B's burns avoid the umbra, delta-v between the masked dual bounds", "[regression][eclipse]") {
  for (const double accel : {1e-4, 2e-4}) {
    for (const double raan : {0.0, 60.0, 120.0, 150.0}) {
      const case_config c = case_b(raan, accel);
      INFO("accel " << accel << " raan " << raan << " shadow fraction " << c.eclipse.shadow_fraction);
      const auto r = solve(c.problem, solver_options{});
      REQUIRE(r.status == solve_status::converged);
      const auto burns = burn_intervals_s(r, c.problem.duration_s, c.problem.availability.get());
      CHECK(overlap_s(burns, c.eclipse.umbra_s) == 0.0);
      // The lower bound: the masked dual with T / m_f (a relaxation, the certificate's).
      CHECK(r.dual_bound_mps <= r.delta_v_mps);
      // The upper end: the constant-mass problem at T / m0 is a restriction (m(t) <= m0),
      // so its optimum, max D(nu; T/m0), is >= delta-v. The companion's maximiser (at
      // the smoothing width 1e-4), evaluated by the certificate, is a lower bound on that
      // maximum: below it by the smoothing's residual and by the penumbra's bound (from
      // nu's moments on each span, model.md sec. 6, eq. S1; nu's largest value over each
      // cut next to a root of s = 1), measured up to 7.0e-6 of it (RAAN 0, 2e-4 m/s^2;
      // 1.9e-4 with the cuts' bound everywhere); hence 3e-5. A delta-v further off fails.
      const convex_companion companion(c.problem, 360);
      const double umax0 = c.problem.thrust_N / c.problem.mass_kg;
      const auto dual = companion.maximize(umax0, 0.1, 1e-4);
      REQUIRE(dual.ok);
      const double constant_mass = companion.exact_value(dual.nu, umax0).value_mps;
      CHECK(r.delta_v_mps <= constant_mass * (1 + 3e-5));
      {
        // A restriction cannot be cheaper than the unrestricted transfer (it may cost
        // nothing where the optimal burns already avoid the shadow: 2e-4 m/s^2, RAAN 60).
        transfer_problem full = c.problem;
        full.availability.reset();
        const auto free = solve(full, solver_options{});
        REQUIRE(free.status == solve_status::converged);
        INFO("free " << free.delta_v_mps << " path " << to_string(free.path) << " gap " << free.optimality_gap
                     << " bound " << free.dual_bound_mps << " thrust " << full.thrust_N);
        CHECK(r.delta_v_mps >= free.delta_v_mps * (1 - 1e-9));
      }
    }
  }
}

TEST_CASE("eclipse: a transfer the shadow makes infeasible is reported infeasible", "[regression][eclipse]") {
  // Without the shadow case B's minimum thrust is 0.01746 N; with RAAN 0's 35 % of shadow
  // it is 0.0265 N. At 0.022 N (6.29e-5 m/s^2) only the unrestricted transfer is feasible.
  const double accel = 0.022 / 350;
  const case_config c = case_b(0, accel);
  const auto r = solve(c.problem, solver_options{});
  CHECK(r.status == solve_status::infeasible);
  CHECK(r.min_thrust_N > 0.022);
  CHECK(r.min_thrust_N == Approx(0.0265).epsilon(0.01));
  transfer_problem full = c.problem;
  full.availability.reset();
  const auto free = solve(full, solver_options{});
  CHECK(free.status == solve_status::converged);
  CHECK(free.min_thrust_N < 0.022);
}

TEST_CASE("eclipse config: model names, the epoch it needs", "[unit][eclipse]") {
  const case_config off = config_document::parse(case_b_eclipse_text(0, 1e-4, "none"), "x.yaml").resolve();
  CHECK_FALSE(off.problem.availability);
  CHECK(off.eclipse.model == eclipse_model::none);
  try {
    config_document::parse(case_b_eclipse_text(0, 1e-4, "conical", false), "x.yaml").resolve();
    FAIL("an eclipse without an epoch was accepted");
  } catch (const config_error& e) {
    CHECK(e.key() == "eclipse.model");
    CHECK(e.line() == 17);
    CHECK(std::string(e.what()).find("epoch") != std::string::npos);
  }
  try {
    config_document::parse(case_b_eclipse_text(0, 1e-4, "umbral"), "x.yaml").resolve();
    FAIL("an unknown eclipse model was accepted");
  } catch (const config_error& e) {
    CHECK(e.key() == "eclipse.model");
    CHECK(std::string(e.what()).find("none, cylindrical or conical") != std::string::npos);
  }
  // The resolved YAML keeps the model, and reads back to the same shadow.
  const case_config on = case_b(45, 1e-4);
  CHECK(on.resolved_yaml.find("eclipse:\n  model: conical") != std::string::npos);
  const case_config again = config_document::parse(on.resolved_yaml, "resolved.yaml").resolve();
  CHECK(again.eclipse.intervals_s == on.eclipse.intervals_s);
}

TEST_CASE("eclipse: the truth flight in the deputy's own shadow, then refined", "[regression][eclipse]") {
  // The plan takes the shadow along the chief's orbit; the deputy, 5-10 km from it here
  // (case B's along-track offset), crosses each edge ~1 s apart (separation / speed), so
  // its own shadow takes ~1-2 s of planned full thrust and moves the landing by metres
  // (measured 4.6 m at RAAN 0, 5.3 m at RAAN 120, against the same plan flown with the
  // chief's nu(t); the linear model's own miss is 3.6 m). Target shifting (--refine)
  // absorbs it: the refined plan lands within the truth tolerance in its own shadow.
  for (const double raan : {0.0, 120.0}) {
    const case_config c = case_b(raan, 1e-4);
    const auto plan = solve(c.problem, solver_options{});
    REQUIRE(plan.status == solve_status::converged);
    const truth_report planned = fly_plan(c.problem, plan, truth_model::two_body);
    const truth_report own =
        fly_plan(c.problem, plan, truth_model::two_body, 0, c.truth.shadow, c.truth.epoch_julian_date);
    REQUIRE(planned.flown);
    REQUIRE(own.flown);
    INFO("raan " << raan << " own-shadow seconds " << own.thrust_in_own_shadow_s);
    // ~1.3 s an edge at 10 km and 7.5 km/s: a few seconds of the ~4700 s of burns.
    CHECK(std::abs(own.thrust_in_own_shadow_s) < 10.0);
    CHECK((own.terminal_error_vector_m - planned.terminal_error_vector_m).head(4).cwiseAbs().maxCoeff() < 10.0);
    CHECK(std::isnan(planned.thrust_in_own_shadow_s));
    // Flown with the plan's nu, the mass is the plan's (the same nu, the same burns).
    CHECK(planned.final_mass_kg == Approx(plan.final_mass_kg).epsilon(1e-9));
    truth_options refine = c.truth;
    refine.enabled = true;
    refine.refine = true;
    const auto refined = solve_with_truth(c.problem, solver_options{}, std::nullopt, refine);
    REQUIRE(refined.truth);
    CHECK(refined.truth->ok());
    CHECK(refined.truth->terminal_error_m <= refine.tolerance_m);
  }
}

TEST_CASE("eclipse sweep axes: chief.raan_deg and epoch_offset_days", "[unit][eclipse]") {
  const std::string base = std::string(ROEOPT_SOURCE_DIR) + "/configs/eclipse-case-b-98deg.yaml";
  const std::string text = "base: " + base +
                           "\naxes:\n  - name: epoch_offset_days\n    values: [0, 91.25]\n"
                           "  - name: chief.raan_deg\n    values: [0, 90]\n";
  const sweep_definition sweep = parse_sweep(text, "eclipse-sweep.yaml");
  const sweep_expander expander(sweep);
  const case_config p0 = expander.point_config(0), p1 = expander.point_config(1), p2 = expander.point_config(2);
  REQUIRE(p0.epoch);
  REQUIRE(p2.epoch);
  CHECK(p2.epoch->seconds_since(*p0.epoch) == Approx(91.25 * 86400).epsilon(1e-12));
  // RAAN 90 at the equinox: the Sun near the orbit's pole, no shadow; RAAN 0: 35 %.
  CHECK(p0.eclipse.shadow_fraction == Approx(0.354).margin(0.001));
  CHECK(p1.eclipse.shadow_fraction == 0.0);
  // A quarter of a year later (the June solstice) the Sun has moved 90 deg along the
  // ecliptic: RAAN 0's orbit plane now faces it (no shadow) where RAAN 90's does not.
  CHECK(p2.eclipse.shadow_fraction < 0.05);
  CHECK(expander.point_config(3).eclipse.shadow_fraction > 0.2);
  // Without an epoch in the base the shortcut is refused, naming the key.
  const std::string plain = std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-12.7.yaml";
  const sweep_definition bad =
      parse_sweep("base: " + plain + "\naxes:\n  - name: epoch_offset_days\n    values: [0, 1]\n", "bad.yaml");
  CHECK_THROWS_AS(sweep_expander(bad).point_config(0), config_error);
}

TEST_CASE("eclipse.shadow_of: chief (default) or deputy, refused otherwise", "[unit][eclipse]") {
  const case_config by_default = case_b(0, 1e-4);
  CHECK(by_default.eclipse.shadow_of == shadow_body::chief);
  CHECK(by_default.truth.plan_shadow_of == shadow_body::chief);
  const case_config deputy =
      config_document::parse(case_b_eclipse_text(0, 1e-4) + "  shadow_of: deputy\n", "x.yaml").resolve();
  CHECK(deputy.truth.plan_shadow_of == shadow_body::deputy);
  CHECK(deputy.resolved_yaml.find("eclipse:\n  model: conical\n  shadow_of: deputy") != std::string::npos);
  const case_config again = config_document::parse(deputy.resolved_yaml, "resolved.yaml").resolve();
  CHECK(again.eclipse.shadow_of == shadow_body::deputy);
  try {
    config_document::parse(case_b_eclipse_text(0, 1e-4) + "  shadow_of: moon\n", "x.yaml").resolve();
    FAIL("an unknown shadow_of was accepted");
  } catch (const config_error& e) {
    CHECK(e.key() == "eclipse.shadow_of");
    CHECK(e.line() == 19);  // "  shadow_of: moon", after the text's 18 lines
    CHECK(std::string(e.what()).find("chief or deputy") != std::string::npos);
  }
}

TEST_CASE("eclipse.shadow_of deputy: the truth flight in its own shadow lands as planned", "[regression][eclipse]") {
  // Measured on the exact eccentric planner (model eccentric: its own two-body miss is
  // 0.08-0.2 m here, where the near-circular planner misses case B's e = 0.001 chief by
  // metres), so that what is left is the shadow's part. With the chief's shadow the
  // deputy's own moves the landing by 4.6 m (RAAN 0) and 5.3 m (RAAN 120): its edges lie
  // 0.7-1.6 s from the chief's. Planned along its own path, the plan's edges are the
  // flight's, and it lands within 1 m (measured 0.13 and 0.08 m) before any refinement.
  for (const double raan : {0.0, 120.0}) {
    INFO("raan " << raan);
    const std::string base = case_b_eclipse_text(raan, 1e-4) + "model: eccentric\ntruth:\n  model: two-body\n";
    const case_config chief = config_document::parse(base, "x.yaml").resolve();
    const case_config deputy =
        config_document::parse(
            case_b_eclipse_text(raan, 1e-4) + "  shadow_of: deputy\nmodel: eccentric\ntruth:\n  model: two-body\n",
            "x.yaml")
            .resolve();
    const solve_result by_chief = solve_with_truth(chief.problem, chief.solver, std::nullopt, chief.truth);
    const solve_result by_deputy = solve_with_truth(deputy.problem, deputy.solver, std::nullopt, deputy.truth);
    REQUIRE(by_chief.status == solve_status::converged);
    REQUIRE(by_deputy.status == solve_status::converged);
    REQUIRE(by_chief.truth);
    REQUIRE(by_deputy.truth);
    CHECK_FALSE(by_chief.planned_shadow);
    REQUIRE(by_deputy.planned_shadow);
    CHECK(by_deputy.planned_shadow->shadow_of == shadow_body::deputy);
    // 1-3 re-plans, as the edges' change shrinks by orders of magnitude a round.
    CHECK(by_deputy.planned_shadow->shadow_rounds >= 1);
    CHECK(by_deputy.planned_shadow->shadow_rounds <= 3);
    // The chief's shadow: metres off, the own shadow's seconds of thrust; the deputy's: within
    // 1 m, and its own shadow takes no planned thrust (0.01 s: the edges' 1-ms stop on
    // a 0.035 N thrust, and the root tolerance of the truth's own shadow).
    CHECK(by_chief.truth->terminal_error_m > 4.0);
    CHECK(std::abs(by_chief.truth->thrust_in_own_shadow_s) > 0.5);
    CHECK(by_deputy.truth->terminal_error_m < 1.0);
    CHECK(std::abs(by_deputy.truth->thrust_in_own_shadow_s) < 0.01);
    // The plan's edges are its deputy path's: ~1 s from the chief's.
    const auto& a = chief.eclipse.intervals_s;
    const auto& b = by_deputy.planned_shadow->intervals_s;
    REQUIRE(a.size() == b.size());
    double largest = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      largest = std::max({largest, std::abs(a[i][0] - b[i][0]), std::abs(a[i][1] - b[i][1])});
    CHECK(largest > 0.5);
    CHECK(largest < 3.0);
    // Every re-propagation of the plan takes its own nu: the samples' mass ends at the plan's.
    const auto end = sample_plan(deputy.problem, deputy.solver, by_deputy, {deputy.problem.duration_s});
    REQUIRE(end.size() == 1);
    CHECK(end[0].mass_kg == Approx(by_deputy.final_mass_kg).epsilon(1e-12));
  }
}

TEST_CASE("eclipse: past the shadow's onset, order 1 starts Newton closer than the cubic (fewer iterations)",
          "[eclipse]") {
  // sweeps/eclipse-raan.yaml's line at 1e-4 m/s^2 towards RAAN 0: the shadow starts
  // clipping a burn at 60 deg. At 35 deg the sweep's warm start extrapolates from 40,
  // 45, 50 and 55 deg; the cubic through them carries the kink's slope change, and the
  // order the sweep runner's backtest takes there (order 1: 2 g40 - g45) starts Newton
  // closer. Counted in Newton iterations from each start alone (no fallbacks).
  std::vector<costate_guess> line;  // the solutions at 40, 45, 50, 55 deg
  for (const double raan : {40.0, 45.0, 50.0, 55.0}) {
    const case_config c = case_b(raan, 1e-4);
    const solve_result r = solve(c.problem, c.solver);
    REQUIRE(r.status == solve_status::converged);
    line.push_back(r.as_guess());
  }
  const auto start = [&](const std::vector<double>& weights) {
    costate_guess g;
    g.lambda_m0 = 0;
    for (std::size_t j = 0; j < weights.size(); ++j) {
      g.lambda0 += weights[j] * line[j].lambda0;
      g.lambda_m0 += weights[j] * line[j].lambda_m0;
    }
    return g;
  };
  const case_config at35 = case_b(35.0, 1e-4);
  const solve_result cubic = solve(at35.problem, at35.solver, start({4, -6, 4, -1}));
  const solve_result linear = solve(at35.problem, at35.solver, start({2, -1}));
  REQUIRE(cubic.status == solve_status::converged);
  REQUIRE(linear.status == solve_status::converged);
  INFO("iterations from the cubic " << cubic.iterations << ", from order 1 " << linear.iterations);
  REQUIRE(linear.path == solve_path::warm);
  CHECK(linear.iterations < cubic.iterations);
  // The same transfer either way, to the solver's convergence.
  CHECK(linear.delta_v_mps == Approx(cubic.delta_v_mps).epsilon(1e-9));
}
