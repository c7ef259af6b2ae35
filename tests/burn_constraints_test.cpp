// The optimum under operations constraints (solve/burn_constraints.hpp): the limits hold,
// the constrained delta-v is not below the unconstrained one, the multipliers have their
// sign and price the constraint, a free switch is stationary (the cost moves to second
// order while the target moves to first order), a near-free-drift case with sub-second
// burns gives a flyable plan, the duty cycle (sliding windows, a window held at its budget
// with its multiplier), and the config's bad input.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/constants.hpp"
#include "io/case_config.hpp"
#include "io/sweep_config.hpp"
#include "solve/burn_constraints.hpp"
#include "solve/solve_steps.hpp"
#include "sweep/point_row.hpp"

using namespace roeopt;

namespace {

case_config load(const std::string& name, const std::vector<std::string>& overrides) {
  return load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/" + name, overrides);
}

// Every burn >= min_burn_s and <= max_burn_s, every coast between burns >= min_coast_s
// (to the 1e-6 s the switch times are solved to).
void check_limits(const solve_result& r, const operations_options& o, double tf) {
  const auto burns = burn_intervals_s(r, tf);
  REQUIRE(!burns.empty());
  for (std::size_t k = 0; k < burns.size(); ++k) {
    INFO("burn " << k << ": [" << burns[k][0] << ", " << burns[k][1] << "]");
    CHECK(burns[k][1] - burns[k][0] >= o.min_burn_s - 1e-6);
    CHECK(burns[k][1] - burns[k][0] <= o.max_burn_s + 1e-6);
    if (k + 1 < burns.size()) CHECK(burns[k + 1][0] - burns[k][1] >= o.min_coast_s - 1e-6);
  }
}

// The largest burn time of a window of `window` sliding over [0, tf] by `step`: the brute
// force max_window_on_time_s is checked against.
double sliding_max(const std::vector<std::array<double, 2>>& burns, double window, double tf, double step) {
  double best = 0;
  for (double tau = 0; tau <= tf - window + 1e-9; tau += step) {
    double on = 0;
    for (const auto& b : burns) on += std::max(0.0, std::min(b[1], tau + window) - std::max(b[0], tau));
    best = std::max(best, on);
  }
  return best;
}

// An answer's costates flown with other switch times (the costates fixed), against its
// own switches: the change of the final mass and of nu^T (X(tf) - Xf), nu = lambda(tf) =
// Phi(0, tf)^T lambda0 (dlambda/dt = -A^T lambda, model.md sec. 4), whose sum, the Mayer
// cost m(tf) + nu^T (X(tf) - Xf), has the first variation T S(t_i) dt_i at a switch: zero
// at a free one. The perturbation tests below check that a free move changes it only to
// second order while moving the target to first order.
class switch_probe {
 public:
  struct change {
    double mass_kg, target_term_kg, target_moved_m;
    double mayer_kg() const { return mass_kg + target_term_kg; }
  };
  switch_probe(const case_config& c, const solve_result& r)
      : m_shooting(c.problem, solve_steps::integration_from(c.solver)),
        m_u(m_shooting.unknowns_from_costates({r.lambda0, r.lambda_m0})),
        m_on_at_start(r.thrust_on_at_start),
        m_nu(m_shooting.model().transition(0.0, c.problem.duration_s).transpose() * r.lambda0),
        m_dim(c.problem.dimension),
        m_base(flown(r.switch_times_s)) {}
  change at(const std::vector<double>& times) const {
    const shooting_evaluation ev = flown(times);
    const vec6 dx = ev.roe_final_m - m_base.roe_final_m;
    return {ev.mass_final_kg - m_base.mass_final_kg, m_nu.head(m_dim).dot(dx.head(m_dim)), dx.head(m_dim).norm()};
  }

 private:
  shooting_evaluation flown(const std::vector<double>& times) const {
    const auto e = m_shooting.evaluate_structured(m_u, m_on_at_start, times, false);
    REQUIRE(e.terminal.ok);
    return e.terminal;
  }
  shooting_problem m_shooting;
  vecx m_u;
  bool m_on_at_start;
  vec6 m_nu;
  int m_dim;
  shooting_evaluation m_base;
};

}  // namespace

