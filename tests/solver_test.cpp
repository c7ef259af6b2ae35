// Solutions against the optimality conditions (PMP), planar against 3D, the convex
// companion's bound and the minimum thrust.
#include <boost/numeric/odeint.hpp>
#include <catch2/catch.hpp>

#include "core/constants.hpp"
#include "ocp/shooting.hpp"
#include "solve/convex_dual.hpp"
#include "solve/solve_steps.hpp"
#include "solve/solver.hpp"
#include "random_problems.hpp"
#include "test_problems.hpp"

using namespace roeopt;

TEST_CASE("every converged solution passes the PMP checks", "[numeric][solver]") {
  for (bool three_d : {false, true}) {
    for (double accel : {1e-4, 2e-4, 4e-4}) {
      const auto problem = test::thesis_rendezvous(accel, three_d);
      const auto r = solve(problem, solver_options{});
      INFO("3d " << three_d << " accel " << accel << ": " << r.message);
      REQUIRE(r.status == solve_status::converged);
      CHECK(r.checks.all_ok());
      CHECK(r.terminal_error_m <= 1e-3);
      CHECK(r.checks.mass_costate_error <= 1e-9);
      CHECK(r.checks.min_switching_on_burn > 0);
      CHECK(r.checks.max_switching_on_coast < 0);
      CHECK(r.checks.max_primer_angle_rad < 1e-9);
      // The certified bound is below the cost, and the gap is at the level of the
      // propellant fraction (the relaxation uses T/mf for all t): < 1e-4.
      CHECK(r.dual_bound_mps <= r.delta_v_mps);
      CHECK(r.optimality_gap >= 0);
      CHECK(r.optimality_gap < 1e-4);
      // Bang-bang: an odd or even switch count consistent with the arcs.
      CHECK(r.burn_arcs >= 1);
      CHECK(std::is_sorted(r.switch_times_s.begin(), r.switch_times_s.end()));
    }
  }
}

TEST_CASE("verification can fail: impossible thresholds give status failed", "[numeric][solver]") {
  // Guard against checks that cannot fail: the same solve with a demand no solution
  // meets must come back failed, naming the check.
  const auto problem = test::thesis_rendezvous(1e-4, false);
  solver_options strict;
  strict.accept_optimality_gap = 1e-12;  // the gap is ~1e-5 by construction of the bound
  const auto r = solve(problem, strict);
  CHECK(r.status == solve_status::failed);
  CHECK(!r.checks.gap_ok);
  CHECK_THAT(r.message, Catch::Contains("optimality gap"));
  strict = {};
  strict.accept_primer_angle_rad = 1e-30;  // below rounding of any angle
  const auto r2 = solve(problem, strict);
  CHECK(r2.status == solve_status::failed);
  CHECK_THAT(r2.message, Catch::Contains("primer"));
}

TEST_CASE("planar case equals the 3D case with no out-of-plane change", "[numeric][solver]") {
  const auto planar = test::thesis_rendezvous(2e-4, false);
  auto embedded = planar;
  embedded.dimension = 6;
  const auto rp = solve(planar, solver_options{});
  const auto r3 = solve(embedded, solver_options{});
  REQUIRE(rp.status == solve_status::converged);
  REQUIRE(r3.status == solve_status::converged);
  // Both converge to 1e-5 m: the costs agree to ~1e-10 relative.
  CHECK(r3.delta_v_mps == Approx(rp.delta_v_mps).epsilon(1e-8));
  REQUIRE(r3.switch_times_s.size() == rp.switch_times_s.size());
  for (std::size_t i = 0; i < rp.switch_times_s.size(); ++i)
    CHECK(std::abs(r3.switch_times_s[i] - rp.switch_times_s[i]) < 1e-4);
  CHECK(std::abs(r3.lambda0(roe_ix)) + std::abs(r3.lambda0(roe_iy)) < 1e-9 * r3.lambda0.norm());
  CHECK(rp.min_thrust_N == Approx(r3.min_thrust_N).epsilon(1e-8));
}

