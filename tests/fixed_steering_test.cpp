// Fixed-steered plans under a real minimum on-time (solve/fixed_steering.hpp): near the
// free drift every burn is held at min_burn_s, the cost is fixed by the number of burns,
// and the plan is k burns of min_burn_s at full thrust in one RTN direction each. Checked
// here: the Jacobian against central differences, the quadrature against the Runge-Kutta
// flight, and the rephasing case 5 m from the free drift under min_burn_s 2, 10 and 60 s
// (planar, and a 3-D variant with an inclination change): converged, every check passed,
// limits met, the delta-v that of k burns of full thrust, the burn table's vectors the
// fixed directions. And burns of a free length: dX/d ell against central differences,
// two burns of 2.754 s under 2 s (cheaper than three of 2 s) stationary and least along
// their family, a family passing min_burn_s giving the held plan, and 35 m from the drift
// under 10 s the free length tried and three held burns kept.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "core/constants.hpp"
#include "io/case_config.hpp"
#include "solve/burn_constraints.hpp"
#include "solve/fixed_steering.hpp"
#include "solve/plan_export.hpp"

using namespace roeopt;

namespace {

case_config load(const std::vector<std::string>& overrides) {
  return load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/rephasing-750km.yaml", overrides);
}

// The rephasing case 5 m from the free drift (-1885 m in two revolutions at da = 100 m):
// the unconstrained optimum burns 2.8 s in all, in four burns of 0.45-0.92 s.
const std::vector<std::string> near_drift = {"maneuver.roe_final_m[1]=-1880"};
// 3-D: the same with an inclination-vector change of 0.5 m (two burns of 3.0 s).
const std::vector<std::string> near_drift_3d = {"maneuver.roe_initial_m=[100, 0, 0, 0, 0, 0]",
                                                "maneuver.roe_final_m=[100, -1880, 0, 0, 0.5, 0]"};

std::vector<std::string> with(std::vector<std::string> base, double min_burn_s, double min_coast_s) {
  base.push_back("operations.min_burn_s=" + std::to_string(min_burn_s));
  base.push_back("operations.min_coast_s=" + std::to_string(min_coast_s));
  return base;
}

// A plan of two or three burns with the angles away from any special direction.
fixed_plan sample_plan_of(const transfer_problem& p, int burns, double burn_s) {
  fixed_plan plan;
  plan.burn_s = burn_s;
  for (int j = 0; j < burns; ++j)
    plan.burns.push_back({(0.1 + 0.35 * j) * p.duration_s, 0.3 + 1.7 * j, p.planar() ? 0.0 : 0.4 - 0.9 * j});
  return plan;
}

}  // namespace

TEST_CASE("fixed steering: the exact Jacobian against central differences", "[unit][operations]") {
  for (const auto& overrides : {near_drift, near_drift_3d}) {
    const case_config c = load(overrides);
    const auto model = c.problem.planner();
    const double n = model->mean_motion();
    for (const double burn_s : {2.0, 60.0}) {
      const fixed_plan plan = sample_plan_of(c.problem, 3, burn_s);
      const fixed_evaluation e = evaluate_fixed_plan(c.problem, *model, plan, true);
      const int per = c.problem.planar() ? 2 : 3, dim = c.problem.dimension;
      REQUIRE(e.jacobian.rows() == dim);
      REQUIRE(e.jacobian.cols() == 3 * per);
      // A step of 1e-6 (rad, and n t for the starts): the central difference errs by
      // h^2/6 X''' (~1e-12 of a column) and by X's rounding over h (2e-13 m of ~2 km,
      // over 1e-6: 2e-7 m against columns of 1e-2 to 10 m): 1e-5 of the column's norm.
      const double h = 1e-6;
      for (int col = 0; col < e.jacobian.cols(); ++col) {
        fixed_plan plus = plan, minus = plan;
        const auto bump = [&](fixed_plan& q, double by) {
          fixed_burn& b = q.burns[static_cast<std::size_t>(col / per)];
          if (col % per == 0) b.start_s += by / n;
          if (col % per == 1) b.alpha_rad += by;
          if (col % per == 2) b.beta_rad += by;
        };
        bump(plus, h);
        bump(minus, -h);
        const vecx difference = (evaluate_fixed_plan(c.problem, *model, plus, false).roe_final_m -
                                 evaluate_fixed_plan(c.problem, *model, minus, false).roe_final_m)
                                    .head(dim) /
                                (2 * h);
        INFO("dimension " << dim << ", burn " << burn_s << " s, column " << col);
        CHECK(e.jacobian.col(col).norm() > 0);
        CHECK((difference - e.jacobian.col(col)).norm() <= 1e-5 * e.jacobian.col(col).norm());
      }
    }
  }
}