TEST_CASE("operations: case B under min_burn_s and min_coast_s: limits, penalty, multipliers",
          "[numeric][operations]") {
  for (const char* limit : {"operations.min_burn_s=300", "operations.min_coast_s=3300"}) {
    INFO(limit);
    const case_config c = load("case-b-planar-25.4.yaml", {limit});
    const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    INFO(r.message);
    REQUIRE(r.status == solve_status::converged);
    REQUIRE(r.operations);
    const operations_report& o = *r.operations;
    check_limits(r, c.operations, c.problem.duration_s);
    // The unconstrained optimum is the lower bound: the penalty is positive here (both
    // limits bind, README "Flyable plans"); the gap includes it.
    CHECK(o.penalty_mps > 0);
    CHECK(r.delta_v_mps >= o.delta_v_unconstrained_mps);
    CHECK(r.optimality_gap >= o.penalty_mps / r.delta_v_mps - 1e-9);
    CHECK(r.delta_v_mps >= r.dual_bound_mps);
    REQUIRE(!o.active.empty());
    for (const auto& a : o.active) {
      CHECK(a.sign_ok);
      CHECK(a.multiplier_kg_per_s > 0);
      CHECK(a.end_s - a.start_s == Approx(a.limit_s).margin(1e-6));
    }
    CHECK(o.max_free_switching <= 1e-9);
    CHECK(r.checks.all_ok());
  }
}

TEST_CASE("operations: the multiplier prices the limit", "[numeric][operations]") {
  // d(propellant)/d(min_burn_s) = mu: the penalties at two nearby limits differ by the
  // mean multiplier times the step (a central difference, error O(step^2)).
  const auto at = [](double limit) {
    const case_config c = load("case-b-planar-25.4.yaml", {"operations.min_burn_s=" + std::to_string(limit)});
    solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    REQUIRE(r.status == solve_status::converged);
    REQUIRE(r.operations->active.size() == 1);
    return r;
  };
  const solve_result lo = at(239), mid = at(240), hi = at(241);
  const double dm = lo.final_mass_kg - hi.final_mass_kg;  // propellant spent by 2 s more of the limit
  const double mu = mid.operations->active.front().multiplier_kg_per_s;
  INFO("dm/dL = " << dm / 2 << " kg/s, multiplier " << mu << " kg/s");
  CHECK(dm / 2 == Approx(mu).epsilon(1e-3));
}

TEST_CASE("operations: a free switch is stationary, a moved one breaks the target", "[numeric][operations]") {
  const case_config c = load("case-b-planar-25.4.yaml", {"operations.min_burn_s=300"});
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  REQUIRE(r.status == solve_status::converged);
  const switch_probe probe(c, r);
  // The held burns' switches (their ends sit at the limit) are not free.
  std::vector<bool> held(r.switch_times_s.size(), false);
  for (const auto& a : r.operations->active)
    for (std::size_t i = 0; i < r.switch_times_s.size(); ++i)
      if (std::abs(r.switch_times_s[i] - a.start_s) < 1e-9 || std::abs(r.switch_times_s[i] - a.end_s) < 1e-9)
        held[i] = true;
  int free_switches = 0;
  for (std::size_t i = 0; i < r.switch_times_s.size(); ++i) {
    if (held[i]) continue;
    ++free_switches;
    for (double delta : {-0.5, 0.5}) {
      std::vector<double> moved = r.switch_times_s;
      moved[i] += delta;
      const switch_probe::change d = probe.at(moved);
      // The target moves to first order: |dX| ~ |delta| T/m |B| (~0.1 m), far above the
      // terminal tolerance; the mass alone too (dm = -/+ T/c delta).
      CHECK(d.target_moved_m > 1e-3);
      // The Mayer cost does not: its change is second order, below 1e-3 of dm's.
      const double first_order = std::abs(d.mass_kg) + std::abs(d.target_term_kg);
      INFO("switch " << i << " moved by " << delta << " s: dm " << d.mass_kg << " kg, nu.dX " << d.target_term_kg);
      CHECK(std::abs(d.mayer_kg()) < 1e-2 * first_order);
    }
  }
  CHECK(free_switches >= 2);
}

TEST_CASE("operations: a near-free-drift transfer with sub-second burns gives a flyable plan",
          "[numeric][operations]") {
  // The rephasing case 5 m from the free drift: the optimum is four burns of 0.45-0.92 s
  // with 18-s coasts at each end. With min_burn_s 1 and min_coast_s 30 the plan is two
  // primer-steered burns of 1.4 s, not held at the limit (fixed-steered burns would need
  // three of 1 s to burn the 2.76 s every plan needs: 3 s, dearer than 2.8 s). With
  // min_burn_s >= 2 every burn is held and the plan is fixed-steered:
  // tests/fixed_steering_test.cpp.
  const case_config c = load("rephasing-750km.yaml",
                             {"maneuver.roe_final_m[1]=-1880", "operations.min_burn_s=1", "operations.min_coast_s=30"});
  const solve_result plain = solve(c.problem, c.solver);
  REQUIRE(plain.status == solve_status::converged);
  for (const auto& b : burn_intervals_s(plain, c.problem.duration_s)) CHECK(b[1] - b[0] < 1.0);
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  check_limits(r, c.operations, c.problem.duration_s);
  // Not cheaper than the unconstrained optimum beyond what the terminal tolerance
  // (1e-5 m of a 5 m change) allows: 1e-5 relative.
  CHECK(r.delta_v_mps >= plain.delta_v_mps * (1 - 1e-5));
  CHECK(r.terminal_error_m <= c.solver.accept_terminal_error_m);
  REQUIRE(r.operations);
  CHECK(r.operations->steering == "primer");
}

