// The penumbra's product quadrature in the semi-analytic shooting map (model.md sec. 5,
// "Penumbrae"; shooting_detail::penumbra_spans): its weights against the integral of nu
// and against an independent 64-point quadrature of nu l_j, and the map with it against
// the map integrating each partial piece as its own panel (the independent, older path:
// integration_settings::penumbra_product_quadrature false) on case B's shadow at several
// RAANs, among them ones where the shadow clips a burn. Its Jacobian against central
// finite differences is eclipse_solve_test.cpp's (RAAN 120 and 150).
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "core/constants.hpp"
#include "core/gauss_legendre.hpp"
#include "io/case_config.hpp"
#include "ocp/legendre_fit.hpp"
#include "ocp/shooting.hpp"
#include "ocp/shooting_detail.hpp"
#include "solve/solver.hpp"
#include "eclipse_cases.hpp"

using namespace roeopt;
using namespace roeopt::shooting_detail;

namespace {

case_config case_b(double raan_deg, double accel) { return test::case_b_eclipse(raan_deg, accel); }

// The Lagrange basis l_j of the 8 Gauss nodes at x in [-1, 1].
double lagrange(std::size_t j, double x) {
  double v = 1;
  for (std::size_t m = 0; m < gauss_nodes.size(); ++m)
    if (m != j) v *= (x - gauss_nodes[m]) / (gauss_nodes[j] - gauss_nodes[m]);
  return v;
}

// integral of nu l_j over [t1, upper] of a span panel [t1, t2]: `parts` equal
// sub-intervals of each piece's part, 8 Gauss points each, l_j as the product formula
// (independent of the weights' Legendre moments and coefficient table). With parts = 1
// the rule's points are the weights' own, where nu is clamped to [0, 1] as the per-piece
// quadrature has it.
// The series of a partial piece at t without the clamp to [0, 1].
double series(const thrust_availability::piece& p, double t_s) {
  if (p.kind != thrust_availability::level::partial) return p.value(t_s);
  return p.series(t_s);
}

double reference_weight(const thrust_availability& nu, double n, const span_panel& s, double upper, std::size_t j,
                        int parts, bool clamped = true) {
  const double half = 0.5 * (s.t2 - s.t1), mid = 0.5 * (s.t1 + s.t2);
  double sum = 0;
  for (const auto& p : nu.pieces()) {
    const double a = std::max(s.t1, n * p.t0_s), b = std::min(upper, n * p.t1_s);
    if (!(b > a)) continue;
    for (int i = 0; i < parts; ++i) {
      const double lo = i == 0 ? a : a + (b - a) * i / parts, hi = i + 1 == parts ? b : a + (b - a) * (i + 1) / parts;
      for (std::size_t m = 0; m < gauss_nodes.size(); ++m) {
        const double tau = 0.5 * (lo + hi) + 0.5 * (hi - lo) * gauss_nodes[m];
        const double v = clamped ? p.value(tau / n) : series(p, tau / n);
        sum += 0.5 * (hi - lo) * gauss_weights[m] * v * lagrange(j, (tau - mid) / half);
      }
    }
  }
  return sum;
}

integration_settings per_piece() {
  integration_settings s;
  s.penumbra_product_quadrature = false;
  return s;
}

}  // namespace