TEST_CASE("fixed steering: the burn that steers at t", "[unit][operations]") {
  fixed_plan plan;
  CHECK(plan.burn_at(5.0) == nullptr);
  CHECK_FALSE(plan.thrust_on_at(5.0));
  plan.burn_s = 10;
  plan.burns = {{100, 0.1, 0.0}, {400, 0.2, 0.3}, {900, 0.3, 0.0}};
  // Before the first start the first burn steers (the thrust off); from each start to the
  // next start, that burn; the thrust on over [start, start + burn_s).
  CHECK(plan.burn_at(0.0) == &plan.burns[0]);
  CHECK_FALSE(plan.thrust_on_at(0.0));
  CHECK(plan.thrust_on_at(100.0));
  CHECK(plan.burn_at(110.0) == &plan.burns[0]);
  CHECK_FALSE(plan.thrust_on_at(110.0));
  CHECK(plan.burn_at(399.0) == &plan.burns[0]);
  CHECK(plan.burn_at(400.0) == &plan.burns[1]);
  CHECK(plan.thrust_on_at(405.0));
  CHECK(plan.burn_at(1e6) == &plan.burns[2]);
  CHECK_FALSE(plan.thrust_on_at(1e6));
}

TEST_CASE("fixed steering: the quadrature's terminal state against the Runge-Kutta flight", "[unit][operations]") {
  for (const auto& overrides : {near_drift, near_drift_3d}) {
    const case_config c = load(overrides);
    const auto model = c.problem.planner();
    for (const double burn_s : {2.0, 60.0}) {
      const fixed_plan plan = sample_plan_of(c.problem, 2, burn_s);
      const fixed_evaluation quadrature = evaluate_fixed_plan(c.problem, *model, plan, false);
      const fixed_evaluation flight = integrate_fixed_plan(c.problem, *model, plan);
      // The burns move the state by 0.1 to 20 m; the two agree to 1e-8 m (RK4's error
      // over the coasts is ~1e-10 m, the Gauss rule's at rounding).
      const vec6 moved =
          quadrature.roe_final_m - model->transition(c.problem.duration_s, 0.0) * c.problem.roe_initial_m;
      INFO("dimension " << c.problem.dimension << ", burn " << burn_s << " s");
      CHECK(moved.norm() > 0.05);
      CHECK((quadrature.roe_final_m - flight.roe_final_m).norm() <= 1e-8);
      // RK4 is exact for the linear mass but rounds it at each of its 8 steps a second of
      // burn (an ulp of 350 kg is 1.6e-16 of it): 1e-12 relative.
      CHECK(flight.mass_final_kg == Approx(quadrature.mass_final_kg).epsilon(1e-12));
      // The samples at tf are the quadrature's terminal state.
      // On over [start, end) of each burn.
      const double s0 = plan.burns[0].start_s;
      const auto samples = sample_fixed_plan(c.problem, plan, {0.0, s0 + 0.5 * burn_s, c.problem.duration_s});
      REQUIRE(samples.size() == 3);
      CHECK(!samples[0].thrust_on);
      CHECK(samples[1].thrust_on);
      CHECK(!samples[2].thrust_on);
      const auto edges = sample_fixed_plan(c.problem, plan, {s0, s0 + burn_s});
      CHECK(edges[0].thrust_on);
      CHECK(!edges[1].thrust_on);
      // The same Gauss sums, through Phi(tf, s) B(s) at each node instead of M(s): their
      // rounding on states of ~2 km (an ulp is 4.5e-13 m; sums of a few hundred nodes stay
      // far below 1e-9 m); the mass by the same formula, to an ulp or two.
      CHECK((samples[2].roe_m - quadrature.roe_final_m).norm() <= 1e-9);
      CHECK(samples[2].mass_kg == Approx(quadrature.mass_final_kg).epsilon(1e-15));
    }
  }
}