TEST_CASE("operations: the duty cycle's largest window", "[unit][operations]") {
  const std::vector<std::array<double, 2>> burns = {{0, 100}, {150, 200}, {1000, 1300}};
  CHECK(max_window_on_time_s(burns, 200, 5000) == Approx(200));    // inside [1000, 1300]
  CHECK(max_window_on_time_s(burns, 300, 5000) == Approx(300));    // [1000, 1300]
  CHECK(max_window_on_time_s(burns, 1100, 5000) == Approx(300));   // [150, 1250] or [200, 1300]
  CHECK(max_window_on_time_s(burns, 10000, 5000) == Approx(450));  // the whole transfer
  // Against a brute force over window starts every 0.25 s: the on-time is piecewise linear
  // with slope -1, 0 or 1, so the grid's maximum is within 0.25 s below the true one.
  for (double window : {120.0, 170.0, 900.0, 1250.0, 4000.0}) {
    INFO("window " << window);
    CHECK(max_window_on_time_s(burns, window, 5000) - sliding_max(burns, window, 5000, 0.25) <= 0.25 + 1e-9);
    CHECK(max_window_on_time_s(burns, window, 5000) >= sliding_max(burns, window, 5000, 0.25) - 1e-9);
  }
  // Case B (25.4): the optimum burns 1057 s in its first 5880 s; a budget of 800 s leaves at
  // most 2 x 800 + 200.6 s in 11960.6 s (two whole windows and the rest), 0.360 m/s against
  // the certified bound 0.395 m/s: proven infeasible.
  const case_config c = load("case-b-planar-25.4.yaml", {"operations.duty_cycle={window_s: 5880, max_on_s: 800}"});
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  CHECK(r.status == solve_status::infeasible);
  CHECK_THAT(r.message, Catch::Contains("1800.59 s of burn"));
  const case_config loose = load("case-b-planar-25.4.yaml", {"operations.duty_cycle={window_s: 5880, max_on_s: 2400}"});
  const solve_result unchanged = solve_operational(loose.problem, loose.solver, std::nullopt, loose.operations);
  CHECK(unchanged.status == solve_status::converged);
  REQUIRE(unchanged.operations);
  CHECK(unchanged.operations->unconstrained_flyable);
  CHECK(unchanged.operations->max_window_on_s == Approx(1057.4).margin(1.0));
}

TEST_CASE("operations: the optimum under a duty cycle holds windows at their budget", "[numeric][operations]") {
  // Case B 12.7 burns 1473 s and 994 s in its first 5880 s (2467 s) against the budget of
  // 2400 s in any 5880 s; case B 25.4 under 600 s in any 3000 s breaks three windows.
  // Case C 25.4 under 600 s in any 3000 s: its active set would cycle (the window over
  // burn 6 alone released for its sign, broken again without it); the pivot holds the
  // window over burn 4 instead.
  const struct {
    const char* config;
    const char* duty;
    double window_s, max_on_s;
  } cases[] = {{"case-b-planar-12.7.yaml", "operations.duty_cycle={window_s: 5880, max_on_s: 2400}", 5880, 2400},
               {"case-b-planar-25.4.yaml", "operations.duty_cycle={window_s: 3000, max_on_s: 600}", 3000, 600},
               {"case-c-3d-25.4.yaml", "operations.duty_cycle={window_s: 3000, max_on_s: 600}", 3000, 600}};
  for (const auto& item : cases) {
    INFO(item.config << " " << item.duty);
    const case_config c = load(item.config, {item.duty});
    const solve_result plain = solve(c.problem, c.solver);
    REQUIRE(plain.status == solve_status::converged);
    const double tf = c.problem.duration_s;
    CHECK(max_window_on_time_s(burn_intervals_s(plain, tf), item.window_s, tf) > item.max_on_s + 1);
    const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    INFO(r.message);
    REQUIRE(r.status == solve_status::converged);
    REQUIRE(r.operations);
    const operations_report& o = *r.operations;
    // Sliding windows, every start in [0, tf - W]: a duty cycle limits the burn in any
    // stretch of W (the thruster's heat and power know no clock), so aligned windows
    // [0, W], [W, 2W] ... would let a plan burn 2 max_on_s across a boundary. The largest
    // window (breakpoints) and a brute force every 0.25 s (within 0.25 s below it).
    const auto burns = burn_intervals_s(r, tf);
    const double largest = max_window_on_time_s(burns, item.window_s, tf);
    CHECK(largest <= item.max_on_s + 1e-6);
    CHECK(largest == Approx(item.max_on_s).margin(1e-6));  // held at the budget
    CHECK(sliding_max(burns, item.window_s, tf, 0.25) <= item.max_on_s + 1e-6);
    CHECK(r.delta_v_mps >= o.delta_v_unconstrained_mps);
    CHECK(o.penalty_mps > 0);
    CHECK(r.delta_v_mps >= r.dual_bound_mps);
    int windows = 0;
    for (const auto& a : o.active) {
      CHECK(a.sign_ok);
      if (a.kind != "duty_cycle") continue;
      ++windows;
      CHECK(a.multiplier_kg_per_s > 0);
      CHECK(a.limit_s == item.max_on_s);
    }
    CHECK(windows >= 1);
    CHECK(o.max_free_switching <= 1e-9);
    CHECK(o.max_limit_violation_s <= 1e-6);
    CHECK(r.checks.all_ok());
  }
}

