// ROE model (model.md sec. 3-4, 7): Phi against integration, the primer maps against
// finite differences, Hill mapping conventions.
#include <catch2/catch.hpp>

#include <boost/numeric/odeint.hpp>

#include "core/constants.hpp"
#include "dynamics/keplerian_model.hpp"
#include "integrated_transition.hpp"

using namespace roeopt;

namespace {
const chief_orbit chief = chief_orbit::from_semi_major_axis(7121e3, 0.3);
}

TEST_CASE("mean motion is sqrt(mu/a^3) (model.md fix of the thesis's typo)", "[numeric][dynamics]") {
  const double a = 7121e3;
  CHECK(chief.mean_motion_rad_s == Approx(std::sqrt(constants::mu_earth / (a * a * a))).epsilon(1e-15));
  CHECK(chief.mean_motion_rad_s == Approx(1.050648e-3).epsilon(1e-5));  // a 5980 s period
}

TEST_CASE("Phi(t, s) matches integration of dX/dt = A X", "[numeric][dynamics]") {
  const keplerian_model model(chief);
  const mat6 a = model.state_matrix();
  const double s = 100.0, t = 9000.0;
  const mat6 integrated = roeopt::test::integrated_transition(a, s, t);
  // Integration tolerance 1e-13 on entries of order 1..15: 1e-10 absolute is ample.
  CHECK((integrated - model.transition(t, s)).cwiseAbs().maxCoeff() < 1e-10);
  // A^2 = 0 makes Phi exactly I + A (t - s) and Phi(t,s) Phi(s,t) = I.
  CHECK((a * a).isZero(0));
  CHECK((model.transition(t, s) * model.transition(s, t) - mat6::Identity()).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("state response to a control matches integration of A X + B u", "[numeric][dynamics]") {
  const keplerian_model model(chief);
  const double tf = 7000.0;
  const vec3 u{1e-5, -2e-5, 3e-5};  // constant RTN acceleration [m/s^2]
  using state = std::array<double, 6>;
  state y{};
  auto rhs = [&](const state& x, state& dx, double t) {
    Eigen::Map<const vec6> xv(x.data());
    Eigen::Map<vec6> dxv(dx.data());
    dxv = model.state_matrix() * xv + model.control_matrix(t) * u;
  };
  boost::numeric::odeint::integrate_adaptive(
      boost::numeric::odeint::make_controlled(1e-13, 1e-13, boost::numeric::odeint::runge_kutta_dopri5<state>()), rhs,
      y, 0.0, tf, 10.0);
  // X(tf) = integral M(t) u dt with M = Phi(tf, t) B(t) (model.md sec. 6), by Simpson.
  vec6 x_quad = vec6::Zero();
  const int n = 20000;
  for (int j = 0; j <= n; ++j) {
    const double w = (j == 0 || j == n) ? 1 : (j % 2 ? 4 : 2);
    x_quad += w * model.final_influence(tf * j / n, tf) * u;
  }
  x_quad *= tf / n / 3;
  // Both are converged to ~1e-10 of values of order 10 m.
  CHECK((Eigen::Map<vec6>(y.data()) - x_quad).cwiseAbs().maxCoeff() < 1e-7);
}

TEST_CASE("primer map is B^T lambda(t) with the closed-form costates, and its rate matches", "[numeric][dynamics]") {
  const keplerian_model model(chief);
  vec6 lambda0;
  lambda0 << 1.0, -0.5, 0.3, 0.7, -0.2, 0.4;
  const double n = model.mean_motion();
  for (double t : {0.0, 1234.5, 9000.0}) {
    // dlambda/dt = -A^T lambda (eq. 121): lambda(t) = Phi(0, t)^T lambda(0).
    const vec6 lambda_t = model.transition(0.0, t).transpose() * lambda0;
    CHECK(lambda_t(roe_a) == Approx(lambda0(roe_a) + 1.5 * n * t * lambda0(roe_l)));
    const vec3 p = model.primer_map(t) * lambda0;
    CHECK((p - model.control_matrix(t).transpose() * lambda_t).norm() < 1e-12 * p.norm());
    const double h = 1e-2;
    const vec3 fd = (model.primer_map(t + h) - model.primer_map(t - h)) * lambda0 / (2 * h);
    const vec3 rate = model.primer_rate_map(t) * lambda0;
    // Central difference error ~ h^2 |p'''| ~ 1e-4 * n^2 |p'|: 1e-8 relative is safe.
    CHECK((fd - rate).norm() < 1e-8 * rate.norm());
  }
}

TEST_CASE("Hill position of a pure along-track offset and of a da offset", "[unit][dynamics]") {
  const keplerian_model model(chief_orbit::from_semi_major_axis(7000e3, 0.0));
  vec6 x = vec6::Zero();
  x(roe_l) = 1000;
  CHECK(model.hill_position(x, 500.0).isApprox(vec3(0, 1000, 0)));
  x.setZero();
  x(roe_a) = 100;  // radially above: r_R = X_a (model.md sec. 7)
  CHECK(model.hill_position(x, 0.0).isApprox(vec3(100, 0, 0)));
}

TEST_CASE("the Keplerian M and dM/dt in closed form against the general products and differences",
          "[numeric][dynamics]") {
  // keplerian_model::final_influence_and_rate updates one row; the base class forms
  // Phi(tf, t) B and Phi (B' - A B) as 6 x 6 by 6 x 3 products (the path every other model
  // takes), and dM/dt is the derivative of M = final_influence in t.
  const keplerian_model model(chief);
  const double tf = 11960.0;
  for (double t : {0.0, 1234.5, 5980.0, 11000.0}) {
    mat63 m, m_rate, general, general_rate;
    model.final_influence_and_rate(t, tf, m, m_rate);
    model.planner_model::final_influence_and_rate(t, tf, general, general_rate);
    // Entries of order 1/n ~ 1e3 s and 1.5 n (tf - t) / n ~ 2e4: the two orders of
    // summation agree to a few ulps of those.
    CHECK((m - general).cwiseAbs().maxCoeff() <= 1e-11);
    CHECK((m_rate - general_rate).cwiseAbs().maxCoeff() <= 1e-13);
    CHECK((m - model.final_influence(t, tf)).cwiseAbs().maxCoeff() == 0);  // the same row update
    // Central differences of M over 1e-2 s: truncation ~ (n h)^2 / 6 of M's size (1e-11
    // relative), rounding 1e-16 * 2e4 / 2e-2 ~ 1e-10.
    const double h = 1e-2;
    const mat63 difference = (model.final_influence(t + h, tf) - model.final_influence(t - h, tf)) / (2 * h);
    CHECK((m_rate - difference).cwiseAbs().maxCoeff() <= 1e-8);
  }
}