TEST_CASE("fixed steering: near the free drift, min_burn_s of 2 to 60 s gives a flyable plan",
          "[numeric][operations]") {
  // held: every burn at min_burn_s; otherwise (2 s: no two burns of exactly 2 s converge)
  // two burns of a free length, their least along the family (measured 2.754 s each,
  // 5.51 s in all, against 6 s of three held burns).
  struct limits {
    std::vector<std::string> base;
    double min_burn_s, min_coast_s;
    bool held;
  };
  for (const limits& l :
       {limits{near_drift, 2, 30, false}, limits{near_drift, 10, 30, true}, limits{near_drift, 60, 300, true},
        limits{near_drift_3d, 10, 300, true}, limits{near_drift_3d, 60, 300, true}}) {
    const case_config c = load(with(l.base, l.min_burn_s, l.min_coast_s));
    const transfer_problem& p = c.problem;
    const double tf = p.duration_s;
    INFO("dimension " << p.dimension << ", min_burn_s " << l.min_burn_s << ", min_coast_s " << l.min_coast_s);
    const solve_result plain = solve(p, c.solver);
    REQUIRE(plain.status == solve_status::converged);
    for (const auto& b : burn_intervals_s(plain, tf)) CHECK(b[1] - b[0] < l.min_burn_s);
    const solve_result r = solve_operational(p, c.solver, std::nullopt, c.operations);
    INFO(r.message);
    REQUIRE(r.status == solve_status::converged);
    REQUIRE(r.operations);
    const operations_report& o = *r.operations;
    CHECK(o.solved);
    CHECK(o.steering == "fixed_per_burn");
    CHECK(r.checks.all_ok());
    for (const auto& check : o.fixed_steering_checks) CHECK(check.find("FAILS") == std::string::npos);
    // The decisions: what is proven, what was done about fewer burns, the bound of every plan.
    REQUIRE(o.decisions.size() == 3);
    CHECK(o.decisions[2].find("every plan under the limits burns at least") != std::string::npos);
    // Every burn min_burn_s long (to the switch times' 1e-6 s), every coast between burns
    // at least min_coast_s, all inside [0, tf].
    const auto burns = burn_intervals_s(r, tf);
    const int k = static_cast<int>(burns.size());
    REQUIRE(k >= 2);
    const double length = o.fixed_burn_s;
    if (l.held) {
      CHECK(length == l.min_burn_s);
      CHECK(o.active.size() == burns.size());
    } else {
      // Two burns of a free length above min_burn_s, cheaper than three held ones, a
      // local minimum along their family (its check in the list), no limit held.
      CHECK(k == 2);
      CHECK(length > l.min_burn_s);
      CHECK(k * length < (k + 1) * l.min_burn_s);
      CHECK(o.active.empty());
      CHECK(o.decisions[0].find("a free length above min_burn_s") != std::string::npos);
      bool stationarity_checked = false;
      for (const auto& check : o.fixed_steering_checks)
        stationarity_checked = stationarity_checked || (check.find("the free length's least along its family") == 0 &&
                                                        check.find(", ok") != std::string::npos);
      CHECK(stationarity_checked);
    }
    REQUIRE(o.fixed_alpha_rad.size() == burns.size());
    for (std::size_t j = 0; j < burns.size(); ++j) {
      CHECK(burns[j][0] >= 0);
      CHECK(burns[j][1] <= tf);
      CHECK(burns[j][1] - burns[j][0] == Approx(length).margin(1e-6));
      CHECK(burns[j][1] - burns[j][0] >= l.min_burn_s - 1e-6);
      if (j > 0) CHECK(burns[j][0] - burns[j - 1][1] >= l.min_coast_s - 1e-6);
    }
    // The delta-v is the rocket equation's for k min_burn_s of full thrust: the plan's
    // mass is m0 - T/c k min_burn_s, and c ln(m0 / mf) of a ratio within 1e-4 of 1 keeps
    // 1e-12 of its digits; 1e-9 relative leaves room for the burn times' 1e-6 s.
    const double flow = p.thrust_N / p.exhaust_velocity_mps;
    const double rocket = p.exhaust_velocity_mps * std::log(p.mass_kg / (p.mass_kg - flow * k * length));
    CHECK(r.delta_v_mps == Approx(rocket).epsilon(1e-9));
    CHECK(r.burn_time_s == Approx(k * length).epsilon(1e-12));  // k burn_s, but for rounding
    // Not cheaper than the unconstrained optimum (1e-5 relative: its terminal tolerance,
    // 1e-5 m of a change of metres), nor than the certified bound.
    CHECK(r.delta_v_mps >= plain.delta_v_mps * (1 - 1e-5));
    CHECK(r.delta_v_mps >= r.dual_bound_mps);
    CHECK(r.terminal_error_m <= c.solver.accept_terminal_error_m);
    // The target by the independent flight of the same plan.
    const auto plan = fixed_plan_of(r, tf);
    REQUIRE(plan);
    const fixed_evaluation flown = integrate_fixed_plan(p, *p.planner(), *plan);
    CHECK((flown.roe_final_m - p.roe_final_m).head(p.dimension).lpNorm<Eigen::Infinity>() <=
          c.solver.accept_terminal_error_m);
    // The burn table: each burn's RTN vector along its fixed direction with the norm of
    // its delta-v, the angles the fixed ones, the sum the delta-v. dv_mps is c ln of the
    // masses before and after: a drop of 9.4e-6 kg (2 s) of 350 kg, whose ulp is 6e-9 of
    // it, so 1e-9 plus 16 ulps of m0 over the drop (measured: 4e-9 at 2 s).
    const double drop = flow * length;
    const double mass_rounding = 1e-9 + 16 * std::numeric_limits<double>::epsilon() * p.mass_kg / drop;
    // The mean angles are those of a vector parallel to u to rounding: 1e-9 rad with room.
    const auto records = burn_records(p, c.solver, r, burns);
    REQUIRE(records.size() == burns.size());
    double dv_sum = 0;
    for (std::size_t j = 0; j < records.size(); ++j) {
      const vec3 u = fixed_direction(o.fixed_alpha_rad[j], o.fixed_beta_rad[j]);
      CHECK((records[j].dv_rtn_mps - records[j].dv_mps * u).norm() <= mass_rounding * records[j].dv_mps);
      CHECK(std::remainder(records[j].mean_alpha_rad - o.fixed_alpha_rad[j], 2 * constants::pi) ==
            Approx(0).margin(1e-9));
      CHECK(records[j].mean_beta_rad == Approx(o.fixed_beta_rad[j]).margin(1e-9));
      dv_sum += records[j].dv_mps;
    }
    CHECK(dv_sum == Approx(r.delta_v_mps).epsilon(mass_rounding));
    if (!p.planar()) {
      // The inclination change needs thrust out of the plane (0.1 rad: far from the planar
      // solutions' beta = 0).
      bool out_of_plane = false;
      for (double beta : o.fixed_beta_rad) out_of_plane = out_of_plane || std::abs(beta) > 0.1;
      CHECK(out_of_plane);
    }
  }
}