TEST_CASE("operations: the duty window's multiplier prices its budget; moved switches", "[numeric][operations]") {
  const auto at = [](double budget) {
    const case_config c = load("case-b-planar-12.7.yaml",
                               {"operations.duty_cycle={window_s: 5880, max_on_s: " + std::to_string(budget) + "}"});
    solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    REQUIRE(r.status == solve_status::converged);
    REQUIRE(r.operations->active.size() == 1);
    REQUIRE(r.operations->active.front().kind == "duty_cycle");
    return r;
  };
  // d(final mass)/d(max_on_s) = mu: a central difference over +-1 s (error O(1 s^2)).
  const solve_result lo = at(2399), mid = at(2400), hi = at(2401);
  const active_constraint& window = mid.operations->active.front();
  const double mu = window.multiplier_kg_per_s;
  INFO("dm/dM = " << (hi.final_mass_kg - lo.final_mass_kg) / 2 << " kg/s, multiplier " << mu << " kg/s");
  CHECK((hi.final_mass_kg - lo.final_mass_kg) / 2 == Approx(mu).epsilon(1e-3));

  // The Mayer cost m(tf) + nu^T (X(tf) - Xf) (nu = lambda(tf), see the free-switch test
  // above) under moves of the switch times, the costates fixed: (1) a switch outside the
  // window moves the target to first order and the cost to second; (2) burn 2 translated
  // inside the window (its length, so the window's burn time, unchanged) likewise; (3)
  // burn 1 shortened by delta (the window under its budget, a feasible move) lowers the
  // Mayer cost by mu delta to first order: it costs more.
  const case_config c = load("case-b-planar-12.7.yaml", {"operations.duty_cycle={window_s: 5880, max_on_s: 2400}"});
  const switch_probe probe(c, mid);
  const auto mayer = [&](const std::vector<double>& times, double& target_moved) {
    const switch_probe::change d = probe.at(times);
    target_moved = d.target_moved_m;
    return d.mayer_kg();
  };
  REQUIRE(mid.thrust_on_at_start);
  REQUIRE(mid.switch_times_s.size() == 6);  // burns [0, t1], [t2, t3], [t4, t5], [t6, tf]
  REQUIRE(window.start_s == 0);
  REQUIRE(window.end_s == Approx(mid.switch_times_s[2]).margin(1e-9));  // burns 1 and 2 held
  const double delta = 0.5;
  const double first_order = c.problem.thrust_N / c.problem.exhaust_velocity_mps * delta;  // |dm| of 0.5 s of burn
  double moved = 0;
  for (std::size_t i : {3u, 4u, 5u}) {
    INFO("free switch " << i);
    std::vector<double> times = mid.switch_times_s;
    times[i] += delta;
    CHECK(std::abs(mayer(times, moved)) < 1e-2 * first_order);
    CHECK(moved > 1e-3);
  }
  std::vector<double> translated = mid.switch_times_s;
  translated[1] += delta, translated[2] += delta;
  CHECK(std::abs(mayer(translated, moved)) < 1e-2 * first_order);
  CHECK(moved > 1e-3);
  std::vector<double> shortened = mid.switch_times_s;
  shortened[0] -= delta;
  const double change = mayer(shortened, moved);
  INFO("Mayer change " << change << " kg, -mu delta " << -mu * delta << " kg");
  CHECK(change == Approx(-mu * delta).epsilon(2e-2));
}

