// Damped Newton (thesis eqs. 143-145) on toy problems whose outcome is known.
#include <catch2/catch.hpp>

#include "solve/damped_newton.hpp"

using namespace roeopt;

namespace {

// r(x) = (x0 - 1, x1 + 2): linear, so one chord step lands on the root exactly.
newton_evaluation linear(const vecx& x, bool with_jacobian) {
  newton_evaluation e;
  e.ok = true;
  e.residual = vecx(2);
  e.residual << x(0) - 1, x(1) + 2;
  if (with_jacobian) e.jacobian = matx::Identity(2, 2);
  return e;
}

}  // namespace

TEST_CASE("damped Newton: a start already inside the tolerance is polished too", "[unit][newton]") {
  // E_max = 0.5 at the start: converged at iteration 0. Without the polish the
  // answer would stay where the start was, and warm and cold solves of one point would
  // then differ by up to the tolerance.
  vecx start(2);
  start << 1.5, -2.0;
  const vecx tolerances = vecx::Constant(2, 1.0);
  const newton_outcome out = damped_newton(linear, start, tolerances, newton_settings{});
  CHECK(out.status == newton_status::converged);
  CHECK(out.iterations == 0);
  CHECK(std::abs(out.unknowns(0) - 1.0) < 1e-12);  // the chord step of a linear map is exact
  CHECK(out.error_max <= newton_settings{}.polish_error);
}

TEST_CASE("damped Newton: a Jacobian that fails at an accepted step is evaluation_failed", "[unit][newton]") {
  // The residual evaluates everywhere, the Jacobian only at the start.
  int jacobians = 0;
  auto function = [&](const vecx& x, bool with_jacobian) {
    newton_evaluation e = linear(x, with_jacobian);
    e.residual(0) = x(0) * x(0) - 4;  // root at 2; Newton from 10 needs several steps
    if (with_jacobian) {
      e.jacobian(0, 0) = 2 * x(0);
      if (++jacobians > 1) {
        e.ok = false;
        e.error = "integration failed";
      }
    }
    return e;
  };
  vecx start(2);
  start << 10.0, -2.0;
  const newton_outcome out = damped_newton(function, start, vecx::Constant(2, 1e-9), newton_settings{});
  CHECK(out.status == newton_status::evaluation_failed);
  CHECK(out.message.find("integration failed") != std::string::npos);
}

TEST_CASE("damped Newton: the statuses it documents", "[unit][newton]") {
  // max_iterations: one iteration allowed on a problem that needs several.
  auto quadratic = [](const vecx& x, bool with_jacobian) {
    newton_evaluation e;
    e.ok = true;
    e.residual = vecx::Constant(1, x(0) * x(0) - 4);
    if (with_jacobian) e.jacobian = matx::Constant(1, 1, 2 * x(0));
    return e;
  };
  newton_settings one;
  one.max_iterations = 1;
  CHECK(damped_newton(quadratic, vecx::Constant(1, 10.0), vecx::Constant(1, 1e-12), one).status ==
        newton_status::max_iterations);
  // singular_jacobian: a zero derivative at the start.
  CHECK(damped_newton(quadratic, vecx::Constant(1, 0.0), vecx::Constant(1, 1e-12), newton_settings{}).status ==
        newton_status::singular_jacobian);
  // evaluation_failed at the start.
  auto broken = [](const vecx&, bool) { return newton_evaluation{}; };
  CHECK(damped_newton(broken, vecx::Constant(1, 1.0), vecx::Constant(1, 1.0), newton_settings{}).status ==
        newton_status::evaluation_failed);
}

TEST_CASE("damped Newton: a least-squares minimum above the tolerance stops as stalled", "[unit][newton]") {
  // r(x) = (x0, x0 - 1): rank 1, its least-squares minimum x0 = 1/2 leaves E_max = 500 at
  // tolerance 1e-3. The minimum-norm step reaches it at once; every later step is zero
  // and changes E_max by nothing.
  auto inconsistent = [](const vecx& x, bool with_jacobian) {
    newton_evaluation e;
    e.ok = true;
    e.residual = vecx(2);
    e.residual << x(0), x(0) - 1;
    if (with_jacobian) {
      e.jacobian = matx::Zero(2, 2);
      e.jacobian(0, 0) = e.jacobian(1, 0) = 1;
    }
    return e;
  };
  vecx start(2);
  start << 3.0, 0.0;
  const vecx tolerances = vecx::Constant(2, 1e-3);
  newton_settings settings;
  settings.least_squares_if_singular = true;
  const newton_outcome without_rule = damped_newton(inconsistent, start, tolerances, settings);
  CHECK(without_rule.status == newton_status::max_iterations);
  CHECK(without_rule.iterations == settings.max_iterations);
  settings.stall_relative_change = 1e-9;
  const newton_outcome out = damped_newton(inconsistent, start, tolerances, settings);
  CHECK(out.status == newton_status::max_iterations);
  CHECK(out.iterations == 3);  // the step to the minimum, then two that change nothing
  CHECK(std::abs(out.unknowns(0) - 0.5) < 1e-12);
  CHECK(std::abs(out.error_max - 500) < 1e-9);
  CHECK(out.message.find("stalled") != std::string::npos);
}

TEST_CASE("damped Newton: a solve in its quadratic phase at the cap is let finish", "[unit][newton]") {
  // r(x) = x^2 - 2 from x = 1e4: Newton halves x for ~13 iterations (E_max falls 4-fold a
  // step), then converges quadratically (E_max cut far more than 100-fold a step).
  const auto square_minus_two = [](const vecx& x, bool with_jacobian) {
    newton_evaluation e;
    e.ok = true;
    e.residual = vecx::Constant(1, x(0) * x(0) - 2);
    if (with_jacobian) e.jacobian = matx::Constant(1, 1, 2 * x(0));
    return e;
  };
  const vecx start = vecx::Constant(1, 1e4);
  const vecx tolerances = vecx::Constant(1, 1e-12);
  newton_settings settings;
  settings.max_iterations = 100;
  const newton_outcome free_run = damped_newton(square_minus_two, start, tolerances, settings);
  REQUIRE(free_run.status == newton_status::converged);
  const int needed = free_run.iterations;
  REQUIRE(needed > 10);
  settings.max_iterations = needed - 1;  // cut one iteration short, in the quadratic phase
  CHECK(damped_newton(square_minus_two, start, tolerances, settings).status == newton_status::max_iterations);
  settings.quadratic_grace_iterations = 4;
  const newton_outcome graced = damped_newton(square_minus_two, start, tolerances, settings);
  CHECK(graced.status == newton_status::converged);
  CHECK(graced.iterations == needed);
  // In the linear phase (E_max 4-fold a step) the cap holds, grace or not.
  settings.max_iterations = 5;
  const newton_outcome linear_phase = damped_newton(square_minus_two, start, tolerances, settings);
  CHECK(linear_phase.status == newton_status::max_iterations);
  CHECK(linear_phase.iterations == 5);
}