TEST_CASE("minimum thrust is the reach limit: infeasible below, converged just above", "[numeric][solver]") {
  auto problem = test::thesis_rendezvous(1e-4, false);
  const auto r = solve(problem, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  const double tmin = r.min_thrust_N;
  const convex_companion companion(problem, 360);
  const auto reach = companion.minimum_thrust();
  // The mass loss raises the acceleration: the exact limit is below m0 umin.
  CHECK(reach.thrust_N < reach.constant_mass_thrust_N);
  CHECK(reach.thrust_N > 0.999 * reach.constant_mass_thrust_N);
  problem.thrust_N = 0.999 * tmin;
  const auto below = solve(problem, solver_options{});
  CHECK(below.status == solve_status::infeasible);
  CHECK(below.min_thrust_N == Approx(tmin).epsilon(1e-9));
  problem.thrust_N = 1.02 * tmin;
  const auto above = solve(problem, solver_options{});
  INFO(above.message);
  CHECK(above.status == solve_status::converged);
  // Near the limit the thrust is on almost all the time.
  CHECK(above.burn_time_s > 0.85 * problem.duration_s);
}

TEST_CASE("minimum thrust does not depend on a poor warm start", "[numeric][solver]") {
  // A neighbour's minimiser nearly orthogonal to this d, once scaled to nu^T d = 1, lies
  // far away; the minimum must still be the cold one (a wrong, too small minimum thrust
  // would send an infeasible point to the shooting).
  const auto problem = test::thesis_rephasing(0.0, 11200.0);
  const convex_companion companion(problem, 360);
  const auto cold = companion.minimum_thrust();
  REQUIRE(cold.ok);
  vecx far = cold.nu;
  vecx orthogonal = vecx::Zero(far.size());
  orthogonal(0) = 1.0;  // d = [0, 11200, 0, 0]: the da direction is orthogonal to it
  far += 1e6 * orthogonal.norm() * orthogonal / far.norm();
  const auto warm = companion.minimum_thrust(&far);
  REQUIRE(warm.ok);
  // Both minimise the same convex problem to its Newton tolerance: 1e-9 relative.
  CHECK(warm.thrust_N == Approx(cold.thrust_N).epsilon(1e-9));
}

TEST_CASE("free drift target: converged, zero delta-v, no burns", "[numeric][solver]") {
  auto problem = test::thesis_rephasing(0.0, 0.0);
  const auto r = solve(problem, solver_options{});
  CHECK(r.status == solve_status::converged);
  CHECK(r.delta_v_mps == 0.0);
  CHECK(r.burn_arcs == 0);
  CHECK(r.switch_times_s.empty());
  // da = 100 m drifts dlambda by -(3/2) n tf da = -6 pi da in two revolutions.
  problem = test::thesis_rephasing(100.0, -6 * constants::pi * 100.0);
  const auto drift = solve(problem, solver_options{});
  CHECK(drift.status == solve_status::converged);
  CHECK(drift.burn_arcs == 0);
}

TEST_CASE("warm start from the solution converges at once and agrees", "[numeric][solver]") {
  const auto problem = test::thesis_rendezvous(2e-4, true);
  const auto cold = solve(problem, solver_options{});
  REQUIRE(cold.status == solve_status::converged);
  const auto warm = solve(problem, solver_options{}, cold.as_guess());
  REQUIRE(warm.status == solve_status::converged);
  CHECK(warm.warm_started);
  CHECK(warm.iterations <= 1);
  CHECK(warm.delta_v_mps == Approx(cold.delta_v_mps).epsilon(1e-10));
  // A neighbour's guess (1 % more thrust) converges in a few iterations.
  auto neighbour = problem;
  neighbour.thrust_N *= 1.01;
  const auto next = solve(neighbour, solver_options{}, cold.as_guess());
  CHECK(next.status == solve_status::converged);
  CHECK(next.warm_started);
  CHECK(next.iterations <= 4);
}

TEST_CASE("cold and warm solves of one problem agree to 1e-9 in delta-v", "[numeric][solver]") {
  // Sweep rows (warm-started) must agree with single cold solves to 1e-9
  // relative. Newton alone stops anywhere below the 1e-5 m tolerance: without the chord
  // polish these two points differed by 2.5e-8 and 1.2e-8 (warm from the neighbour
  // 200 m lower in dlambda, as in sweeps/rephasing-map.yaml); with it, 3e-10 and 0.
  for (const auto& [delta_a, dlambda] : {std::pair{-90.0, 1400.0}, std::pair{-200.0, 4200.0}}) {
    const auto problem = test::thesis_rephasing(delta_a, dlambda);
    const auto cold = solve(problem, solver_options{});
    const auto neighbour = solve(test::thesis_rephasing(delta_a, dlambda - 200), solver_options{});
    REQUIRE(cold.status == solve_status::converged);
    REQUIRE(neighbour.status == solve_status::converged);
    const auto warm = solve(problem, solver_options{}, neighbour.as_guess());
    REQUIRE(warm.status == solve_status::converged);
    CHECK(warm.warm_started);
    CHECK(warm.delta_v_mps == Approx(cold.delta_v_mps).epsilon(1e-9));
  }
}
TEST_CASE("finite-difference Jacobian option converges to the same answer", "[numeric][solver]") {
  const auto problem = test::thesis_rendezvous(2e-4, false);
  solver_options fd;
  fd.jacobian = jacobian_method::finite_difference;
  const auto a = solve(problem, solver_options{});
  const auto b = solve(problem, fd);
  REQUIRE(a.status == solve_status::converged);
  REQUIRE(b.status == solve_status::converged);
  CHECK(b.delta_v_mps == Approx(a.delta_v_mps).epsilon(1e-9));
}

TEST_CASE("options validation names the field", "[unit][solver]") {
  solver_options o;
  o.step_fraction_k1 = 1.5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("solver.step_fraction_k1"));
  o = {};
  o.max_bisections = -1;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("solver.max_bisections"));
  o = {};
  o.position_tolerance_m = 1.0;  // looser than the acceptance threshold
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("solver.position_tolerance_m"));
  CHECK(solve_status_from_string("infeasible") == solve_status::infeasible);
  CHECK(!solve_status_from_string("nope"));
  for (auto m : {jacobian_method::variational, jacobian_method::finite_difference})
    CHECK(jacobian_method_from_string(to_string(m)) == m);
}

