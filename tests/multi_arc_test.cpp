// The rescue near the free drift (solve/multi_arc.hpp): the smoothed and the
// structured propagations against finite differences and against evaluate(), the
// event location at a hump of |q| next to a dip, and the solves it makes converge.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/constants.hpp"
#include "ocp/shooting.hpp"
#include "solve/multi_arc.hpp"
#include "solve/solver.hpp"
#include "test_problems.hpp"

using namespace roeopt;

namespace {

matx central_differences(const vecx& u, const std::function<vecx(const vecx&)>& f, double relative_step) {
  const vecx f0 = f(u);
  matx j(f0.size(), u.size());
  for (int c = 0; c < u.size(); ++c) {
    // The unknowns are of order one (w is scaled so that |q| ~ 1), so the step does not
    // shrink with a small entry: a step of 1e-5 times w_iy = -0.0067 (7e-8) left a
    // column 0.06 off from integration noise alone at width 1e-4 (measured), 1e-3
    // with the floor 0.1.
    const double h = relative_step * std::max(std::abs(u(c)), 0.1);
    vecx up = u, um = u;
    up(c) += h;
    um(c) -= h;
    j.col(c) = (f(up) - f(um)) / (2 * h);
  }
  return j;
}

// The optimum of da = 0, D = 11.5 m at 750 km and 0.035 N (2500 times the minimum
// thrust), as solved by roeopt at commit time; only an input here: a primer whose |q|
// has a dip 7 s and a hump 18.5 s from either end, both within 1e-8 of lambda_m.
shooting_costates near_drift_costates() {
  shooting_costates c;
  c.lambda0 << -2.4538060097517747e-05, 2.6035690389200964e-06, 1.6209667880276436e-16, -3.9050830459856595e-06, 0, 0;
  c.lambda_m0 = 0.9999999144541565;
  return c;
}

}  // namespace