TEST_CASE("fixed steering: in the Keplerian plant, translating every burn keeps the target", "[numeric][operations]") {
  // The claim behind the least-norm steps (fixed_steering.hpp): where the target leaves
  // da and the e-vector unchanged, every burn translated by the same time reaches the
  // same X(tf) (sum da_j = 0 keeps the drift's dlambda, the e-vector change turns but is
  // zero), so the square system is singular along the translation. Checked on the
  // converged two-burn plan of 10 s (terminal error 1.3e-7 m): translated by 100 s and
  // -1000 s it reaches the target as closely (1e-6 m; measured 1.3e-7 and 1.1e-7 m), and
  // its Jacobian's start columns summed vanish to 1e-6 of their norm (measured 1.3e-7:
  // sum da_j is zero only to the plan's own terminal error).
  const case_config c = load(with(near_drift, 10, 30));
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  REQUIRE(r.status == solve_status::converged);
  const auto plan = fixed_plan_of(r, c.problem.duration_s);
  REQUIRE(plan);
  REQUIRE(plan->burns.size() == 2);
  const auto model = c.problem.planner();
  const int dim = c.problem.dimension;
  const fixed_evaluation at = evaluate_fixed_plan(c.problem, *model, *plan, true);
  const vecx translation = at.jacobian.col(0) + at.jacobian.col(2);
  INFO("start columns " << at.jacobian.col(0).transpose() << " / " << at.jacobian.col(2).transpose());
  CHECK(translation.norm() <= 1e-6 * at.jacobian.col(0).norm());
  for (const double shift : {100.0, -1000.0}) {
    fixed_plan moved = *plan;
    for (auto& b : moved.burns) b.start_s += shift;
    const fixed_evaluation e = evaluate_fixed_plan(c.problem, *model, moved, false);
    INFO("shift " << shift << " s");
    CHECK((e.roe_final_m - c.problem.roe_final_m).head(dim).lpNorm<Eigen::Infinity>() <= 1e-6);
  }
}