TEST_CASE("a burn about to vanish near the reach limit converges by a thrust ramp from above", "[numeric][solver]") {
  // da = -30 m, D = 11200 m of sweeps/rephasing-map.yaml: T = 1.05 Tmin, and the first
  // of three burns lasts 1.06 s (it vanishes just below this thrust). Every cold start
  // and the ramp from below failed ("no acceptable step"); the ramp down from 1.02 T
  // converges.
  const auto problem = test::thesis_rephasing(-30, 11200);
  const auto r = solve(problem, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  CHECK(r.checks.all_ok());
  REQUIRE(r.switch_times_s.size() == 6);
  CHECK(r.switch_times_s[1] - r.switch_times_s[0] < 2.0);
  CHECK(problem.thrust_N < 1.1 * r.min_thrust_N);
}

TEST_CASE("verification: a reported switch list missing a burn, or a wrong terminal error, fails",
          "[numeric][verification]") {
  // The verification must check its own propagation, not the reported values.
  const transfer_problem p = roeopt::test::thesis_rendezvous(1e-4, true);
  const solver_options options;
  const solve_result r = solve(p, options);
  REQUIRE(r.status == solve_status::converged);
  REQUIRE(r.switch_times_s.size() >= 4);
  CHECK(verify_solution(p, options, r).all_ok());
  // A burn left out of the report: its two switches removed. The samples' signs of S and
  // the crossing directions of the remaining switches are all consistent, so only the
  // verification propagation's own switch list can catch it.
  solve_result missing = r;
  missing.switch_times_s.erase(missing.switch_times_s.begin() + 1, missing.switch_times_s.begin() + 3);
  CHECK_FALSE(verify_solution(p, options, missing).switching_ok);
  // The costates nudged so that the propagation misses the target by metres, with the
  // reported terminal error left at its converged value: the terminal check is the
  // propagation's own.
  solve_result nudged = r;
  nudged.lambda0(roe_a) *= 1.0 + 1e-4;
  const verification_report v = verify_solution(p, options, nudged);
  CHECK(v.terminal_error_m > 1e-2);
  CHECK_FALSE(v.terminal_ok);
}

TEST_CASE("the optimality gap is never negative: near the free drift too", "[numeric][solver]") {
  // sweeps/rephasing-map.yaml's points whose gap was -1.6e-6, -1.2e-7 and -2e-8 when it
  // was taken as (delta-v - D(nu; d requested)) / delta-v: 1e-6 m short of the target,
  // nu^T (terminal error) is that much of a 4e-4 m/s delta-v. And one far from it.
  struct point {
    double delta_a_m, delta_dlambda_m;
  };
  for (const point pt : {point{180, -3400}, point{-150, 2800}, point{-170, 3200}, point{100, 1000}}) {
    auto problem = test::thesis_rephasing(pt.delta_a_m, pt.delta_dlambda_m);
    problem.mass_kg = 350;  // configs/rephasing-750km.yaml
    problem.exhaust_velocity_mps = 762.6568 * constants::g0;
    problem.thrust_N = 0.035;
    const auto r = solve(problem, solver_options{});
    INFO("da " << pt.delta_a_m << " D " << pt.delta_dlambda_m << ": " << r.message);
    REQUIRE(r.status == solve_status::converged);
    CHECK(r.optimality_gap >= 0);
    // The same gap the long way: delta-v - D(nu; d_flown), the target moved to where the
    // transfer lands. The two differ by nu^T (error of X(tf) from the shooting's own
    // quadrature, ~1e-9 m) ~ 5e-13 m/s, and by rounding of delta-v and D (1e-16 of
    // nu^T d ~ delta-v): 2e-12 m/s + 1e-9 of delta-v.
    const double umax = problem.thrust_N / r.final_mass_kg;
    const shooting_problem shooting(problem, integration_settings{});
    const vecx nu = (problem.exhaust_velocity_mps / r.final_mass_kg) *
                    (shooting.model().transition(problem.duration_s, 0.0).transpose().inverse() * r.lambda0)
                        .head(problem.dimension);
    auto flown = problem;
    flown.roe_final_m += r.terminal_error_vector_m;
    const double d_flown = convex_companion(flown, 360).exact_value(nu, umax).value_mps;
    CHECK(std::abs(r.optimality_gap * r.delta_v_mps - (r.delta_v_mps - d_flown)) <= 2e-12 + 1e-9 * r.delta_v_mps);
    // The bound's integral against an independent one: the trapezoid rule on 4e5 nodes
    // (0.03 s apart; its error, h^2/12 |f''| tf plus h |jump of f'| per kink, is below
    // 1e-12 of nu^T d here).
    const int nodes = 400000;
    const double h = problem.duration_s / nodes;
    double excess = 0;
    vec6 nu6 = vec6::Zero();
    nu6.head(problem.dimension) = nu;
    for (int j = 0; j <= nodes; ++j) {
      mat63 m = shooting.model().final_influence(h * j, problem.duration_s);
      m.bottomRows(2).setZero();
      m.rightCols(1).setZero();
      excess += (j == 0 || j == nodes ? 0.5 : 1.0) * h * std::max((m.transpose() * nu6).norm() - 1.0, 0.0);
    }
    const double requested = nu6.dot(problem.required_change()) - umax * excess;
    const double bound = convex_companion(problem, 360).exact_value(nu, umax).value_mps;
    CHECK(std::abs(bound - requested) <= 1e-9 * std::abs(nu6.dot(problem.required_change())));
  }
}

TEST_CASE("the minimum thrust's bracket holds it and decides feasibility", "[numeric][solver]") {
  for (bool three_d : {false, true}) {
    auto problem = test::thesis_rendezvous(1e-4, three_d);
    const auto r = solve(problem, solver_options{});
    REQUIRE(r.status == solve_status::converged);
    const auto [lo, hi] = r.min_thrust_bracket_N;
    INFO("3d " << three_d << ": [" << lo << ", " << hi << "] around " << r.min_thrust_N);
    REQUIRE(std::isfinite(lo));
    REQUIRE(std::isfinite(hi));
    CHECK(lo <= r.min_thrust_N);
    CHECK(r.min_thrust_N <= hi);
    // Measured 1.5e-9 to 5e-9 of the thrust: the dual's smoothing (1e-10) and Newton
    // tolerance on one side, the constructed control's correction on the other.
    CHECK(hi - lo < 1e-8 * r.min_thrust_N);
    // Inside the bracket the reach is undecided; just below it proven infeasible.
    problem.thrust_N = 0.5 * (lo + hi);
    const auto inside = solve(problem, solver_options{});
    CHECK(inside.status == solve_status::failed);
    CHECK(inside.termination == termination_type::reach_limit);
    problem.thrust_N = lo * (1 - 1e-12);
    CHECK(solve(problem, solver_options{}).status == solve_status::infeasible);
  }
}

namespace {

// The reach support h_nu(T) = integral_0^tf |M(t)^T nu| / (1 - T t / (c m0)) dt with M(t) =
// Phi(tf, t) B(t) of the model, integrated by Odeint (adaptive Dormand-Prince to 1e-14,
// dense steps of at most 1/64 revolution): no quadrature node, Gauss rule or error bound
// of the companion's.
double integrated_support(const transfer_problem& problem, const vecx& nu, double thrust_N) {
  namespace odeint = boost::numeric::odeint;
  const auto model = problem.planner();
  const double tf = problem.duration_s, m0 = problem.mass_kg, c = problem.exhaust_velocity_mps;
  const double revolution_s = constants::two_pi / model->mean_motion();
  double scale = 0;
  const auto integrand = [&](double t) {
    const mat63 m = model->transition(tf, t) * model->control_matrix(t);
    return (m.topRows(problem.dimension).transpose() * nu).norm() / (1 - thrust_N * t / (c * m0));
  };
  for (int k = 0; k <= 64; ++k) scale = std::max(scale, integrand(tf * k / 64));
  std::array<double, 1> y{0.0};
  odeint::integrate_adaptive(
      odeint::make_controlled(1e-14 * scale * revolution_s, 1e-14, odeint::runge_kutta_dopri5<std::array<double, 1>>()),
      [&](const std::array<double, 1>&, std::array<double, 1>& dy, double t) { dy[0] = integrand(t); }, y, 0.0, tf,
      revolution_s / 64);
  return y[0];
}

}  // namespace

TEST_CASE("every thrust below the minimum thrust's lower end is infeasible, by an integrated support function",
          "[numeric][solver]") {
  // Weak duality, independently of the companion's quadrature: for nu with nu^T d = 1,
  // any control of thrust T (the mass never below the always-on one) reaches r d only
  // for r <= T h_nu(T) / m0, and T h_nu(T) increases with T; so lo h_nu(lo) <= m0 proves
  // every thrust below lo infeasible. h_nu here is integrated_support's (Odeint, 1e-14
  // relative), with the companion's own nu. The lower end is proven from the
  // certificate's Gauss pieces and their error bound; the fixed point on the reach
  // quadrature's Simpson nodes (min_thrust_N, the old lower end) errs by Simpson's
  // error, ~1e-9 relative, which has either sign.
  // The thesis rendezvous, planar and 3D, and random problems 20 and 192 of the
  // cross-check's draw (seed 7), whose |M^T nu| nearly vanishes somewhere: there its kink
  // costs Simpson ~1e-6, and the proven lower end lies that far below the estimate.
  std::vector<transfer_problem> problems{test::thesis_rendezvous(1e-4, false), test::thesis_rendezvous(1e-4, true)};
  std::mt19937 rng(7);
  for (int k = 0; k <= 192; ++k) {
    const test::random_problem drawn = test::draw_random_problem(rng, 2);
    if (k == 20 || k == 192) problems.push_back(drawn.problem);
  }
  for (std::size_t index = 0; index < problems.size(); ++index) {
    const auto& problem = problems[index];
    const bool three_d = problem.dimension == 6;
    const auto reach = convex_companion(problem, solver_options{}.dual_quadrature_nodes_per_rev).minimum_thrust();
    REQUIRE(reach.ok);
    const auto [lo, hi] = reach.bracket_N;
    REQUIRE(std::isfinite(lo));
    vec6 nu = vec6::Zero();
    nu.head(problem.dimension) = reach.nu / reach.nu.dot(problem.required_change().head(problem.dimension));
    const double m0 = problem.mass_kg;
    const double reached_at_lo = lo * integrated_support(problem, nu.head(problem.dimension), lo) / m0;
    const double reached_at_estimate =
        reach.thrust_N * integrated_support(problem, nu.head(problem.dimension), reach.thrust_N) / m0;
    INFO("problem " << index << ", 3d " << three_d << ": lo " << lo << " N, Simpson estimate " << reach.thrust_N
                    << " N, hi " << hi << " N; lo h(lo) / m0 - 1 = " << reached_at_lo - 1 << ", at the estimate "
                    << reached_at_estimate - 1);
    // Odeint's own error, 1e-14 relative per step over ~200 steps: 1e-12 of the integral
    // (measured: -2.9e-12 to -6.2e-12 on the four).
    CHECK(reached_at_lo <= 1 + 1e-12);
    // And lo is not far below: the error bound's slack, 1e-10 at most (6.2e-12 measured).
    CHECK(reached_at_lo >= 1 - 1e-10);
    // The Simpson fixed point, the lower end before, proves nothing here: its thrust
    // reaches beyond d on the exact integral (+1.3e-10 and +1.2e-10 on the thesis
    // rendezvous, +1.6e-7 and +1.3e-6 on the random ones).
    CHECK(reached_at_estimate > 1 + 1e-12);
    CHECK(lo < reach.thrust_N);
  }
}

TEST_CASE("the certified dual bound is below the delta-v of other flown transfers of the same problem",
          "[numeric][solver][certificate]") {
  // optimality_gap >= 0 holds by construction (the integral of a pointwise non-negative
  // function). This is the check that can fail: dual_bound_mps bounds every transfer of
  // this target whose acceleration stays below T / m(tf), so also each one flown at a
  // lower thrust T' (T' / m'(tf) < T / m(tf) for T' <= 0.999 T: the propellant is 1e-4
  // of the mass), each solved and verified by its own independent flight. The closest
  // (T' = 0.999 T) costs 2.5e-4 more than the optimum (measured): a bound too high by
  // more fails.
  for (bool three_d : {false, true}) {
    const auto problem = test::thesis_rendezvous(1e-4, three_d);
    const solver_options options;
    const auto r = solve(problem, options);
    REQUIRE(r.status == solve_status::converged);
    REQUIRE(r.checks.all_ok());
    for (const double factor : {0.999, 0.9, 0.6}) {
      auto lower = problem;
      lower.thrust_N = factor * problem.thrust_N;
      const auto other = solve(lower, options);
      INFO((three_d ? "3D" : "planar") << ": bound " << r.dual_bound_mps << " m/s at T, flown " << other.delta_v_mps
                                       << " m/s at " << factor << " T (optimum at T " << r.delta_v_mps << ")");
      REQUIRE(other.status == solve_status::converged);
      REQUIRE(other.checks.all_ok());
      CHECK(lower.thrust_N / other.final_mass_kg < problem.thrust_N / r.final_mass_kg);
      CHECK(r.dual_bound_mps <= other.delta_v_mps);
    }
  }
}

TEST_CASE("the smoothing homotopy stops at its work budget", "[numeric][solver]") {
  // A point of sweeps/rephasing-map.yaml near the free drift (da = -50 m, D = 1000 m,
  // 0.035 N, far above the minimum thrust) that the smoothing homotopy solves from the
  // companion's costates. solve() now reaches it first through the impulsive seed, so the
  // homotopy is run here directly, as the rescue chain runs it (solve/rescues.cpp).
  auto problem = test::thesis_rephasing(-50, 1000);
  problem.mass_kg = 350;
  problem.exhaust_velocity_mps = 762.6568 * constants::g0;
  problem.thrust_N = 0.035;
  const solver_options options;
  const shooting_problem shooting(problem, solve_steps::integration_from(options));
  const convex_companion companion(problem, options.dual_quadrature_nodes_per_rev);
  const auto dual =
      companion.maximize(problem.initial_accel_mps2(), options.dual_smoothing_start, options.dual_smoothing_end);
  REQUIRE(dual.ok);
  const shooting_costates start = solve_steps::costates_from_dual(problem, companion, dual.nu);
  int full_iterations = 0;
  const auto rescued = solve_steps::smoothing_rescue(shooting, options, start, full_iterations);
  REQUIRE(rescued.has_value());
  REQUIRE(rescued->converged());
  // With a budget of 1000 variational steps (a few evaluations of the smoothed map) the
  // homotopy stops early: it does not produce the answer, and spends fewer iterations.
  solver_options starved = options;
  starved.smoothing_work_limit = 1000;
  int starved_iterations = 0;
  const auto stopped = solve_steps::smoothing_rescue(shooting, starved, start, starved_iterations);
  CHECK_FALSE((stopped.has_value() && stopped->converged()));
  CHECK(starved_iterations < full_iterations);
}
