// The certificate's and the reach support's bound on a penumbra span (model.md sec. 6,
// eq. S1; penumbra_span_bounds in solve/gauss_error_bound.cpp) against a dense quadrature
// of the same integral, integral nu (s - 1), nu (1 - s) and nu s over each penumbra span of
// case B's conical shadow at several RAANs, with the converged costates scaled so that s
// is near 1 in the span's middle (both signs of s - 1 inside it): the bound is above it,
// and close; and without its second-order terms (remainder_scale 0: the Taylor
// remainder's bound and the norm's curvature) it falls below at some span, so the test
// can fail. And the certificate's D(nu) as a whole (convex_companion::exact_value)
// against a dense evaluation, with spans whole and with a root of s = 1 inside one; and
// the minimum thrust's proven lower end against a dense support function.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/gauss_legendre.hpp"
#include "io/case_config.hpp"
#include "ocp/shooting.hpp"
#include "solve/convex_dual.hpp"
#include "solve/gauss_error_bound.hpp"
#include "solve/solver.hpp"
#include "eclipse_cases.hpp"

using namespace roeopt;

namespace {

// Case B on an i = 98 deg chief, conical shadow, at 1e-4 m/s^2 (tests/eclipse_cases.hpp).
case_config case_b(double raan_deg) { return test::case_b_eclipse(raan_deg, 1e-4); }

// A partial piece's series at t, unclamped (the nu the bound is for).
double series(const thrust_availability::piece& p, double t_s) { return p.series(t_s); }

// integral of nu (s - 1), nu (1 - s) and nu s over [a, b]: each partial piece in 1024
// equal parts, 8 Gauss points each (about 80000 nodes a span), in long double.
std::array<double, 3> dense(const planner_model& model, const vec6& lambda, const thrust_availability& nu, double a,
                            double b) {
  long double above = 0, below = 0, whole = 0;
  constexpr int parts = 1024;
  for (const auto& p : nu.pieces()) {
    const double lo = std::max(a, p.t0_s), hi = std::min(b, p.t1_s);
    if (!(hi > lo) || p.kind != thrust_availability::level::partial) continue;
    for (int i = 0; i < parts; ++i) {
      const double x0 = lo + (hi - lo) * i / parts, x1 = i + 1 == parts ? hi : lo + (hi - lo) * (i + 1) / parts;
      for (std::size_t j = 0; j < gauss_nodes.size(); ++j) {
        const double t = 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * gauss_nodes[j];
        const long double w = 0.5L * (x1 - x0) * gauss_weights[j] * series(p, t);
        const long double s = (model.primer_map(t) * lambda).norm();
        above += w * (s - 1);
        below += w * (1 - s);
        whole += w * s;
      }
    }
  }
  return {static_cast<double>(above), static_cast<double>(below), static_cast<double>(whole)};
}

std::vector<std::array<double, 2>> spans_of(const thrust_availability& nu) {
  std::vector<std::array<double, 2>> spans;
  bool last = false;
  for (const auto& p : nu.pieces()) {
    const bool partial = p.kind == thrust_availability::level::partial;
    if (partial && last)
      spans.back()[1] = p.t1_s;
    else if (partial)
      spans.push_back({p.t0_s, p.t1_s});
    last = partial;
  }
  return spans;
}

}  // namespace

TEST_CASE(
    "penumbra spans: the certificate's moment bound is above a dense quadrature, and fails without its "
    "second-order terms",
    "[certificate][penumbra][eclipse]") {
  int spans_checked = 0, below_without_remainder = 0;
  double worst_slack = 0, worst_length = 0;  // (bound - dense) / the span's length, that length
  for (double raan : {0.0, 60.0, 120.0, 150.0}) {
    const case_config c = case_b(raan);
    REQUIRE(c.problem.thrust_restricted());
    const solve_result r = solve(c.problem, solver_options{});
    REQUIRE(r.status == solve_status::converged);
    const shooting_problem sh(c.problem, integration_settings{});
    const planner_model& model = sh.model();
    const thrust_availability& nu = *c.problem.availability;
    for (const auto& span : spans_of(nu)) {
      // A part of the span too (a piece the certificate splits at a flown switch).
      for (const std::array<double, 2> range :
           {span, std::array<double, 2>{span[0] + 0.3 * (span[1] - span[0]), span[1]}}) {
        const double mid = 0.5 * (range[0] + range[1]);
        const double s_mid = (model.primer_map(mid) * r.lambda0).norm();
        REQUIRE(s_mid > 0);
        for (double level : {0.9, 1.0, 1.1}) {
          const vec6 lambda = r.lambda0 * (level / s_mid);
          const std::array<double, 3> reference = dense(model, lambda, nu, range[0], range[1]);
          const double length = range[1] - range[0];
          for (int k = 0; k < 3; ++k) {
            const int sign = k == 0 ? 1 : k == 1 ? -1 : 0;
            const double bound = penumbra_span_bound(model, lambda, nu, range[0], range[1], sign);
            INFO("RAAN " << raan << ", span [" << range[0] << ", " << range[1] << "], level " << level << ", sign "
                         << sign << ": bound " << bound << ", dense " << reference[k]);
            CHECK(bound >= reference[k]);
            if ((bound - reference[k]) / length > worst_slack) {
              worst_slack = (bound - reference[k]) / length;
              worst_length = length;
            }
            if (penumbra_span_bound(model, lambda, nu, range[0], range[1], sign, 0.0) < reference[k])
              ++below_without_remainder;
            // The two-weight form with weights 1 and 2: the same bound, and twice it.
            const std::array<double, 2> both =
                penumbra_span_bounds(model, lambda, nu, range[0], range[1], sign, [](double, double) {
                  return std::array<double, 2>{1.0, 2.0};
                });
            CHECK(both[0] == bound);
            CHECK(both[1] >= 2 * reference[k]);
          }
          ++spans_checked;
        }
      }
    }
  }
  WARN("penumbra span bounds: " << spans_checked << " span cases, largest slack " << worst_slack
                                << " of the span's length (" << worst_length << " s); " << below_without_remainder
                                << " below the dense value without the second-order terms");
  CHECK(spans_checked >= 24);  // 4 RAANs, each with penumbra passes, 2 ranges, 3 levels
  // Tight: far below the per-cut bound's looseness it replaces (nu over-estimated by up to
  // nu_step = 0.05 on each cut, 0.05 |s - 1| of the span's length); the slack is the
  // second-order terms, 2 rho + (|p'| r)^2 / s_c (measured: 3.2e-4 at most).
  CHECK(worst_slack < 1e-3);
  // Without the second-order terms the bound is below the integral somewhere (s is convex
  // across the span: its linear part alone underestimates it): the check above can fail.
  CHECK(below_without_remainder > 0);
}