TEST_CASE("fixed steering: the burn table check fails on a turned, moved or mis-planned burn",
          "[numeric][operations]") {
  // The converged two-burn plan of 10 s: its burn table flown on its own passes (measured:
  // 1.3e-7 m from the target, the masses 8e-13 kg apart). A turn of 0.05 rad of one burn
  // misses the target by 1.57 m (measured), over a thousand times accept_terminal_error_m
  // (1e-3 m; checked at ten times it); 0.5 s less of a burn leaves 0.5 T/c = 2.3e-6 kg
  // unburned, far above the masses' 1e-12 m0 (3.5e-10 kg).
  const case_config c = load(with(near_drift, 10, 30));
  const transfer_problem& p = c.problem;
  const solve_result r = solve_operational(p, c.solver, std::nullopt, c.operations);
  REQUIRE(r.status == solve_status::converged);
  const auto plan = fixed_plan_of(r, p.duration_s);
  REQUIRE(plan);
  REQUIRE(plan->burns.size() == 2);
  const burn_table_check as_solved = check_burn_table(p, c.solver, *plan, r);
  INFO(as_solved.line);
  CHECK(as_solved.ok);
  CHECK(as_solved.table_terminal_error_m <= c.solver.accept_terminal_error_m);
  const double turn = 0.05;
  {
    // The table's first burn turned (what the exports would fly): its vector leaves the
    // plan's direction, and its flight misses the target.
    solve_result turned = r;
    turned.operations->fixed_alpha_rad[0] += turn;
    const burn_table_check t = check_burn_table(p, c.solver, *plan, turned);
    INFO(t.line);
    CHECK_FALSE(t.ok);
    // The angle between u and u turned by 0.05 rad in the plane is 0.05 to atan2's
    // rounding (1e-6 relative with room).
    CHECK(t.worst_angle_rad == Approx(turn).epsilon(1e-6));
    CHECK(t.table_terminal_error_m > 10 * c.solver.accept_terminal_error_m);
    CHECK(t.line.find("FAILS") != std::string::npos);
  }
  {
    // Table and plan turned alike: they agree, and the flight of the table alone fails.
    solve_result turned = r;
    turned.operations->fixed_alpha_rad[0] += turn;
    fixed_plan same = *plan;
    same.burns[0].alpha_rad += turn;
    const burn_table_check t = check_burn_table(p, c.solver, same, turned);
    INFO(t.line);
    CHECK_FALSE(t.ok);
    CHECK(t.worst_angle_rad <= 1e-12);
    CHECK(t.table_terminal_error_m > 10 * c.solver.accept_terminal_error_m);
  }
  {
    // The plan turned, the table as solved: the table still flies to the target, its
    // vectors no longer the plan's.
    fixed_plan other = *plan;
    other.burns[1].alpha_rad -= turn;
    const burn_table_check t = check_burn_table(p, c.solver, other, r);
    INFO(t.line);
    CHECK_FALSE(t.ok);
    CHECK(t.worst_angle_rad == Approx(turn).epsilon(1e-6));
    CHECK(t.table_terminal_error_m <= c.solver.accept_terminal_error_m);
  }
  {
    // The first burn's end 0.5 s early in the switch list: the table burns 9.5 s there
    // with the masses of 10 s.
    solve_result shortened = r;
    REQUIRE_FALSE(shortened.thrust_on_at_start);
    shortened.switch_times_s[1] -= 0.5;
    const burn_table_check t = check_burn_table(p, c.solver, *plan, shortened);
    INFO(t.line);
    CHECK_FALSE(t.ok);
    // To the masses' rounding (8e-13 kg measured, 3.5e-7 of the 2.3e-6 kg).
    CHECK(t.worst_mass_kg == Approx(0.5 * p.thrust_N / p.exhaust_velocity_mps).epsilon(1e-6));
  }
}

