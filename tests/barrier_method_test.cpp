// The log-barrier method (solve/barrier_method.hpp) on cone programs whose optimum is known.
#include <catch2/catch.hpp>

#include "solve/barrier_method.hpp"

using namespace roeopt;

namespace {

cone_matrix row(double g0, double g1) {
  cone_matrix g(1, 2);
  g << g0, g1;
  return g;
}

}  // namespace

TEST_CASE("barrier method: a linear objective over the unit disc", "[unit][barrier]") {
  // max 3 x0 + 4 x1 s.t. |x| <= 1: 5 at x = (0.6, 0.8), and c = a G^T p with p = x, a = 5.
  cone_vector c(2);
  c << 3, 4;
  const barrier_solution s = solve_barrier({cone_matrix::Identity(2, 2)}, c, 1e-10);
  REQUIRE(s.outcome == barrier_outcome::converged);
  CHECK(c.dot(s.x) <= 5.0);
  CHECK(c.dot(s.x) >= 5.0 * (1 - 1e-10));
  CHECK(std::abs(s.x(0) - 0.6) < 1e-9);
  CHECK(std::abs(s.x(1) - 0.8) < 1e-9);
  REQUIRE(s.primal_magnitude.size() == 1);
  CHECK(std::abs(s.primal_magnitude[0] - 5.0) < 1e-6);
}

TEST_CASE("barrier method: a box LP and its multipliers", "[unit][barrier]") {
  // max x0 + 2 x1 s.t. |x0| <= 1, |x1| <= 1: 3 at (1, 1), multipliers a = (1, 2).
  cone_vector c(2);
  c << 1, 2;
  const barrier_solution s = solve_barrier({row(1, 0), row(0, 1)}, c, 1e-10);
  REQUIRE(s.outcome == barrier_outcome::converged);
  CHECK(c.dot(s.x) <= 3.0);
  CHECK(c.dot(s.x) >= 3.0 * (1 - 1e-10));
  // The estimate is as good as the last centring (its stopping decrement), not the gap.
  REQUIRE(s.primal_magnitude.size() == 2);
  CHECK(std::abs(s.primal_magnitude[0] - 1.0) < 1e-3);
  CHECK(std::abs(s.primal_magnitude[1] - 2.0) < 1e-3);
}

TEST_CASE("barrier method: an objective the constraints do not bound is not converged", "[unit][barrier]") {
  // max x0 s.t. |x1| <= 1: unbounded.
  cone_vector c(2);
  c << 1, 0;
  const barrier_solution s = solve_barrier({row(0, 1)}, c, 1e-10);
  CHECK(s.outcome != barrier_outcome::converged);
}
