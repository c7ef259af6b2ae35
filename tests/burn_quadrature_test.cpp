// The semi-analytic shooting map (ocp/burn_quadrature.cpp) against the independent
// Odeint propagation of the state, mass and variational equations (ocp/shooting.cpp),
// and the answers of solves flown through the latter: thesis cases, the smoke
// sweep, random problems, and the J2 plant.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <thread>

#include "io/case_config.hpp"
#include "io/sweep_config.hpp"
#include "ocp/shooting.hpp"
#include "ocp/shooting_detail.hpp"
#include "random_problems.hpp"
#include "solve/solver.hpp"
#include "test_problems.hpp"

using namespace roeopt;

namespace {

const std::string source_dir = ROEOPT_SOURCE_DIR;

// The Odeint propagation at tighter tolerances than the production default (1e-11):
// its own error then stays well below the agreement asked of the two (at 1e-11 the
// final mass carries ~1e-12 of error, which is 1e-9 of a 0.2-m/s delta-v at 2 km/s).
integration_settings odeint_reference() {
  integration_settings s;
  s.rel_tol = s.abs_tol = 1e-13;
  return s;
}

double delta_v_of(const transfer_problem& p, double final_mass_kg) {
  return p.exhaust_velocity_mps * std::log(p.mass_kg / final_mass_kg);
}

// Flies a converged answer through the Odeint propagation: the same delta-v to 1e-9
// relative, the same final ROE to 1e-6 m, and the same switches (count, thrust at the
// start, times to 1e-6 s or the switch resolution verify() allows where S is flat).
//
// With strict_terminal false, the final ROE are compared after removing what the two
// propagations' different switch times move them by, d X(tf)/d t_k (t_k' - t_k) with
// d X(tf)/d t_k = -+ M(t_k) (T / m(t_k)) p^(t_k) (a burn starting later, ending later):
// where S is flat (long burns at |q| ~ m lambda_m, found among the random problems) a
// switch is resolved only to ~1e-9 s, and that alone moves X(tf) by up to 5e-6 m
// (measured: the semi-analytic map against itself with panels 2 to 64 times shorter
// scatters as much, without a trend). What remains is the quadrature's own error.
void check_flown_through_odeint(const transfer_problem& problem, const solve_result& r, const std::string& what,
                                bool strict_terminal = true) {
  INFO(what);
  REQUIRE(r.status == solve_status::converged);
  const shooting_problem odeint(problem, odeint_reference());
  const vecx u = odeint.unknowns_from_costates({r.lambda0, r.lambda_m0});
  if (r.singular_arc) {
    // A singular transfer's thrust is its schedule (S = 0 throughout): Odeint flies that
    // schedule along the costates' primer. Delta-v to 1e-9 as below; the final ROE to
    // 1e-6 m (no switch times to re-locate, so nothing to remove first).
    const auto flown = odeint.evaluate_structured_integrated(u, r.thrust_on_at_start, r.switch_times_s, false);
    REQUIRE(flown.terminal.ok);
    const double dv = delta_v_of(problem, flown.terminal.mass_final_kg);
    CHECK(std::abs(dv - r.delta_v_mps) <= 1e-9 * std::max(r.delta_v_mps, 1e-6) + 1e-14 * problem.exhaust_velocity_mps);
    CHECK(std::abs(flown.terminal.lambda_m_final - 1.0) <= 1e-9);
    const vec6 difference = flown.terminal.roe_final_m - (r.terminal_error_vector_m + problem.roe_final_m);
    CHECK(difference.lpNorm<Eigen::Infinity>() <= 1e-6);
    return;
  }
  const auto flown = odeint.evaluate_integrated(u, false);
  REQUIRE(flown.ok);
  const double dv = delta_v_of(problem, flown.mass_final_kg);
  REQUIRE(flown.switch_times_s.size() == r.switch_times_s.size());
  // Delta-v = c ln(m0/mf) from each propagation's final mass: the masses agree to
  // rounding (1e-14 of m, their sums over the burns), which is c 1e-14 of delta-v, and
  // that is more than 1e-9 of a delta-v of a few mm/s (problem 72 of the random ones:
  // masses 2e-15 apart, delta-v 1.3e-9).
  CHECK(std::abs(dv - r.delta_v_mps) <= 1e-9 * std::max(r.delta_v_mps, 1e-6) + 1e-14 * problem.exhaust_velocity_mps);
  CHECK(flown.thrust_on_at_start == r.thrust_on_at_start);
  const double limit_s = std::max(1e-6, r.checks.switch_residual_limit_s);
  for (std::size_t k = 0; k < r.switch_times_s.size(); ++k)
    CHECK(std::abs(flown.switch_times_s[k] - r.switch_times_s[k]) <= limit_s);
  vec6 difference = flown.roe_final_m - (r.terminal_error_vector_m + problem.roe_final_m);
  if (!strict_terminal && !r.switch_times_s.empty()) {
    const auto at_switches = odeint.evaluate(u, false, r.switch_times_s);
    REQUIRE(at_switches.samples.size() == r.switch_times_s.size());
    bool on = r.thrust_on_at_start;
    for (std::size_t k = 0; k < r.switch_times_s.size(); ++k) {
      const double t = r.switch_times_s[k];
      const auto& at = at_switches.samples[k];
      const vec6 rate = odeint.model().final_influence(t, problem.duration_s) *
                        ((problem.thrust_N / at.mass_kg) * at.thrust_direction);
      difference -= (on ? 1.0 : -1.0) * rate * (flown.switch_times_s[k] - t);
      on = !on;
    }
  }
  CHECK(difference.lpNorm<Eigen::Infinity>() <= 1e-6);
}

// A point near (not at) the optimum, so that the residual is non-zero and the burn
// structure is generic.
vecx perturbed(const vecx& u, double scale) {
  vecx p = u;
  for (int i = 0; i < p.size(); ++i) p(i) *= 1.0 + scale * ((i % 3) - 1 + 0.37 * i);
  return p;
}

}  // namespace