TEST_CASE("penumbra spans: product weights integrate nu l_j exactly; a wrong weight is seen",
          "[product_quadrature][eclipse]") {
  const case_config c = case_b(120, 1e-4);
  REQUIRE(c.problem.thrust_restricted());
  const shooting_problem sh(c.problem, integration_settings{});
  const planner_model& model = sh.model();
  const double n = model.mean_motion();
  const availability_view view(c.problem, n);
  const double tau_f = n * c.problem.duration_s;
  const auto grid = make_panel_grid(model, c.problem, tau_f, constants::two_pi / 32, view.edges_tau);
  const auto spans = make_penumbra_spans(model, view, grid);
  REQUIRE(spans);
  // Case B at RAAN 120 crosses the shadow twice a revolution (4 penumbrae), each of ~10
  // partial pieces: at least 4 span panels, each over at least 2 pieces.
  REQUIRE(spans->panels.size() >= 4);
  const thrust_availability& nu = *c.problem.availability;
  for (const span_panel& s : spans->panels) {
    CHECK(s.fine_end >= s.fine_begin + 2);
    CHECK(grid->bounds[s.fine_begin] == s.t1);
    CHECK(grid->bounds[s.fine_end] == s.t2);
    for (std::size_t q = 0; q < 4; ++q) {
      const double upper = s.checks[q + 1].tau;
      // sum_j l_j = 1: the weights sum to the integral of nu (its series' closed form);
      // they differ by the clamp to [0, 1] at the rule's nodes, as below (5e-9 of the
      // panel), and a sum off by a weight's deliberate 1e-8 of the panel fails.
      double sum = 0;
      for (double w : s.weights[q]) sum += w;
      const double integral = n * nu.integral(s.t1 / n, upper / n);
      CHECK(std::abs(sum - integral) <= 5e-9 * (s.t2 - s.t1));
      CHECK_FALSE(std::abs(sum + 1e-8 * (s.t2 - s.t1) - integral) <= 5e-9 * (s.t2 - s.t1));
      CHECK(s.used_to[q] == integral);
      // Each weight against the same rule with l_j as a product: rounding of ~100 terms
      // of size 1e-3 (1e-14 of the panel's length covers it; measured 7e-17). The rule
      // is exact for the series times l_j (degree 14 on a piece): against a composite
      // rule of 64 sub-intervals a piece, both on the unclamped series, 1e-12 of the
      // panel (rounding of 512 terms a piece; measured 1.5e-13). Against that composite
      // rule on the clamped nu, which is not a polynomial where the series leaves [0, 1]
      // (by at most its 1e-6 fit error, next to the umbra), the weights differ by the
      // clamp as the per-piece quadrature sees it at its nodes: measured 1.2e-9 of the
      // panel, hence 5e-9. A weight off by 1e-8 of the panel (the deliberately wrong one
      // below) fails the first and the last.
      for (std::size_t j = 0; j < 8; ++j) {
        const double same_points = reference_weight(nu, n, s, upper, j, 1);
        const double composite = reference_weight(nu, n, s, upper, j, 64);
        const double h = s.t2 - s.t1;
        INFO("span [" << s.t1 << ", " << s.t2 << "] quarter " << q + 1 << " node " << j << ": weight "
                      << s.weights[q][j] << ", off the same points by " << (s.weights[q][j] - same_points) / h
                      << " and the composite rule by " << (s.weights[q][j] - composite) / h << " of the panel");
        CHECK(std::abs(s.weights[q][j] - same_points) <= 1e-14 * h);
        CHECK(std::abs(reference_weight(nu, n, s, upper, j, 1, false) -
                       reference_weight(nu, n, s, upper, j, 64, false)) <= 1e-12 * h);
        CHECK(std::abs(s.weights[q][j] - composite) <= 5e-9 * h);
        const double wrong = s.weights[q][j] + 1e-8 * h;
        CHECK_FALSE(std::abs(wrong - same_points) <= 1e-14 * h);
        CHECK_FALSE(std::abs(wrong - composite) <= 5e-9 * h);
      }
    }
  }
}

TEST_CASE("penumbra spans: the map with product weights equals the per-piece map", "[product_quadrature][eclipse]") {
  // RAAN 0 (penumbrae in coasts), 60 and 120 (near the shadow's onsets on the burns:
  // README, "Eclipses"), 150 (burns clipped by the shadow), at both thrusts.
  int clipped = 0, differing = 0;
  for (const double accel : {1e-4, 2e-4}) {
    for (const double raan : {0.0, 60.0, 120.0, 150.0}) {
      const case_config c = case_b(raan, accel);
      INFO("accel " << accel << " raan " << raan);
      const auto r = solve(c.problem, solver_options{});
      REQUIRE(r.status == solve_status::converged);
      const shooting_problem fast(c.problem, integration_settings{}), slow(c.problem, per_piece());
      const vecx solution = fast.unknowns_from_costates({r.lambda0, r.lambda_m0});
      // A burn the shadow clips: thrust on (S > 0) where nu < 1 at some point.
      {
        const auto ev = slow.evaluate(solution, false);
        REQUIRE(ev.ok);
        bool on = ev.thrust_on_at_start;
        double start = 0;
        std::vector<std::array<double, 2>> arcs;
        for (double t : ev.switch_times_s) {
          if (on) arcs.push_back({start, t});
          on = !on;
          start = t;
        }
        if (on) arcs.push_back({start, c.problem.duration_s});
        const auto lit = c.problem.availability->clip(arcs);
        double burn = 0, lit_burn = 0;
        for (const auto& a : arcs) burn += a[1] - a[0];
        for (const auto& a : lit) lit_burn += a[1] - a[0];
        if (lit_burn < burn - 1e-6) ++clipped;
      }
      // The solution and points about it (Newton's iterates are such points).
      for (const double offset : {0.0, 1e-4, -3e-4}) {
        vecx u = solution;
        for (int i = 0; i < u.size(); ++i) u(i) *= 1.0 + offset * (1 + 0.37 * i);
        INFO("offset " << offset);
        const auto a = fast.evaluate(u, true), b = slow.evaluate(u, true);
        REQUIRE(a.ok);
        REQUIRE(b.ok);
        REQUIRE(a.switch_times_s.size() == b.switch_times_s.size());
        // The switches are located on S by either path: S differs by the interpolation
        // error of the smooth factor over a penumbra, ~(h/2)^8/8! (1e-23) of it, and by
        // rounding; 1e-9 s is far below the 1 ms the shadow's own edges are found to.
        for (std::size_t i = 0; i < a.switch_times_s.size(); ++i)
          CHECK(std::abs(a.switch_times_s[i] - b.switch_times_s[i]) <= 1e-9);
        // Residual: ROE rows in m, 2e-10 m of a 10-km transfer (rounding of the sums of
        // a, ~1e-15 of it: measured up to 3e-11 m); the lambda_m row dimensionless, 1e-14
        // (measured 2.2e-16).
        CHECK((a.residual - b.residual).head(4).cwiseAbs().maxCoeff() <= 2e-10);
        CHECK(std::abs(a.residual(4) - b.residual(4)) <= 1e-14);
        // The whole Jacobian: 1e-12 of its norm (rounding of the product sums against the
        // per-piece sums, and the interpolation error above; measured up to 9e-15).
        CHECK((a.jacobian - b.jacobian).norm() <= 1e-12 * b.jacobian.norm());
        if (a.residual != b.residual || a.jacobian != b.jacobian) ++differing;
        CHECK(a.burn_time_s == Approx(b.burn_time_s).epsilon(1e-12));
      }
      // The solution of the product map is one of the per-piece map: its residual there is
      // within Newton's tolerance (1e-5 m on the ROE, solver_options).
      const auto at_solution = slow.evaluate(solution, false);
      REQUIRE(at_solution.ok);
      CHECK(at_solution.residual.head(4).cwiseAbs().maxCoeff() <= 1e-5);
    }
  }
  // At least one of the cases has a burn the shadow clips (measured: RAAN 120 and 150).
  CHECK(clipped >= 1);
  // And the product path was taken (the two maps are not the same doubles): measured on
  // 21 of the 24 evaluations (at 2e-4 m/s^2, RAAN 60, no burn crosses a penumbra).
  CHECK(differing >= 12);
}