TEST_CASE("operations: bad input is refused at its key", "[unit][operations]") {
  const struct {
    const char* set;
    const char* key;
    const char* rule;
  } cases[] = {
      {"operations.min_burn_s=-1", "operations.min_burn_s", "must be zero or positive"},
      {"operations.min_coast_s=20000", "operations.min_coast_s", "shorter than the transfer's duration"},
      {"operations.min_burn_s=20000", "operations.min_burn_s", "must not exceed the transfer's duration"},
      {"operations.max_burn_s=10", "operations.max_burn_s", "greater than operations.min_burn_s"},
      {"operations.duty_cycle={window_s: 100, max_on_s: 200}", "operations.duty_cycle.window_s",
       "shorter than its budget"},
      {"operations.duty_cycle={window_s: 100}", "operations.duty_cycle.max_on_s", "missing"},
      {"operations.duty_cycle.max_on_s=100", "operations.duty_cycle.window_s", "missing"},
      {"operations.duty_cycle.budget_s=100", "operations.duty_cycle.budget_s", "unknown key"},
      {"operations.min_burn_s.limit=100", "operations.min_burn_s.limit", "not a map"},
  };
  for (const auto& item : cases) {
    INFO(item.set);
    try {
      load("case-b-planar-25.4.yaml", {"operations.min_burn_s=60", item.set});
      FAIL("accepted");
    } catch (const config_error& e) {
      CHECK(e.key() == item.key);
      CHECK_THAT(e.rule(), Catch::Contains(item.rule));
    }
  }
}

TEST_CASE("operations: a burn longer than max_burn_s is split", "[numeric][operations]") {
  // Case B 12.7 needs 4662.75 s of burn (its dual bound); its four burns held at 1000 s
  // give 4000 s (that schedule is refused by the bound), so its three long burns are split.
  // Without min_coast_s the pieces are 1 ms apart: the plan is the unconstrained one but
  // for 3 ms of thrust (3e-7 m/s at 1e-4 m/s^2). With min_coast_s 300 the split coasts
  // are held at 300 s, at a price.
  for (const char* coast : {"operations.min_coast_s=0", "operations.min_coast_s=300"}) {
    INFO(coast);
    const case_config c = load("case-b-planar-12.7.yaml", {"operations.max_burn_s=1000", coast});
    const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    INFO(r.message);
    REQUIRE(r.status == solve_status::converged);
    check_limits(r, c.operations, c.problem.duration_s);
    const operations_report& o = *r.operations;
    CHECK(burn_intervals_s(r, c.problem.duration_s).size() > 4);
    CHECK(o.penalty_mps >= 0);
    if (c.operations.min_coast_s == 0) CHECK(o.penalty_mps < 3e-7);
    if (c.operations.min_coast_s > 0) CHECK(o.penalty_mps > 1e-3);
    for (const auto& a : o.active) CHECK(a.sign_ok);
    CHECK(r.checks.all_ok());
  }
}

TEST_CASE("operations: sweep axes on the operations keys and the penalty column", "[unit][operations]") {
  const std::string base = std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-25.4.yaml";
  const sweep_definition sweep = parse_sweep(
      "base: " + base +
          "\naxes:\n  - name: operations.min_burn_s\n    values: [0, 300]\n  - name: operations.min_coast_s\n"
          "    values: [10, 600]\n",
      "ops.yaml");
  const sweep_expander expander(sweep);
  const case_config point = expander.point_config(3);  // the last of the 2 x 2 points
  CHECK(point.operations.enabled);
  CHECK(point.operations.min_burn_s == 300);
  CHECK(point.operations.min_coast_s == 600);
  // The row of a constrained solve carries the unconstrained delta-v and the penalty.
  const solve_result r = solve_operational(point.problem, point.solver, std::nullopt, point.operations);
  REQUIRE(r.status == solve_status::converged);
  const sweep::point_row row = sweep::make_row(3, r, std::nullopt, 0.1);
  REQUIRE(row.penalty_mps);
  REQUIRE(row.delta_v_unconstrained_mps);
  CHECK(*row.penalty_mps == r.operations->penalty_mps);
  CHECK(*row.delta_v_unconstrained_mps + *row.penalty_mps == Approx(*row.delta_v_mps).epsilon(1e-14));

  // The duty cycle's keys as axes (section.key.subkey), and as --set overrides.
  const sweep_definition duty =
      parse_sweep("base: " + std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-12.7.yaml" +
                      "\naxes:\n  - name: operations.duty_cycle.window_s\n    values: [5880]\n"
                      "  - name: operations.duty_cycle.max_on_s\n    values: [2400, 2500]\n",
                  "duty.yaml");
  const case_config budget = sweep_expander(duty).point_config(0);
  REQUIRE(budget.operations.duty_cycle);
  CHECK(budget.operations.duty_cycle->window_s == 5880);
  CHECK(budget.operations.duty_cycle->max_on_s == 2400);
  const case_config set = load("case-b-planar-12.7.yaml", {"operations.duty_cycle={window_s: 5880, max_on_s: 2500}",
                                                           "operations.duty_cycle.max_on_s=2400"});
  REQUIRE(set.operations.duty_cycle);
  CHECK(set.operations.duty_cycle->window_s == 5880);
  CHECK(set.operations.duty_cycle->max_on_s == 2400);
}