TEST_CASE("panel grid cache: one Keplerian table for every RAAN, the doubles of a cold build",
          "[unit][shooting][quadrature]") {
  // The Keplerian plant depends on n and theta0 alone, so a sweep over the RAAN reads one
  // plain grid (and one cut grid per shadow); the J2 model, whose Cartesian conversions
  // see the RAAN, keeps one per RAAN.
  using shooting_detail::make_panel_grid;
  transfer_problem a = test::thesis_rendezvous(1e-4, true);
  transfer_problem b = a;
  b.chief.raan_rad = 1.0;
  const double n = a.chief.mean_motion_rad_s, tau_f = n * a.duration_s, panel = constants::two_pi / 32;
  const std::vector<double> breaks{1.0, 2.5, 7.0};  // tau, as nu's edges would cut it
  const auto from_a = make_panel_grid(*a.planner(), a, tau_f, panel, breaks);
  const auto from_b = make_panel_grid(*b.planner(), b, tau_f, panel, breaks);
  REQUIRE(from_a == from_b);  // a hit: the same table
  // A thread has its own cache: there b's grid is built cold, and it is the same doubles.
  std::shared_ptr<const shooting_detail::panel_grid> cold;
  std::thread([&] { cold = make_panel_grid(*b.planner(), b, tau_f, panel, breaks); }).join();
  REQUIRE(cold != from_b);
  REQUIRE(cold->bounds == from_b->bounds);
  REQUIRE(cold->panels() == from_b->panels());
  for (std::size_t k = 0; k < cold->panels(); ++k) {
    for (std::size_t j = 0; j < 5; ++j) {
      REQUIRE(cold->checks[k][j].tau == from_b->checks[k][j].tau);
      REQUIRE(cold->checks[k][j].g == from_b->checks[k][j].g);
      REQUIRE(cold->checks[k][j].rate == from_b->checks[k][j].rate);
    }
    for (std::size_t j = 0; j < 8; ++j) REQUIRE(cold->nodes[k][j] == from_b->nodes[k][j]);
  }
  // The cut grid shares the plain grid's rows of its uncut panels (the same addresses) and
  // computes the cut ones: each equal to the model's G at the panel's quarter points and
  // Gauss nodes, by the expressions of a direct evaluation.
  const auto plain = make_panel_grid(*b.planner(), b, tau_f, panel);
  REQUIRE(from_b->plain == plain);
  const auto planner = b.planner();  // held: the model the rows are checked against
  const planner_model& model = *planner;
  std::size_t shared = 0, own = 0;
  for (std::size_t k = 0, j_plain = 0; k < from_b->panels(); ++k) {
    const double t1 = from_b->bounds[k], t2 = from_b->bounds[k + 1];
    while (j_plain + 1 < plain->panels() && plain->bounds[j_plain + 1] <= t1) ++j_plain;
    const bool uncut = plain->bounds[j_plain] == t1 && plain->bounds[j_plain + 1] == t2;
    if (uncut) {
      ++shared;
      CHECK(&from_b->checks[k] == &plain->checks[j_plain]);
      CHECK(&from_b->nodes[k] == &plain->nodes[j_plain]);
      continue;
    }
    ++own;
    for (std::size_t j = 0; j < 5; ++j) {
      const double tau = j == 4 ? t2 : t1 + (t2 - t1) * static_cast<double>(j) / 4;
      mat36 map, rate;
      model.primer_maps(tau / n, map, rate);
      CHECK(from_b->checks[k][j].tau == tau);
      CHECK(from_b->checks[k][j].g == n * map);
      CHECK(from_b->checks[k][j].rate == rate);
    }
    const double half = 0.5 * (t2 - t1), mid = 0.5 * (t1 + t2);
    for (std::size_t j = 0; j < 8; ++j)
      CHECK(from_b->nodes[k][j] == n * model.primer_map((mid + half * gauss_nodes[j]) / n));
  }
  // Breaks at 1.0, 2.5 and 7.0 rad cut 3 of the 64 panels in two: 6 own rows, 61 shared.
  CHECK(own == 6);
  CHECK(shared == from_b->panels() - 6);
  CHECK(from_b->own_checks.size() == own);
  a.model = b.model = planner_model_kind::j2;
  a.chief.inclination_rad = b.chief.inclination_rad = 98 * constants::pi / 180;  // J2 mean map: not equatorial
  REQUIRE(make_panel_grid(*a.planner(), a, tau_f, panel) != make_panel_grid(*b.planner(), b, tau_f, panel));
}