TEST_CASE("penumbra spans: the structured map with product weights equals the per-piece one",
          "[product_quadrature][eclipse][multi_arc]") {
  // The multiple-arc Newton's map (prescribed switch times): its switch-time columns come
  // from the mass partials, which the span panels integrate with the same weights.
  int differing = 0;
  for (const double accel : {1e-4, 2e-4}) {
    for (const double raan : {0.0, 120.0, 150.0}) {
      const case_config c = case_b(raan, accel);
      INFO("accel " << accel << " raan " << raan);
      const auto r = solve(c.problem, solver_options{});
      REQUIRE(r.status == solve_status::converged);
      const shooting_problem fast(c.problem, integration_settings{}), slow(c.problem, per_piece());
      vecx u = fast.unknowns_from_costates({r.lambda0, r.lambda_m0});
      const auto located = slow.evaluate(u, false);
      REQUIRE(located.ok);
      for (int i = 0; i < u.size(); ++i) u(i) *= 1.0 + 1e-4 * (1 + 0.37 * i);
      const auto a = fast.evaluate_structured(u, located.thrust_on_at_start, located.switch_times_s, true);
      const auto b = slow.evaluate_structured(u, located.thrust_on_at_start, located.switch_times_s, true);
      REQUIRE(a.terminal.ok);
      REQUIRE(b.terminal.ok);
      // Tolerances as for evaluate() above (rounding of the sums: measured up to 1.4e-11
      // m and 1.1e-15 of the norms); S at the switches is |q| / m~ - lambda_m, of order
      // one (measured 2.2e-16).
      CHECK((a.terminal.residual - b.terminal.residual).head(4).cwiseAbs().maxCoeff() <= 2e-10);
      CHECK(std::abs(a.terminal.residual(4) - b.terminal.residual(4)) <= 1e-14);
      CHECK((a.terminal.jacobian - b.terminal.jacobian).norm() <= 1e-12 * b.terminal.jacobian.norm());
      for (std::size_t i = 0; i < a.switching.size(); ++i) CHECK(std::abs(a.switching[i] - b.switching[i]) <= 1e-14);
      CHECK((a.switching_jacobian - b.switching_jacobian).norm() <= 1e-12 * b.switching_jacobian.norm());
      CHECK((a.terminal_time_jacobian - b.terminal_time_jacobian).norm() <= 1e-12 * b.terminal_time_jacobian.norm());
      CHECK((a.switching_time_jacobian - b.switching_time_jacobian).norm() <= 1e-12 * b.switching_time_jacobian.norm());
      if (a.terminal.residual != b.terminal.residual || a.terminal_time_jacobian != b.terminal_time_jacobian)
        ++differing;
    }
  }
  // The product path was taken (the maps are not the same doubles; measured: 6 of 6).
  CHECK(differing >= 3);
}