TEST_CASE("fixed steering: a converged plan that fails its checks does not replace a primer-steered one",
          "[numeric][operations]") {
  // Two burns of 10 s converge 5 m from the drift (1.3e-7 m from the target, measured).
  // With accept_terminal_error_m 1e-9, below what the plan reaches, its target check
  // fails: where a primer-steered plan exists (its final mass passed, here that of 30 s of
  // burn, costlier than the 20 s of the fixed plan) the result and report are left as they
  // were and the failure goes to why; where none exists the failed plan is the answer.
  const case_config c = load(with(near_drift, 10, 30));
  const transfer_problem& p = c.problem;
  const solve_result plain = solve(p, c.solver);
  REQUIRE(plain.status == solve_status::converged);
  const double flow = p.thrust_N / p.exhaust_velocity_mps;
  const double primer_final_mass_kg = p.mass_kg - flow * 30;
  // The burn time the dual bound implies every plan needs here (2.76 s): two burns first.
  const double needed_burn_s = 2.76;
  operations_report before;
  before.delta_v_unconstrained_mps = plain.delta_v_mps;
  before.message = "the primer-steered plan";
  {
    // As configured: the fixed plan passes and replaces the result.
    solve_result r = plain;
    operations_report report = before;
    std::string why;
    CHECK(apply_fixed_steering(p, c.solver, c.operations, needed_burn_s, primer_final_mass_kg, r, report, why));
    CHECK(r.status == solve_status::converged);
    CHECK(report.steering == "fixed_per_burn");
  }
  solver_options strict = c.solver;
  strict.accept_terminal_error_m = 1e-9;
  {
    solve_result r = plain;
    operations_report report = before;
    std::string why;
    CHECK_FALSE(apply_fixed_steering(p, strict, c.operations, needed_burn_s, primer_final_mass_kg, r, report, why));
    INFO(why);
    CHECK(why.find("the fixed-steered plan fails") != std::string::npos);
    CHECK(why.find("target:") != std::string::npos);
    // Restored: the primer-steered result and its report as they were.
    CHECK(r.status == plain.status);
    CHECK(r.delta_v_mps == plain.delta_v_mps);
    CHECK(r.switch_times_s == plain.switch_times_s);
    CHECK(r.lambda0 == plain.lambda0);
    CHECK(r.message == plain.message);
    CHECK(r.operations.has_value() == plain.operations.has_value());
    CHECK(report.steering == before.steering);
    CHECK(report.message == before.message);
    CHECK(report.fixed_alpha_rad.empty());
  }
  {
    // No primer-steered plan: the fixed plan is returned, failed, its checks saying why.
    solve_result r = plain;
    operations_report report = before;
    std::string why;
    CHECK(apply_fixed_steering(p, strict, c.operations, needed_burn_s, -INFINITY, r, report, why));
    CHECK(r.status == solve_status::failed);
    CHECK(report.steering == "fixed_per_burn");
    CHECK(r.message.find("the fixed-steered plan fails") != std::string::npos);
  }
}

TEST_CASE("fixed steering: the free length's derivative against central differences", "[unit][operations]") {
  for (const auto& overrides : {near_drift, near_drift_3d}) {
    const case_config c = load(overrides);
    const auto model = c.problem.planner();
    const double n = model->mean_motion();
    for (const double burn_s : {2.0, 60.0}) {
      const fixed_plan plan = sample_plan_of(c.problem, 3, burn_s);
      const fixed_evaluation e = evaluate_fixed_plan(c.problem, *model, plan, true);
      REQUIRE(e.length_rate.size() == c.problem.dimension);
      // n ell stepped by 1e-6 rad (1e-3 s at n = 1.05e-3 /s, inside a 2-s burn): the
      // central difference's errors as for the Jacobian's columns above.
      const double h = 1e-6;
      fixed_plan plus = plan, minus = plan;
      plus.burn_s += h / n;
      minus.burn_s -= h / n;
      const vecx difference = (evaluate_fixed_plan(c.problem, *model, plus, false).roe_final_m -
                               evaluate_fixed_plan(c.problem, *model, minus, false).roe_final_m)
                                  .head(c.problem.dimension) /
                              (2 * h);
      INFO("dimension " << c.problem.dimension << ", burn " << burn_s << " s");
      CHECK(e.length_rate.norm() > 0);
      CHECK((difference - e.length_rate).norm() <= 1e-5 * e.length_rate.norm());
    }
  }
}