namespace {

// integral over [0, tf] of nu max(0, s - 1), s = |primer_map(t) lambda|: every piece where
// nu > 0 in cells of at most `cell_s`, 8 Gauss points each, in long double.
// With penumbra_only: over the partial pieces only, nu replaced by 1.
double dense_excess(const planner_model& model, const vec6& lambda, const thrust_availability& nu, double cell_s,
                    bool penumbra_only = false) {
  long double sum = 0;
  for (const auto& p : nu.pieces()) {
    if (p.kind == thrust_availability::level::none) continue;
    if (penumbra_only && p.kind != thrust_availability::level::partial) continue;
    const int cells = std::max(1, static_cast<int>(std::ceil((p.t1_s - p.t0_s) / cell_s)));
    for (int i = 0; i < cells; ++i) {
      const double x0 = p.t0_s + (p.t1_s - p.t0_s) * i / cells;
      const double x1 = i + 1 == cells ? p.t1_s : p.t0_s + (p.t1_s - p.t0_s) * (i + 1) / cells;
      for (std::size_t j = 0; j < gauss_nodes.size(); ++j) {
        const double t = 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * gauss_nodes[j];
        const double available = p.kind == thrust_availability::level::full || penumbra_only ? 1.0 : series(p, t);
        const long double s = (model.primer_map(t) * lambda).norm();
        sum += 0.5L * (x1 - x0) * gauss_weights[j] * available * std::max(s - 1.0L, 0.0L);
      }
    }
  }
  return static_cast<double>(sum);
}

}  // namespace

TEST_CASE(
    "penumbra spans: the certificate's D(nu) is below a dense evaluation, with spans whole and with a root of "
    "s = 1 inside one",
    "[certificate][penumbra][eclipse]") {
  // nu from the converged costates as the certificate forms it, and rescaled so that s = 1
  // in the middle of a penumbra span: a root of s = 1 inside it, where the certificate
  // takes nu's pieces and cuts (the per-cut path) instead of the span's moment bound.
  // The certificate's integral of nu max(0, s - 1), (nu^T d - D) / umax, must be above
  // the dense one: it is an upper bound. The dense one's own error is taken as twice its
  // change from cells of 0.1 s to 0.05 s (the kinks at the roots of s = 1, O(h^2)).
  int cases = 0;
  for (double raan : {0.0, 120.0}) {
    const case_config c = case_b(raan);
    const solve_result r = solve(c.problem, solver_options{});
    REQUIRE(r.status == solve_status::converged);
    const shooting_problem sh(c.problem, integration_settings{});
    const planner_model& model = sh.model();
    const thrust_availability& nu_t = *c.problem.availability;
    const convex_companion companion(c.problem, 360);
    const double tf = c.problem.duration_s, umax = c.problem.thrust_N / c.problem.mass_kg;
    const mat6 transition_t = model.transition(tf, 0.0).transpose();
    const vec6 nu_flown = (c.problem.exhaust_velocity_mps / r.final_mass_kg) * (transition_t.inverse() * r.lambda0);
    std::vector<double> scales{1.0};
    const auto spans = spans_of(nu_t);
    for (std::size_t k = 0; k < std::min<std::size_t>(spans.size(), 3); ++k) {
      const vec6 lambda = transition_t * nu_flown;
      scales.push_back(1.0 / (model.primer_map(0.5 * (spans[k][0] + spans[k][1])) * lambda).norm());
    }
    for (double scale : scales) {
      vec6 nu6 = vec6::Zero();
      nu6.head(c.problem.dimension) = (scale * nu_flown).head(c.problem.dimension);
      const vecx nu = nu6.head(c.problem.dimension);
      const dual_lower_bound bound = companion.exact_value(nu, umax);
      REQUIRE(std::isfinite(bound.value_mps));
      const double certified = (nu.dot(companion.required_change()) - bound.value_mps) / umax;
      const vec6 lambda = transition_t * nu6;
      const double fine = dense_excess(model, lambda, nu_t, 0.05), coarse = dense_excess(model, lambda, nu_t, 0.1);
      const double penumbra = dense_excess(model, lambda, nu_t, 0.05, true);
      INFO("RAAN " << raan << ", scale " << scale << ": certified " << certified << " s, dense " << fine
                   << " s (0.1-s cells " << coarse << "), the penumbra's max(0, s - 1) " << penumbra << " s");
      CHECK(std::abs(fine - coarse) <= 1e-6 * fine);  // the dense value converged
      CHECK(certified >= fine - 2 * std::abs(fine - coarse));
      // and close to it: the bound's slack is the penumbra's, the cuts' nu_step (nu
      // over-estimated by up to 0.05 on each cut next to a root of s = 1; twice that for
      // the pieces' Gauss bounds and the root ends' slivers) and the moments'
      // second-order terms elsewhere (1e-3 of the integral).
      CHECK(certified - fine <= 1e-3 * fine + 0.1 * penumbra);
      ++cases;
    }
  }
  CHECK(cases >= 6);
}