TEST_CASE("operations: constraints that cannot reach the target are proven infeasible", "[unit][operations]") {
  // At most 4 burns of 100 s (3000-s coasts between them in 11960 s): 400 s at 2e-4 m/s^2
  // is 0.08 m/s, below the certified bound 0.395 m/s.
  const case_config c = load("case-b-planar-25.4.yaml", {"operations.max_burn_s=100", "operations.min_coast_s=3000"});
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  CHECK(r.status == solve_status::infeasible);
  CHECK_THAT(r.message, Catch::Contains("below the certified lower bound"));
  // A duty cycle of 60 s in every 5880 s: two whole windows and 200.6 s, 120 + 60 s,
  // 0.036 m/s: infeasible too.
  const case_config duty = load("case-b-planar-25.4.yaml", {"operations.duty_cycle={window_s: 5880, max_on_s: 60}"});
  CHECK(solve_operational(duty.problem, duty.solver, std::nullopt, duty.operations).status == solve_status::infeasible);
  // A generous budget is not refused by the bound.
  const case_config loose =
      load("case-b-planar-25.4.yaml", {"operations.max_burn_s=1000", "operations.min_coast_s=100"});
  CHECK(solve_operational(loose.problem, loose.solver, std::nullopt, loose.operations).status !=
        solve_status::infeasible);
}

TEST_CASE("operations: min_coast_s 3300 on the 12.7 cases: a two-burn optimum with a coast opened at an end",
          "[numeric][operations]") {
  // Not infeasible: one burn over all of [0, tf] meets min_coast_s (it has no coast between
  // burns), and by the bang-bang principle (a linear system, the control's extreme points
  // the sphere) its steered thrust reaches every state the throttled full-time thrust does,
  // the unconstrained optimum's included (its acceleration T/m(t) is at least the
  // optimum's at every t). Four burns with three coasts of 3300 s leave 2061 s of burn,
  // below the 4663 s (B) every plan needs; the optimum merges coasts and leaves t = 0.
  for (const char* name : {"case-b-planar-12.7.yaml", "case-c-3d-12.7.yaml"}) {
    INFO(name);
    const case_config c = load(name, {"operations.min_coast_s=3300"});
    const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    INFO(r.message);
    REQUIRE(r.status == solve_status::converged);
    REQUIRE(r.operations);
    const operations_report& o = *r.operations;
    check_limits(r, c.operations, c.problem.duration_s);
    CHECK(r.delta_v_mps >= o.delta_v_unconstrained_mps);
    CHECK(o.penalty_mps > 0);
    CHECK(r.delta_v_mps >= r.dual_bound_mps);
    REQUIRE(!o.active.empty());
    for (const auto& a : o.active) {
      CHECK(a.sign_ok);
      CHECK(a.multiplier_kg_per_s > 0);
    }
    CHECK(o.max_free_switching <= 1e-9);
    CHECK(r.checks.all_ok());
    // A coast opened at one end: at tf, the cheaper of the two (case B: 0.586 m/s against
    // 0.730 m/s with the coast at t = 0, which the search kept while it stopped at the
    // first opening that converged; scripts/compare_answers.py --operations-grid).
    const bool on_at_end = r.thrust_on_at_start != (r.switch_times_s.size() % 2 == 1);
    CHECK(r.thrust_on_at_start);
    CHECK(!on_at_end);
    // Why the second pass must try every schedule of three burns (README, "Flyable
    // plans", Speed): one has two interior coasts of at least min_coast_s, so burns at
    // most tf - 2 min_coast_s, less than this plan of two burns; at constant thrust and
    // exhaust velocity the cost grows with the burn time, so a three-burn plan that
    // converged would be the cheaper answer, and no lower bound on its cost can skip it.
    CHECK(r.burn_arcs == 2);
    CHECK(r.burn_time_s > c.problem.duration_s - 2 * c.operations.min_coast_s);

    // The free moves: each switch no hold touches, and each held coast translated whole
    // (its length kept). Each moves the target to first order and the Mayer cost
    // m(tf) + nu^T (X(tf) - Xf) only to second (nu = lambda(tf), as in the free-switch test).
    const switch_probe probe(c, r);
    std::vector<std::vector<std::size_t>> moves;
    std::vector<bool> held(r.switch_times_s.size(), false);
    for (const auto& a : o.active) {
      std::vector<std::size_t> ends;
      for (std::size_t i = 0; i < r.switch_times_s.size(); ++i)
        if (std::abs(r.switch_times_s[i] - a.start_s) < 1e-9 || std::abs(r.switch_times_s[i] - a.end_s) < 1e-9)
          held[i] = true, ends.push_back(i);
      moves.push_back(ends);
    }
    for (std::size_t i = 0; i < r.switch_times_s.size(); ++i)
      if (!held[i]) moves.push_back({i});
    REQUIRE(moves.size() >= 2);
    const double delta = 0.5;
    const double first_order = c.problem.thrust_N / c.problem.exhaust_velocity_mps * delta;  // |dm| of 0.5 s of burn
    for (const auto& move : moves) {
      std::vector<double> times = r.switch_times_s;
      for (std::size_t i : move) times[i] += delta;
      const switch_probe::change d = probe.at(times);
      INFO("moved switches starting " << move.front() << " by " << delta << " s: Mayer change " << d.mayer_kg());
      CHECK(d.target_moved_m > 1e-3);
      CHECK(std::abs(d.mayer_kg()) < 1e-2 * first_order);
    }
  }
}