TEST_CASE("fixed steering: a free length is stationary and least along its family", "[numeric][operations]") {
  // The two-burn plan of a free length under min_burn_s 2 (measured: 2.754 s). Along
  // every direction v of J's null space but the translation, the plan moved by delta
  // misses the target only to second order (the miss at delta over that at delta / 2 is
  // 4, within 25 %: the third-order term at 1e-2 rad), ell's first-order change v_ell is
  // the stationarity (<= 1e-6 rad/rad), and re-projected onto the target ell rises by a
  // second-order amount (at 1e-2 rad against 5e-3 rad: 4 times, within 25 %), far above
  // its first-order part.
  const case_config c = load(with(near_drift, 2, 30));
  const transfer_problem& p = c.problem;
  const fixed_length_outcome f = solve_fixed_free_length(p, c.solver, 2, 2, 30, {});
  INFO(f.message);
  REQUIRE(f.converged);
  CHECK(!f.reached_min_burn);
  CHECK(f.plan.burn_s > 2);
  CHECK(f.plan.burn_s < 3);  // two burns cheaper than three of 2 s
  CHECK(f.stationarity <= 1e-6);
  CHECK(f.second_order_ok);
  const auto model = p.planner();
  const double n = model->mean_motion();
  const int dim = p.dimension, size = 5;
  const fixed_evaluation e = evaluate_fixed_plan(p, *model, f.plan, true);
  CHECK((e.roe_final_m - p.roe_final_m).head(dim).lpNorm<Eigen::Infinity>() <= c.solver.accept_terminal_error_m);
  matx j(dim, size);
  j << e.jacobian, e.length_rate;
  // The multipliers: J^T mu = e_ell.
  vecx gradient = vecx::Zero(size);
  gradient(size - 1) = 1;
  CHECK((j.transpose() * f.multipliers - gradient).lpNorm<Eigen::Infinity>() <= 1e-6);
  Eigen::JacobiSVD<matx> svd(j, Eigen::ComputeFullV);
  const vecx sigma = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < sigma.size(); ++i)
    if (sigma(i) > 1e-6 * sigma(0)) ++rank;
  INFO("singular values " << sigma.transpose());
  REQUIRE(rank < size - 1);  // a family besides the translation
  vecx translation = vecx::Zero(size);
  translation(0) = translation(2) = 1;
  translation.normalize();
  int directions = 0;
  for (int d = rank; d < size; ++d) {
    vecx v = svd.matrixV().col(d);
    v -= translation * translation.dot(v);
    if (!(v.norm() > 1e-3)) continue;  // the translation itself (projected to ~0; the others stay ~1)
    v.normalize();
    ++directions;
    CHECK(std::abs(v(size - 1)) <= 1e-6);
    const auto miss = [&](double delta) {
      fixed_plan q = f.plan;
      for (std::size_t b = 0; b < 2; ++b) {
        q.burns[b].start_s += delta * v(2 * static_cast<int>(b)) / n;
        q.burns[b].alpha_rad += delta * v(2 * static_cast<int>(b) + 1);
      }
      q.burn_s += delta * v(size - 1) / n;
      return (evaluate_fixed_plan(p, *model, q, false).roe_final_m - p.roe_final_m).head(dim).norm();
    };
    INFO("miss at 1e-2 " << miss(1e-2) << " m, at 5e-3 " << miss(5e-3) << " m");
    CHECK(miss(1e-2) / miss(5e-3) == Approx(4).epsilon(0.25));
  }
  CHECK(directions >= 1);
  const auto wide = probe_length_family(p, c.solver, f.plan, 1e-2);
  const auto narrow = probe_length_family(p, c.solver, f.plan, 5e-3);
  REQUIRE(wide.size() == narrow.size());
  REQUIRE(!wide.empty());
  for (std::size_t d = 0; d < wide.size(); ++d) {
    INFO("rise " << wide[d].rise_s << " / " << narrow[d].rise_s << " s, first order " << wide[d].asymmetry_s << " s");
    CHECK(wide[d].rise_s > 0);
    CHECK(wide[d].rise_s / narrow[d].rise_s == Approx(4).epsilon(0.25));
    // The first-order part: stationary to 1e-6 over 0.01 rad is 1e-8 rad of n ell (1e-5
    // s), against a rise of ~3e-4 s: below a tenth of it.
    CHECK(wide[d].asymmetry_s < 0.1 * wide[d].rise_s);
  }
}

TEST_CASE("fixed steering: 35 m from the drift under 10 s, two burns of a free length tried, three held kept",
          "[numeric][operations]") {
  // The dual bound needs 19.4 s: two burns of 10 s first. Measured: no two burns of 10 s
  // converge, nor any start of two of a free length reach the family; three of 10 s do.
  const case_config c = load(with({"maneuver.roe_final_m[1]=-1850"}, 10, 30));
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  REQUIRE(r.operations);
  const operations_report& o = *r.operations;
  CHECK(o.steering == "fixed_per_burn");
  CHECK(r.checks.all_ok());
  const auto burns = burn_intervals_s(r, c.problem.duration_s);
  INFO(o.decisions[0]);
  CHECK(burns.size() == 3);
  CHECK(o.fixed_burn_s == 10);
  CHECK(r.burn_time_s == Approx(30).epsilon(1e-12));
  CHECK(o.decisions[0].find("2 burns of a free length") != std::string::npos);
}

TEST_CASE("fixed steering: a family that passes min_burn_s gives the held plan", "[numeric][operations]") {
  // Under 10 s two burns of exactly 10 s exist (the held solve finds them); from the
  // free-length search the descent passes 10 s and the held plan next to it is solved
  // (measured: from the first start). Its burns are 10 s and it reaches the target.
  const case_config c = load(with(near_drift, 10, 30));
  const fixed_length_outcome f = solve_fixed_free_length(c.problem, c.solver, 2, 10, 30, {});
  INFO(f.message);
  REQUIRE(f.converged);
  CHECK(f.reached_min_burn);
  CHECK(f.plan.burn_s == 10);
  CHECK((f.roe_final_m - c.problem.roe_final_m).head(c.problem.dimension).lpNorm<Eigen::Infinity>() <=
        c.solver.accept_terminal_error_m);
  for (std::size_t j = 1; j < f.plan.burns.size(); ++j)
    CHECK(f.plan.burns[j].start_s - f.plan.burns[j - 1].start_s - 10 >= 30 - 1e-6);  // the limits' 1e-6 s
}