TEST_CASE(
    "penumbra spans: every thrust below the minimum thrust's lower end is infeasible in the shadow, by a dense "
    "support function",
    "[certificate][penumbra][eclipse]") {
  // Weak duality as in solver_test.cpp's test of the lower end, with the shadow: for nu
  // with nu^T d = 1 the reach at thrust T is at most T h(T) / m0, h(T) = integral nu(t)
  // |M^T nu| / (1 - (T / (c m0)) integral_0^t nu) dt, so lo h(lo) <= m0 proves every
  // thrust below lo infeasible. h here by 8-point Gauss on cells of at most 1 s of each of
  // nu's pieces (nu's series on the partial ones), in long double: |M^T nu| is smooth
  // where it does not vanish, so this is exact to ~1e-15 of h.
  for (double raan : {0.0, 120.0}) {
    const case_config c = case_b(raan);
    const transfer_problem& problem = c.problem;
    const auto reach = convex_companion(problem, solver_options{}.dual_quadrature_nodes_per_rev).minimum_thrust();
    REQUIRE(reach.ok);
    const double lo = reach.bracket_N[0];
    REQUIRE(std::isfinite(lo));
    const int dim = problem.dimension;
    const vecx nu = reach.nu / reach.nu.dot(problem.required_change().head(dim));
    const auto model = problem.planner();
    const thrust_availability& available = *problem.availability;
    const double tf = problem.duration_s, flow = lo / (problem.exhaust_velocity_mps * problem.mass_kg);
    long double h = 0;
    for (const auto& p : available.pieces()) {
      if (p.kind == thrust_availability::level::none) continue;
      const int cells = std::max(1, static_cast<int>(std::ceil(p.t1_s - p.t0_s)));
      for (int i = 0; i < cells; ++i) {
        const double x0 = p.t0_s + (p.t1_s - p.t0_s) * i / cells;
        const double x1 = i + 1 == cells ? p.t1_s : p.t0_s + (p.t1_s - p.t0_s) * (i + 1) / cells;
        for (std::size_t j = 0; j < gauss_nodes.size(); ++j) {
          const double t = 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * gauss_nodes[j];
          mat63 m = model->transition(tf, t) * model->control_matrix(t);
          if (dim == 4) m.col(2).setZero();  // the planar problem's in-plane thrust
          const double nu_t = p.kind == thrust_availability::level::full ? 1.0 : series(p, t);
          const double mass_ratio = 1 - flow * available.integral(0.0, t);
          h += 0.5L * (x1 - x0) * gauss_weights[j] * nu_t * (m.topRows(dim).transpose() * nu).norm() / mass_ratio;
        }
      }
    }
    const double reached_at_lo = lo * static_cast<double>(h) / problem.mass_kg;
    INFO("RAAN " << raan << ": lo " << lo << " N, estimate " << reach.thrust_N << " N, hi " << reach.bracket_N[1]
                 << " N; lo h(lo) / m0 - 1 = " << reached_at_lo - 1);
    // The dense quadrature's rounding and truncation: 1e-13 of h.
    CHECK(reached_at_lo <= 1 + 1e-13);
    // And lo is not far below: the span bounds' second-order terms and the full pieces'
    // Gauss error bounds (measured 6.5e-8 at RAAN 0, 1.4e-6 at RAAN 120; with nu's largest
    // value over each cut, the eclipse config's lower end was 9e-5 below its estimate).
    CHECK(reached_at_lo >= 1 - 1e-5);
    WARN("RAAN " << raan << ": the minimum thrust's lower end reaches 1 - " << 1 - reached_at_lo << " of d");
  }
}