TEST_CASE("operations: a longer min_coast_s never gives a cheaper plan", "[numeric][operations]") {
  // Every plan that meets a longer minimum coast meets a shorter one: the optimum's cost
  // cannot fall as min_coast_s grows. The search keeps the cheapest of the plans it
  // finds, so a plan dearer than a longer limit's is one it missed. Case A under 3600 s
  // came back at 0.489 m/s while 4200 s gave 0.321 m/s: the second pass stopped at the
  // first way of opening the ends that converged (a coast at t = 0), not the cheapest
  // (one at each end). Known exception, not in this test (README, "Flyable plans"):
  // case C 25.4 under 3600 s (0.674 m/s) misses the 4200 s plan (0.604 m/s), which
  // removes a coast of 3860 s, one the search keeps because it meets 3600 s.
  struct series {
    const char* name;
    std::vector<double> min_coasts_s;
  };
  for (const series& s : {series{"case-a-rephasing-750km.yaml", {3000, 3300, 3600, 4200}},
                          series{"case-b-planar-12.7.yaml", {2400, 2700, 3000, 3300, 3600}},
                          series{"case-c-3d-12.7.yaml", {2400, 2700, 3000, 3300, 3600}}}) {
    double previous = 0;
    for (double coast : s.min_coasts_s) {
      INFO(s.name << " min_coast_s " << coast);
      const case_config c = load(s.name, {"operations.min_coast_s=" + std::to_string(coast)});
      const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
      INFO(r.message);
      REQUIRE(r.status == solve_status::converged);
      check_limits(r, c.operations, c.problem.duration_s);
      // 1e-9 relative (scripts/compare_answers.py's "unchanged"): two solves of one plan
      // from different starts differ by the Newton tolerance (case A's plan under 3600 s
      // and 4200 s: 5e-12 relative).
      CHECK(r.delta_v_mps >= previous * (1 - 1e-9));
      previous = r.delta_v_mps;
    }
  }
}

TEST_CASE("operations: a plan that fails its verification gives way to the next cheapest", "[numeric][operations]") {
  // Case B 12.7 under min_coast_s 3750: the cheapest plan found (a coast opened at tf)
  // lands 0.19 m off the target in the verification's independent flight, and the result
  // was failed; the next (a coast opened at t = 0, 0.743 m/s) passes every check.
  const case_config c = load("case-b-planar-12.7.yaml", {"operations.min_coast_s=3750"});
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  CHECK(r.checks.all_ok());
  CHECK(r.message.find("1 cheaper plan found failed verification") != std::string::npos);
  check_limits(r, c.operations, c.problem.duration_s);
  CHECK(!r.thrust_on_at_start);  // the coast opened at t = 0
  REQUIRE(r.operations);
  CHECK(r.operations->message == r.message);
}

