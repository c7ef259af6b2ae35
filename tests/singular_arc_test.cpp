// Singular transfers (solve/singular_arc.hpp): the impulsive dual's primer has constant
// magnitude, S = 0 throughout, and the answer is a schedule along the primer. Before
// this path these problems failed every route (10 of roeopt_bench_random's 400).
#include <catch2/catch.hpp>

#include <iomanip>
#include <random>

#include "ocp/shooting.hpp"
#include "random_problems.hpp"
#include "solve/convex_dual.hpp"
#include "solve/impulsive.hpp"
#include "solve/singular_arc.hpp"
#include "solve/solver.hpp"
#include "test_problems.hpp"

using namespace roeopt;

namespace {

// Problem `index` of roeopt_bench_random's seed, at its thrust ratio.
transfer_problem random_problem(unsigned seed, int index) {
  std::mt19937 rng(seed);
  test::random_problem drawn;
  for (int k = 0; k <= index; ++k) drawn = test::draw_random_problem(rng);
  transfer_problem p = drawn.problem;
  p.thrust_N = solve(p, solver_options{}).min_thrust_N * drawn.thrust_ratio;
  return p;
}

}  // namespace

TEST_CASE("a singular transfer is solved by its schedule, verified and certified", "[numeric][solver][singular]") {
  // Seed 2 #6: planar, 165 Tmin, nu along delta-a only (the along-track family); seed 2
  // #117: 3D, 22 Tmin, the eccentricity/inclination family (|nu_i|^2 = 3 |nu_e|^2).
  for (const auto& [seed, index] : {std::pair{2u, 6}, std::pair{2u, 117}}) {
    const transfer_problem p = random_problem(seed, index);
    INFO("seed " << seed << " #" << index);
    const shooting_problem shooting(p, integration_settings{});
    const impulsive_result impulses = solve_impulsive(p);
    REQUIRE(impulses.status == impulsive_status::converged);
    CHECK(primer_flatness(shooting, impulses.nu) <= singular_flatness_limit);
    CHECK(is_singular(shooting, impulses));

    const solve_result r = solve(p, solver_options{});
    INFO(r.message);
    REQUIRE(r.status == solve_status::converged);
    CHECK(r.path == solve_path::singular_arc);
    CHECK(r.singular_arc);
    CHECK(r.phases.singular_arc > 0);
    // Every schedule along the primer costs nu^T d: the impulsive optimum's delta-v, to
    // the impulsive solver's gap tolerance (1e-8) and the Newton tolerance on the target.
    CHECK(std::abs(r.delta_v_mps - impulses.delta_v_mps) <= 2e-8 * impulses.delta_v_mps);
    // The certificate proves it: the gap is the flown control's, bounded by the band's
    // allowance and the quadrature bound (1e-9 relative is 1000x above both, measured).
    CHECK(r.optimality_gap >= 0);
    CHECK(r.optimality_gap <= 1e-9);
    // dual_bound_mps certifies the requested target, which the flown transfer misses by up
    // to the Newton tolerance (terminal_error_m); a singular transfer's bound is tight (it
    // equals the delta-v), so it may exceed the flown delta-v by that miss's worth (the
    // miss over the required change) plus the certificate's rounding, an allowance rather
    // than a proof (method.md, step 6): seed 2 #117 exceeds by 2.3e-12 relative, its miss
    // worth 8e-13; 1e-11 is that rounding with a margin of 4. The flown transfer's own
    // bound is the gap above, >= 0.
    INFO(std::setprecision(17) << "bound " << r.dual_bound_mps << " delta-v " << r.delta_v_mps);
    CHECK(r.dual_bound_mps <= r.delta_v_mps * (1 + r.terminal_error_m / p.required_change().norm() + 1e-11));
    // S = 0 throughout, to the verification's limit.
    CHECK(std::abs(r.checks.min_switching_on_burn) <= 1e-8);
    CHECK(std::abs(r.checks.max_switching_on_coast) <= 1e-8);
    CHECK(verify_solution(p, solver_options{}, r).all_ok());
  }
}

TEST_CASE("a singular result's verification and samples follow its schedule", "[numeric][solver][singular]") {
  const transfer_problem p = random_problem(2, 6);
  const solver_options options;
  const solve_result r = solve(p, options);
  REQUIRE(r.status == solve_status::converged);
  REQUIRE(r.singular_arc);
  REQUIRE_FALSE(r.switch_times_s.empty());
  // One switch moved by 1 s: the schedule no longer reaches the target.
  solve_result moved = r;
  moved.switch_times_s.front() += 1.0;
  CHECK_FALSE(verify_solution(p, options, moved).terminal_ok);
  // The same costates read as a regular solution (thrust from the sign of S, which is
  // rounding noise): the verification must not pass it.
  solve_result regular = r;
  regular.singular_arc = false;
  CHECK_FALSE(verify_solution(p, options, regular).all_ok());
  // The sampled thrust flag is the schedule's, at the middle of every arc.
  const trajectory_samples samples = sample_trajectory(p, options, r, 4000);
  std::vector<double> ends = r.switch_times_s;
  ends.push_back(p.duration_s);
  double start = 0;
  bool on = r.thrust_on_at_start;
  int checked = 0;
  for (double end : ends) {
    const double mid = 0.5 * (start + end);
    for (std::size_t i = 0; i + 1 < samples.t_s.size(); ++i)
      if (samples.t_s[i] <= mid && mid < samples.t_s[i + 1] && samples.t_s[i] > start) {
        CHECK(samples.thrust_on[i] == (on ? 1 : 0));
        ++checked;
      }
    start = end;
    on = !on;
  }
  CHECK(checked > 0);
}

TEST_CASE("the singular test leaves regular transfers alone", "[numeric][solver][singular]") {
  // The thesis's rendezvous: its impulsive dual's primer peaks at isolated times.
  const transfer_problem p = test::thesis_rendezvous(1e-4, true);
  const shooting_problem shooting(p, integration_settings{});
  const impulsive_result impulses = solve_impulsive(p);
  REQUIRE(impulses.status == impulsive_status::converged);
  CHECK(primer_flatness(shooting, impulses.nu) > 1e-3);
  CHECK(!is_singular(shooting, impulses));
  const solve_result r = solve(p, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  CHECK_FALSE(r.singular_arc);
}

TEST_CASE("the certificate's pieces stay few on a flat primer", "[numeric][certificate][singular]") {
  // Without the hysteresis band, the roots of |M^T nu| = 1 of a flat primer are rounding
  // noise, and the certificate's root search did not return (seed 2 #6, found hanging).
  const transfer_problem p = random_problem(2, 6);
  const impulsive_result impulses = solve_impulsive(p);
  REQUIRE(impulses.status == impulsive_status::converged);
  const convex_companion companion(p, 360);
  const dual_lower_bound bound = companion.exact_value(impulses.nu.head(p.dimension), p.initial_accel_mps2());
  REQUIRE(std::isfinite(bound.value_mps));
  CHECK(bound.value_mps <= impulses.delta_v_mps * (1 + 1e-8));
  CHECK(bound.value_mps >= impulses.delta_v_mps * (1 - 1e-8));
  CHECK(bound.quadrature_error_mps <= 1e-9 * impulses.delta_v_mps);
}
