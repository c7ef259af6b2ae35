// The KKT Newton of the semi-infinite cone program (solve/semi_infinite_kkt.hpp) on a
// family whose optimum is known.
#include <catch2/catch.hpp>
#include <cmath>

#include "solve/semi_infinite_kkt.hpp"

using namespace roeopt;

namespace {

// G(s) = [cos s, sin s] on [0, 3]: |G(s) x| <= 1 for all s bounds x's projections, and
// max c^T x is |c| at x = c / |c| (for c's angle inside (0, 3)), tight at s = atan2(c1, c0)
// with magnitude a = |c| (c = a G^T p, p = 1).
class rotating_row final : public cone_family {
 public:
  int cols() const override { return 2; }
  double s_end() const override { return 3.0; }
  cone_matrix g(double s) const override { return make(std::cos(s), std::sin(s)); }
  cone_matrix dg(double s) const override { return make(-std::sin(s), std::cos(s)); }
  cone_matrix ddg(double s) const override { return make(-std::cos(s), -std::sin(s)); }

 private:
  static cone_matrix make(double g0, double g1) {
    cone_matrix g(1, 2);
    g << g0, g1;
    return g;
  }
};

}  // namespace

TEST_CASE("KKT Newton: a free tight point converges onto the maximum", "[unit][kkt]") {
  const rotating_row family;
  cone_vector c(2), x(2);
  c << 3, 4;
  x << 0.5, 0.9;
  std::vector<tight_point> points{{1.0, 4.0, true}};
  int iterations = 0;
  REQUIRE(kkt_newton(family, c, x, points, 60, iterations));
  CHECK(iterations > 0);
  CHECK(std::abs(x(0) - 0.6) < 1e-12);
  CHECK(std::abs(x(1) - 0.8) < 1e-12);
  REQUIRE(points.size() == 1);
  CHECK(std::abs(points[0].s - std::atan2(4.0, 3.0)) < 1e-12);
  CHECK(std::abs(points[0].a - 5.0) < 1e-12);
  CHECK(points[0].s_free);
}

TEST_CASE("KKT Newton: fixed points solve the box LP", "[unit][kkt]") {
  // Points fixed at s = 0 and pi/2: |x0| <= 1, |x1| <= 1; max x0 + 2 x1 = 3 at (1, 1)
  // with magnitudes (1, 2).
  const rotating_row family;
  cone_vector c(2), x(2);
  c << 1, 2;
  x << 0.9, 1.2;
  std::vector<tight_point> points{{0.0, 0.5, false}, {0.5 * M_PI, 1.5, false}};
  int iterations = 0;
  REQUIRE(kkt_newton(family, c, x, points, 60, iterations));
  CHECK(std::abs(x(0) - 1) < 1e-12);
  CHECK(std::abs(x(1) - 1) < 1e-12);
  CHECK(std::abs(points[0].a - 1) < 1e-12);
  CHECK(std::abs(points[1].a - 2) < 1e-12);
  CHECK(points[0].s == 0.0);
}