TEST_CASE("operations: windows held whole that cannot burn what every plan needs are not solved",
          "[numeric][operations]") {
  // Case C 12.7 under 2400 s in any 5880 s: its first window holds burns 0-2 whole, then
  // its last burns 4-6 break the budget too; both held whole allow 2 x 2400 = 4800 s, below
  // the 4883.5 s the certified bound's delta-v takes at 1e-4 m/s^2, so that hold set is
  // refused before its Newton (the duty bound over the whole transfer allows 5000.6 s: not
  // a proof of infeasibility; the cells' bound of solve/duty_bound.hpp then proves it,
  // tests/duty_bound_test.cpp).
  const case_config c = load("case-c-3d-12.7.yaml", {"operations.duty_cycle={window_s: 5880, max_on_s: 2400}"});
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  CHECK(r.status == solve_status::infeasible);
  CHECK_THAT(r.message, Catch::Contains("windows held whole cap the burn at 4800 s, below the 4883.5 s"));
}

TEST_CASE("operations: case C 25.4 under 600 s in any 3000 s: the pivot's plan is stationary",
          "[numeric][operations]") {
  // The plan the cycle's pivot leads to: burns 0 and 4 fill their windows, the window
  // straddling burns 4-6 holds the coast between them at W - max_on_s. The moves its holds
  // leave free (switches 2 and 3, and burns 4-6 translated together) move the target to
  // first order and the Mayer cost m(tf) + nu^T (X(tf) - Xf) only to second; shortening
  // burn 0 (its window under the budget, a feasible move) lowers the Mayer cost by its
  // multiplier times the step to first order.
  const case_config c = load("case-c-3d-25.4.yaml", {"operations.duty_cycle={window_s: 3000, max_on_s: 600}"});
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  const operations_report& o = *r.operations;
  REQUIRE(r.thrust_on_at_start);
  REQUIRE(r.switch_times_s.size() == 6);  // burns [0, t1], [t2, t3], [t4, t5], [t6, tf]
  REQUIRE(o.active.size() == 3);
  CHECK(r.delta_v_mps >= o.delta_v_unconstrained_mps);
  const switch_probe probe(c, r);
  const auto mayer = [&](const std::vector<double>& times, double& target_moved) {
    const switch_probe::change d = probe.at(times);
    target_moved = d.target_moved_m;
    return d.mayer_kg();
  };
  const double delta = 0.5;
  const double first_order = c.problem.thrust_N / c.problem.exhaust_velocity_mps * delta;  // |dm| of 0.5 s of burn
  double moved = 0;
  for (const std::vector<std::size_t>& move : {std::vector<std::size_t>{1}, {2}, {3, 4, 5}}) {
    INFO("moved switches from " << move.front());
    std::vector<double> times = r.switch_times_s;
    for (std::size_t i : move) times[i] += delta;
    CHECK(std::abs(mayer(times, moved)) < 1e-2 * first_order);
    CHECK(moved > 1e-3);
  }
  std::vector<double> shortened = r.switch_times_s;
  shortened[0] -= delta;
  const double mu = o.active.front().multiplier_kg_per_s;  // the window over burn 0
  CHECK(o.active.front().end_s == Approx(r.switch_times_s[0]).margin(1e-9));
  const double change = mayer(shortened, moved);
  INFO("Mayer change " << change << " kg, -mu delta " << -mu * delta << " kg");
  CHECK(change == Approx(-mu * delta).epsilon(2e-2));
}

TEST_CASE("operations: a plan found on the search's panels is the production quadrature's root",
          "[numeric][operations]") {
  // Case C 12.7 under min_coast_s 4200: a burn crosses a near-zero primer (S down to
  // -0.96 of its scale), where the search's panels of pi/8 integrate the plan 0.066 m off
  // the production panels' (1/32 revolution); the plan is solved again on the latter, and
  // lands there. Without that solve the verification's independent flight missed by
  // 0.066 m and the result was failed.
  const case_config c = load("case-c-3d-12.7.yaml", {"operations.min_coast_s=4200"});
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  CHECK(r.checks.all_ok());
  check_limits(r, c.operations, c.problem.duration_s);
  const auto miss_m = [&](double max_step_rad) {
    integration_settings settings = solve_steps::integration_from(c.solver);
    settings.max_step_rad = max_step_rad;
    const shooting_problem shooting(c.problem, settings);
    const vecx u = shooting.unknowns_from_costates({r.lambda0, r.lambda_m0});
    const auto e = shooting.evaluate_structured(u, r.thrust_on_at_start, r.switch_times_s, false);
    REQUIRE(e.terminal.ok);
    return (e.terminal.roe_final_m - c.problem.roe_final_m).head(c.problem.dimension).lpNorm<Eigen::Infinity>();
  };
  // The production panels: the Newton tolerance (1e-5 m) and far below.
  CHECK(miss_m(solve_steps::integration_from(c.solver).max_step_rad) < 1e-8);
  // The search's: centimetres off, so the solve again is what makes the answer.
  CHECK(miss_m(constants::pi / 8) > 1e-3);
}