TEST_CASE("fixed steering: long burns flown to their mass's rounding (case B 25.4 under min_burn_s 1100)",
          "[numeric][operations]") {
  // Two burns of 1640 s: the Runge-Kutta flight's 26,256 burn steps of 1/8 s (as it then
  // took) each added a rounded term to a mass near 350 kg, and its mass came 6.5e-10 kg
  // (1.9e-12 of m0) from the plan's, over the 1e-12 of m0 the checks allowed: a valid plan
  // failed both its burn-table and its target check. The allowance is now the flight's own
  // rounding bound, (steps + 16) ulps of m0 (fixed_evaluation::mass_rounding_kg), whatever
  // the step (now 1/4096 of the period).
  const case_config c = load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-25.4.yaml",
                                         {"operations.min_burn_s=1100"});
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  REQUIRE(r.operations);
  CHECK(r.operations->steering == "fixed_per_burn");
  CHECK(r.burn_arcs == 2);
  for (const std::string& line : r.operations->fixed_steering_checks) {
    INFO(line);
    CHECK(line.find("FAILS") == std::string::npos);
  }
  // The bound itself: a plan of two 1640-s burns flown, its step count's ulps of m0.
  fixed_plan plan;
  plan.burn_s = 1640;
  plan.burns = {{0.0, 0.0, 0.0}, {6000.0, 1.0, 0.0}};
  const fixed_evaluation flown = integrate_fixed_plan(c.problem, *c.problem.planner(), plan);
  const double period_s = constants::two_pi / c.problem.planner()->mean_motion();
  const double steps = 2 * std::ceil(1640 / (period_s / 4096));
  CHECK(flown.mass_rounding_kg == (steps + 16) * std::numeric_limits<double>::epsilon() * c.problem.mass_kg);
  // And the flight's mass is within it of the exact linear mass.
  const double exact = c.problem.mass_kg - c.problem.thrust_N / c.problem.exhaust_velocity_mps * 2 * 1640;
  CHECK(std::abs(flown.mass_final_kg - exact) <= flown.mass_rounding_kg);
}

TEST_CASE("fixed steering: the family's directions are along the family where the translation is not",
          "[numeric][operations]") {
  // Case B 25.4 takes da from 50 m to 0, so moving every burn alike changes the drift's
  // dlambda: the translation is no solution direction there. Every direction the descent
  // and the probes move along must still be one of J's null directions (|J v| at the
  // rank's 1e-6 of the largest singular value); subtracting the translation anyway left
  // directions with |J v| of 7e-3 to 1.3e-2 of it. Near the free drift (da unchanged) the
  // translation is a null direction and is removed: no direction keeps any of it.
  const std::string b = std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-25.4.yaml";
  struct point {
    case_config config;
    int burns;
    double burn_s;
    bool translation_removed;
  };
  for (const point& at : {point{load_case_config(b, {}), 3, 1300, false}, point{load(near_drift), 2, 3, true}}) {
    const transfer_problem& p = at.config.problem;
    const fixed_steering_outcome on = solve_fixed_steering(p, at.config.solver, at.burns, at.burn_s, 0, {});
    INFO(on.message);
    REQUIRE(on.converged);
    const auto model = p.planner();
    const fixed_evaluation e = evaluate_fixed_plan(p, *model, on.plan, true);
    matx j(p.dimension, e.jacobian.cols() + 1);
    j << e.jacobian, e.length_rate;
    const matx q = family_directions(j, 2, at.burns);
    REQUIRE(q.cols() >= 1);
    const double largest = Eigen::JacobiSVD<matx>(j).singularValues()(0);
    vecx translation = vecx::Zero(j.cols());
    for (int k = 0; k < at.burns; ++k) translation(2 * k) = 1;
    translation.normalize();
    INFO("|J t| / sigma_max " << (j * translation).norm() / largest);
    CHECK(((j * translation).norm() <= 1e-6 * largest) == at.translation_removed);
    for (int d = 0; d < q.cols(); ++d) {
      CHECK((j * q.col(d)).norm() <= 1e-6 * largest);
      if (at.translation_removed) CHECK(std::abs(translation.dot(q.col(d))) <= 1e-9);
    }
  }
}