TEST_CASE("smoothed shooting: the Jacobian with the throttle's sigma' terms matches finite differences",
          "[numeric][multi_arc]") {
  const auto problem = test::thesis_rendezvous(1e-4, true);
  const auto r = solve(problem, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  // Tolerance 1e-13: at width 1e-4 the throttle's transitions leave integration noise
  // of ~1e-9 m at 1e-11, 1e-3 of a column after a 1e-6 step; at 1e-13 the differences
  // agree with the variational columns to 6 digits (measured).
  integration_settings tight;
  tight.rel_tol = tight.abs_tol = 1e-13;
  const shooting_problem sh(problem, tight);
  const vecx u = sh.unknowns_from_costates({r.lambda0, r.lambda_m0});
  for (double width : {1e-2, 1e-4}) {
    const auto ev = sh.evaluate_smoothed(u, width, true);
    REQUIRE(ev.ok);
    const matx fd = central_differences(
        u, [&](const vecx& x) { return sh.evaluate_smoothed(x, width, false).residual; }, 1e-5);
    // As for evaluate() (shooting_test.cpp): with a 1e-5 step, truncation and the
    // integration noise over the step stay below 1e-5 of a column, plus a floor that does
    // not scale with the column (1e-8 of the whole Jacobian, for the small out-of-plane
    // column w_iy). Without the sigma' terms a column is wrong by O(1) (the
    // lambda_m0 column acts only through the throttle).
    for (int c = 0; c < fd.cols(); ++c) {
      INFO("width " << width << " column " << c);
      CHECK((ev.jacobian.col(c) - fd.col(c)).norm() <= 1e-5 * fd.col(c).norm() + 1e-8 * fd.norm());
    }
  }
}

TEST_CASE("structured propagation: reproduces evaluate() on its own switches, Jacobians match differences",
          "[numeric][multi_arc]") {
  const auto problem = test::thesis_rendezvous(1e-4, false);
  const auto r = solve(problem, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  const shooting_problem sh(problem, integration_settings{});
  vecx u = sh.unknowns_from_costates({r.lambda0, r.lambda_m0});
  u(0) *= 1.0 + 1e-4;  // off the optimum, so that residuals are not zero
  const auto located = sh.evaluate(u, false);
  REQUIRE(located.switch_times_s.size() >= 4);
  const auto structured = sh.evaluate_structured(u, located.thrust_on_at_start, located.switch_times_s, true);
  REQUIRE(structured.terminal.ok);
  // Same trajectory: the integrations differ only in where steps fall (1e-11 tolerance
  // on states of ~10 km: 1e-6 m); c S at the located switches is zero to rounding.
  CHECK((structured.terminal.residual.head(4) - located.residual.head(4)).lpNorm<Eigen::Infinity>() < 1e-6);
  for (double s : structured.switching) CHECK(std::abs(s) < 1e-12);
  auto f = [&](const vecx& x) {
    const auto e = sh.evaluate_structured(x, located.thrust_on_at_start, located.switch_times_s, false);
    vecx out(x.size() + static_cast<int>(e.switching.size()));
    out.head(x.size()) = e.terminal.residual;
    for (std::size_t i = 0; i < e.switching.size(); ++i) out(x.size() + static_cast<int>(i)) = e.switching[i];
    return out;
  };
  const matx fd = central_differences(u, f, 1e-6);
  const int nu = static_cast<int>(u.size());
  for (int c = 0; c < nu; ++c) {
    INFO("column " << c);
    // The same 1e-5 as above (no switch jumps here: the times are fixed).
    CHECK((structured.terminal.jacobian.col(c) - fd.col(c).head(nu)).norm() <= 1e-5 * fd.col(c).head(nu).norm() + 1e-9);
    CHECK((structured.switching_jacobian.col(c) - fd.col(c).tail(fd.rows() - nu)).norm() <=
          1e-5 * fd.col(c).tail(fd.rows() - nu).norm() + 1e-12);
  }
}

TEST_CASE("event location finds a burn at a hump of |q| next to a dip within one quarter step",
          "[numeric][shooting][multi_arc]") {
  // Near tf the dip of |q| and the hump 11 s before it fall in one quarter of a step;
  // with |d|q|/dt| sampled at the quarter points only, the 2-s burn at the hump was
  // missed (4 switches instead of 6). The reference: sign changes of S on 0.05-s
  // samples over the first and last 40 s (the rest of the transfer is a coast).
  const auto problem = test::thesis_rephasing(0, 11.5);
  const shooting_problem sh(problem, integration_settings{});
  const shooting_costates c = near_drift_costates();
  std::vector<double> times;
  const double tf = problem.duration_s;
  for (double t = 0; t <= 40; t += 0.05) times.push_back(t);
  for (double t = tf - 40; t < tf; t += 0.05) times.push_back(t);
  const auto ev = sh.evaluate(sh.unknowns_from_costates(c), false, times);
  REQUIRE(ev.ok);
  int sign_changes = 0;
  for (std::size_t i = 1; i < ev.samples.size(); ++i) {
    const auto& a = ev.samples[i - 1];
    const auto& b = ev.samples[i];
    if (b.t_s - a.t_s > 1) continue;  // the gap between the two windows
    const double sa = sh.switching_function(c, a.t_s, a.mass_kg, a.lambda_m);
    const double sb = sh.switching_function(c, b.t_s, b.mass_kg, b.lambda_m);
    if ((sa > 0) != (sb > 0)) ++sign_changes;
  }
  CHECK(sign_changes == 6);
  CHECK(ev.switch_times_s.size() == 6);
}

TEST_CASE("near the free drift at 100-2500 times the minimum thrust the solve converges",
          "[numeric][solver][multi_arc]") {
  // Points of sweeps/rephasing-map.yaml that failed before the smoothing rescue:
  // D - D_free = -4.42 m (T = 2526 Tmin: burns of 0.4 and 0.8 s at either end) and
  // -84.96 m (T = 132 Tmin: a 1-s coast inside the first and the last burn).
  for (const auto& [delta_a, delta_dlambda] : std::vector<std::pair<double, double>>{{-170, 3200}, {-100, 1800}}) {
    INFO("da " << delta_a << " D " << delta_dlambda);
    const auto problem = test::thesis_rephasing(delta_a, delta_dlambda);
    const auto r = solve(problem, solver_options{});
    REQUIRE(r.status == solve_status::converged);
    CHECK(r.checks.all_ok());
    CHECK(r.switch_times_s.size() == 6);
    // The dual bound certifies delta-v to 1e-5 (measured gaps 6e-7 and 4e-6; all_ok
    // asks only 1e-3). The solution beats the pair of opposite tangential impulses at
    // t = 0 and tf (n |D - D_free| / (6 pi), 3.5e-4 more): splitting each end's burn in
    // two, 18 s apart, also corrects the eccentricity the finite burns leave.
    CHECK(r.optimality_gap < 1e-5);
    const double n = problem.chief.mean_motion_rad_s;
    const double residual_m = delta_dlambda + 6 * constants::pi * delta_a;
    CHECK(r.delta_v_mps < n * std::abs(residual_m) / (6 * constants::pi));
  }
}

TEST_CASE("a random 1.9-revolution case at 578 times the minimum thrust converges by an inserted burn",
          "[numeric][solver][multi_arc]") {
  // From a stress run of random problems (seed 1, case 0): the smoothed structure is
  // one burn at each end; its multiple-arc solution has S > 0 over 3400 s of the coast
  // between, the exact structure read off it fails, and a 1.5-s burn inserted at the
  // worst point of that coast converges (at t ~ 3909 s).
  transfer_problem p;
  p.chief = chief_orbit::from_semi_major_axis(7810694.361, 6.265497);
  p.mass_kg = 151.25;
  p.thrust_N = 2.50303552;
  p.exhaust_velocity_mps = 22536.5;
  p.duration_s = 13357.377799;
  p.dimension = 4;
  p.roe_initial_m << -224.178519, 871.078145, -373.452974, -113.094212, 0, 0;
  p.roe_final_m << -210.125047, 866.628861, -362.917947, -123.758937, 0, 0;
  const auto r = solve(p, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  CHECK(r.checks.all_ok());
  REQUIRE(r.switch_times_s.size() == 4);
  CHECK(r.switch_times_s[1] > 3000);  // the interior burn
  CHECK(r.switch_times_s[2] - r.switch_times_s[1] < 5);
}

TEST_CASE("structured propagation: the switch-time columns match central differences",
          "[numeric][multi_arc][operations]") {
  // The columns d residual / dt_i and d c S(t_j) / dt_i of evaluate_structured against
  // central differences in each switch time, off the optimum (u perturbed, the switches
  // moved off S = 0), planar and 3-D, and with a partial thrust availability over the
  // second switch (nu weighs the jump there).
  for (const bool three_d : {false, true})
    for (const bool partial : {false, true}) {
      transfer_problem problem = test::thesis_rendezvous(1e-4, three_d);
      const auto r = solve(problem, solver_options{});
      REQUIRE(r.status == solve_status::converged);
      REQUIRE(r.switch_times_s.size() >= 4);
      std::vector<double> times = r.switch_times_s;
      for (std::size_t i = 0; i < times.size(); ++i) times[i] += (i % 2 == 0 ? 7.0 : -5.0);
      if (partial) {
        // nu from 0.6 to 1 over 400 s around the second switch, full elsewhere.
        const double t0 = times[1] - 200, t1 = times[1] + 200;
        auto pieces =
            thrust_availability::fit_partial([&](double t) { return 0.6 + 0.4 * (t - t0) / (t1 - t0); }, t0, t1);
        pieces.insert(pieces.begin(), {0.0, t0, thrust_availability::level::full, {}});
        pieces.push_back({t1, problem.duration_s, thrust_availability::level::full, {}});
        problem.availability = std::make_shared<const thrust_availability>(problem.duration_s, pieces);
      }
      const shooting_problem sh(problem, integration_settings{});
      vecx u = sh.unknowns_from_costates({r.lambda0, r.lambda_m0});
      u(0) *= 1.0 + 1e-4;
      const auto e = sh.evaluate_structured(u, r.thrust_on_at_start, times, true);
      REQUIRE(e.terminal.ok);
      const int nu = static_cast<int>(u.size()), k = static_cast<int>(times.size());
      REQUIRE(e.terminal_time_jacobian.rows() == nu);
      REQUIRE(e.terminal_time_jacobian.cols() == k);
      REQUIRE(e.switching_time_jacobian.rows() == k);
      for (int i = 0; i < k; ++i) {
        const double h = 1e-2;  // s
        std::vector<double> plus = times, minus = times;
        plus[static_cast<std::size_t>(i)] += h;
        minus[static_cast<std::size_t>(i)] -= h;
        const auto ep = sh.evaluate_structured(u, r.thrust_on_at_start, plus, false);
        const auto em = sh.evaluate_structured(u, r.thrust_on_at_start, minus, false);
        REQUIRE(ep.terminal.ok);
        REQUIRE(em.terminal.ok);
        const vecx fd_terminal = (ep.terminal.residual - em.terminal.residual) / (2 * h);
        vecx fd_switching(k);
        for (int j = 0; j < k; ++j)
          fd_switching(j) =
              (ep.switching[static_cast<std::size_t>(j)] - em.switching[static_cast<std::size_t>(j)]) / (2 * h);
        const vecx exact_terminal = e.terminal_time_jacobian.col(i);
        const vecx exact_switching = e.switching_time_jacobian.col(i);
        INFO("3-D " << three_d << " partial " << partial << " switch " << i);
        INFO("terminal exact " << exact_terminal.transpose() << " fd " << fd_terminal.transpose());
        INFO("switching exact " << exact_switching.transpose() << " fd " << fd_switching.transpose());
        // Central differences at h = 0.01 s err by ~(h / 1000 s)^2 (the columns change over
        // the burns' thousand seconds) plus rounding, ~1e-11 of a column; measured at most
        // 3e-10. Without the mass partials (a later burn's thrust T / m changed by the
        // propellant the shift burns) the terminal columns are 1e-5 off: far outside 1e-8.
        CHECK((exact_terminal - fd_terminal).norm() <= 1e-8 * fd_terminal.norm());
        CHECK((exact_switching - fd_switching).norm() <= 1e-8 * fd_switching.norm());
      }
    }
}