TEST_CASE("planar quadrature: the in-plane kernel gives the 3D kernel's doubles on a Keplerian chief",
          "[unit][shooting][quadrature][operations]") {
  // The Keplerian plant's G is block-diagonal with exact zeros (primer_planes_decoupled),
  // so a planar problem's propagation forms only the in-plane blocks. The same problem
  // posed in 3D with zero out-of-plane costates takes the general kernel, with every zero
  // term formed: the residual, switches and Jacobians must be the same doubles (==, not
  // a tolerance: the in-plane kernel leaves out only terms that are exactly zero).
  const transfer_problem planar = test::thesis_rendezvous(1e-4, false);
  transfer_problem spatial = planar;
  spatial.dimension = 6;
  for (const double t : {0.0, 1.0, 1234.5, 0.5 * planar.duration_s, planar.duration_s, 10 * planar.duration_s}) {
    const mat36 g = planar.planner()->primer_map(t);
    mat36 map, rate;  // keplerian_model::primer_map forms primer_maps' map alone: the same doubles
    planar.planner()->primer_maps(t, map, rate);
    REQUIRE(g == map);
    REQUIRE(planar.planner()->primer_planes_decoupled());
    CHECK(g.block<1, 4>(2, 0).isZero(0.0));
    CHECK(g.block<2, 2>(0, 4).isZero(0.0));
  }
  auto j2 = planar;
  j2.model = planner_model_kind::j2;
  j2.chief.inclination_rad = 1.7;
  CHECK_FALSE(j2.planner()->primer_planes_decoupled());

  const auto r = solve(planar, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  const shooting_problem sh4(planar, integration_settings{}), sh6(spatial, integration_settings{});
  const vecx u4 = perturbed(sh4.unknowns_from_costates({r.lambda0, r.lambda_m0}), 1e-3);
  vecx u6 = vecx::Zero(7);
  u6.head(4) = u4.head(4);
  u6(6) = u4(4);
  const std::array<int, 5> rows{0, 1, 2, 3, 6};  // u4's entries (and residual rows) in u6
  const auto same = [&](const matx& a4, const matx& a6, bool rows_mapped, bool cols_mapped) {
    for (int i = 0; i < a4.rows(); ++i)
      for (int j = 0; j < a4.cols(); ++j)
        REQUIRE(a4(i, j) == a6(rows_mapped ? rows[static_cast<std::size_t>(i)] : i,
                               cols_mapped ? rows[static_cast<std::size_t>(j)] : j));
  };
  // The unstructured map (switches located, Leibniz terms at each).
  const auto e4 = sh4.evaluate(u4, true), e6 = sh6.evaluate(u6, true);
  REQUIRE(e4.ok);
  REQUIRE(e6.ok);
  REQUIRE(e4.switch_times_s.size() >= 4);
  REQUIRE(e4.switch_times_s == e6.switch_times_s);
  REQUIRE(e4.mass_final_kg == e6.mass_final_kg);
  same(e4.residual, e6.residual, true, false);
  same(e4.jacobian, e6.jacobian, true, true);
  // The structured map on those switches, with the switch-time columns.
  const auto s4 = sh4.evaluate_structured(u4, e4.thrust_on_at_start, e4.switch_times_s, true);
  const auto s6 = sh6.evaluate_structured(u6, e6.thrust_on_at_start, e6.switch_times_s, true);
  REQUIRE(s4.terminal.ok);
  REQUIRE(s6.terminal.ok);
  REQUIRE(s4.terminal.mass_final_kg == s6.terminal.mass_final_kg);
  same(s4.terminal.residual, s6.terminal.residual, true, false);
  same(s4.terminal.jacobian, s6.terminal.jacobian, true, true);
  same(s4.terminal_time_jacobian, s6.terminal_time_jacobian, true, false);
  REQUIRE(s4.switching == s6.switching);
  same(s4.switching_jacobian, s6.switching_jacobian, false, true);
  REQUIRE(s4.switching_time_jacobian == s6.switching_time_jacobian);
}

TEST_CASE("semi-analytic map: residual, switches and Jacobian equal the Odeint propagation's",
          "[numeric][shooting][quadrature]") {
  for (planner_model_kind model : {planner_model_kind::keplerian, planner_model_kind::j2}) {
    for (bool three_d : {false, true}) {
      for (double accel : {1e-4, 2.5e-4}) {
        auto problem = test::thesis_rendezvous(accel, three_d);
        problem.model = model;
        if (model == planner_model_kind::j2) {
          problem.chief.inclination_rad = 1.7;  // sun-synchronous-like: J2's couplings all present
          problem.chief.eccentricity = 1e-3;
        }
        const auto r = solve(problem, solver_options{});
        INFO(to_string(model) << (three_d ? " 3D" : " planar") << " accel " << accel);
        REQUIRE(r.status == solve_status::converged);
        const shooting_problem sh(problem, odeint_reference());
        const vecx u = perturbed(sh.unknowns_from_costates({r.lambda0, r.lambda_m0}), 1e-3);
        const auto semi = sh.evaluate(u, true);
        const auto ode = sh.evaluate_integrated(u, true);
        REQUIRE(semi.ok);
        REQUIRE(ode.ok);
        REQUIRE(semi.switch_times_s.size() >= 4);  // the Leibniz terms are exercised
        REQUIRE(semi.switch_times_s.size() == ode.switch_times_s.size());
        CHECK(semi.thrust_on_at_start == ode.thrust_on_at_start);
        // Switch times: both locate roots of S to rounding, and S's slope is of order
        // |q| n ~ 1e-3 per s here, so 1e-12 of lambda_m in S is 1e-9 s; 1e-7 s is slack
        // for the Odeint state's own error at 1e-13.
        for (std::size_t k = 0; k < semi.switch_times_s.size(); ++k)
          CHECK(std::abs(semi.switch_times_s[k] - ode.switch_times_s[k]) <= 1e-7);
        // Residual: the ROE to 1e-7 m (the Odeint error at 1e-13 on a state of ~1 km is
        // ~1e-10 m, and its switch times' 1e-9 s move X(tf) by ~1e-9 m), lambda_m to 1e-12.
        const int nd = problem.dimension;
        CHECK((semi.residual.head(nd) - ode.residual.head(nd)).lpNorm<Eigen::Infinity>() <= 1e-7);
        CHECK(std::abs(semi.residual(nd) - ode.residual(nd)) <= 1e-12);
        CHECK(std::abs(semi.mass_final_kg - ode.mass_final_kg) <= 1e-12 * problem.mass_kg);
        CHECK(std::abs(semi.burn_time_s - ode.burn_time_s) <= 1e-6);
        // Jacobian: two exact derivatives of one map, column by column to 1e-7 of the
        // column (the variational equations' integration error at 1e-13 and the jumps'
        // switch-time error); a wrong Leibniz term or a missing dm~/du term is O(1).
        for (int c = 0; c <= nd; ++c) {
          INFO("column " << c);
          CHECK((semi.jacobian.col(c) - ode.jacobian.col(c)).norm() <= 1e-7 * ode.jacobian.col(c).norm() + 1e-9);
        }
      }
    }
  }
}

TEST_CASE("semi-analytic map: the Jacobian matches central finite differences of itself",
          "[numeric][shooting][quadrature]") {
  for (bool three_d : {false, true}) {
    const auto problem = test::thesis_rendezvous(2.5e-4, three_d);
    const auto r = solve(problem, solver_options{});
    REQUIRE(r.status == solve_status::converged);
    const shooting_problem sh(problem, integration_settings{});
    const vecx u = perturbed(sh.unknowns_from_costates({r.lambda0, r.lambda_m0}), 1e-3);
    const auto ev = sh.evaluate(u, true);
    REQUIRE(ev.ok);
    const matx fd = sh.finite_difference_jacobian(u, 1e-6);
    // The semi-analytic map is smooth to rounding (no adaptive steps), so central
    // differences with a 1e-6 step are good to truncation (1e-12) plus rounding over the
    // step (1e-16 / 1e-6 of the residual's ~1e3 m scale): 1e-6 of a column is a margin of
    // 10 over the worst measured, while a missing jump term is O(1).
    for (int c = 0; c < fd.cols(); ++c) {
      INFO((three_d ? "3D" : "planar") << " column " << c);
      CHECK((ev.jacobian.col(c) - fd.col(c)).norm() <= 1e-6 * fd.col(c).norm() + 1e-9 * fd.norm());
    }
  }
}

TEST_CASE("semi-analytic map: the 8-point panels are converged (half panels agree to rounding)",
          "[numeric][shooting][quadrature]") {
  for (planner_model_kind model : {planner_model_kind::keplerian, planner_model_kind::j2}) {
    auto problem = test::thesis_rendezvous(1e-4, true);
    problem.model = model;
    problem.chief.inclination_rad = 1.7;
    const auto r = solve(problem, solver_options{});
    REQUIRE(r.status == solve_status::converged);
    integration_settings fine;
    fine.max_step_rad /= 2;
    const shooting_problem coarse_sh(problem, integration_settings{}), fine_sh(problem, fine);
    const vecx u = coarse_sh.unknowns_from_costates({r.lambda0, r.lambda_m0});
    const auto coarse = coarse_sh.evaluate(u, true), halved = fine_sh.evaluate(u, true);
    REQUIRE(coarse.ok);
    REQUIRE(halved.ok);
    INFO(to_string(model));
    // Rounding over ~100 panels of a ~1-km state: 1e-9 m; the rule's truncation error
    // is far below (see burn_quadrature.cpp), so any larger difference is a bug.
    CHECK((coarse.roe_final_m - halved.roe_final_m).lpNorm<Eigen::Infinity>() <= 1e-9);
    CHECK(std::abs(coarse.lambda_m_final - halved.lambda_m_final) <= 1e-14);
    CHECK((coarse.jacobian - halved.jacobian).norm() <= 1e-11 * coarse.jacobian.norm());
    REQUIRE(coarse.switch_times_s.size() == halved.switch_times_s.size());
    for (std::size_t k = 0; k < coarse.switch_times_s.size(); ++k)
      CHECK(std::abs(coarse.switch_times_s[k] - halved.switch_times_s[k]) <= 1e-9);
  }
}

TEST_CASE("semi-analytic structured map equals the Odeint one", "[numeric][shooting][quadrature][multi_arc]") {
  const auto problem = test::thesis_rendezvous(1e-4, true);
  const auto r = solve(problem, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  const shooting_problem sh(problem, odeint_reference());
  const vecx u = perturbed(sh.unknowns_from_costates({r.lambda0, r.lambda_m0}), 1e-3);
  const auto semi = sh.evaluate_structured(u, r.thrust_on_at_start, r.switch_times_s, true);
  const auto ode = sh.evaluate_structured_integrated(u, r.thrust_on_at_start, r.switch_times_s, true);
  REQUIRE(semi.terminal.ok);
  REQUIRE(ode.terminal.ok);
  // Tolerances as in the unstructured comparison above.
  CHECK((semi.terminal.residual - ode.terminal.residual).lpNorm<Eigen::Infinity>() <= 1e-7);
  CHECK((semi.terminal.jacobian - ode.terminal.jacobian).norm() <= 1e-7 * ode.terminal.jacobian.norm());
  REQUIRE(semi.switching.size() == ode.switching.size());
  for (std::size_t k = 0; k < semi.switching.size(); ++k) {
    CHECK(std::abs(semi.switching[k] - ode.switching[k]) <= 1e-12);
    CHECK(std::abs(semi.switching_rate[k] - ode.switching_rate[k]) <= 1e-9 * std::abs(ode.switching_rate[k]));
  }
  CHECK((semi.switching_jacobian - ode.switching_jacobian).norm() <= 1e-7 * ode.switching_jacobian.norm());
}

TEST_CASE("cross-check: the thesis cases and the smoke sweep flown through Odeint", "[crosscheck]") {
  for (const char* name : {"case-a-rephasing-750km", "case-b-planar-12.7", "case-b-planar-25.4", "case-b-planar-31.8",
                           "case-c-3d-12.7", "case-c-3d-25.4", "case-c-3d-50.9"}) {
    const case_config config = load_case_config(source_dir + "/configs/" + name + ".yaml");
    check_flown_through_odeint(config.problem, solve(config.problem, config.solver), name);
  }
  const sweep_definition smoke_file = load_sweep_file(source_dir + "/sweeps/smoke.yaml");
  const sweep_expander smoke(smoke_file);  // holds a reference to the definition
  for (std::int64_t id = 0; id < 6; ++id) {
    const case_config point = smoke.point_config(id);
    const solve_result r = solve(point.problem, point.solver);
    if (r.status == solve_status::infeasible) continue;
    check_flown_through_odeint(point.problem, r, "smoke point " + std::to_string(id));
  }
}

TEST_CASE("cross-check: 200 random problems flown through Odeint", "[crosscheck]") {
  // Thrust up to 100 times the minimum: the cross-check is about the map, not the solver
  // (roeopt_bench_random covers up to 1000). Singular transfers among them (problem 85)
  // are flown along their schedule.
  std::mt19937 rng(7);
  int converged = 0;
  double worst_error_share = 0;
  for (int k = 0; k < 200; ++k) {
    test::random_problem drawn = test::draw_random_problem(rng, 2);
    transfer_problem& p = drawn.problem;
    const solve_result at_1mN = solve(p, solver_options{});
    // The minimum thrust's bracket holds it on every problem. Its upper end was at most
    // 4.6e-8 of the thrust above the estimate over these 200 (the constructed control's
    // correction beta, left by the minimiser's Newton tolerance): 1e-7. Its lower end,
    // proven on the exact integral, lies below the estimate (the fixed point on the
    // reach quadrature's Simpson nodes) by Simpson's error: at most 1.3e-6 of the
    // thrust (problem 192), 2e-6 allowed.
    const auto [lo, hi] = at_1mN.min_thrust_bracket_N;
    CHECK(lo <= at_1mN.min_thrust_N);
    CHECK(at_1mN.min_thrust_N <= hi);
    INFO("problem " << k << ": lo " << (at_1mN.min_thrust_N - lo) / at_1mN.min_thrust_N << " below, hi "
                    << (hi - at_1mN.min_thrust_N) / at_1mN.min_thrust_N << " above the estimate (relative)");
    CHECK(hi - at_1mN.min_thrust_N <= 1e-7 * at_1mN.min_thrust_N);
    CHECK(at_1mN.min_thrust_N - lo <= 2e-6 * at_1mN.min_thrust_N);
    p.thrust_N = at_1mN.min_thrust_N * drawn.thrust_ratio;
    const solve_result r = solve(p, solver_options{});
    // Never negative, by construction of the gap's integral.
    if (std::isfinite(r.optimality_gap)) CHECK(r.optimality_gap >= 0);
    if (r.status != solve_status::converged) continue;
    ++converged;
    // The proven quadrature error bound subtracted from the dual bound: it
    // costs the certificate little: measured at most 1.8e-8 of delta-v over these 200
    // (most below 1e-10), against the 1e-3 the gap is accepted at; 1e-6.
    CHECK(r.dual_bound_error_mps >= 0);
    CHECK(r.dual_bound_error_mps <= 1e-6 * r.delta_v_mps);
    worst_error_share = std::max(worst_error_share, r.dual_bound_error_mps / r.delta_v_mps);
    check_flown_through_odeint(p, r, "random problem " + std::to_string(k), false);
  }
  // Almost all converge (roeopt_bench_random: 0-3 failures in 200 at up to 1000 Tmin).
  CHECK(converged >= 190);
  WARN("largest quadrature error bound subtracted from a dual bound: " << worst_error_share << " of delta-v");
}
