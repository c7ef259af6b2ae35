// The switch search's proofs (ocp/shooting_detail.hpp): each planner model's curvature
// bound primer_accel_bound against the primer's second derivative, and the search
// against a brute-force scan on constructed primers that hide a short burn between a
// hump and a dip of |q| 3 s apart. Every planner model is in `search_models`; a new
// model joins the list and both tests cover it.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "dynamics/planner_model.hpp"
#include "ocp/shooting_detail.hpp"

using namespace roeopt;

namespace {

struct search_model {
  std::string name;
  std::function<std::shared_ptr<const planner_model>()> make;
};

chief_orbit sun_synchronous_chief() {
  chief_orbit c = chief_orbit::from_semi_major_axis(constants::earth_radius_m + 700e3, 0.3);
  c.eccentricity = 0.005;
  c.inclination_rad = 97.8 * constants::deg;
  c.arg_perigee_rad = 1.1;
  return c;
}

const std::vector<search_model>& search_models() {
  static const std::vector<search_model> models = {
      {"keplerian",
       [] {
         return make_planner_model(planner_model_kind::keplerian,
                                   chief_orbit::from_semi_major_axis(constants::earth_radius_m + 750e3, 0.4),
                                   3 * 6000.0, false);
       }},
      {"keplerian planar",
       [] {
         return make_planner_model(planner_model_kind::keplerian,
                                   chief_orbit::from_semi_major_axis(constants::earth_radius_m + 750e3, 0.4),
                                   3 * 6000.0, true);
       }},
      {"j2", [] { return make_planner_model(planner_model_kind::j2, sun_synchronous_chief(), 3 * 5900.0, false); }},
      {"j2 planar",
       [] { return make_planner_model(planner_model_kind::j2, sun_synchronous_chief(), 3 * 5900.0, true); }},
      {"j2 circular",
       [] {
         chief_orbit c = sun_synchronous_chief();
         c.eccentricity = 0;
         return make_planner_model(planner_model_kind::j2, c, 3 * 5900.0, false);
       }},
      {"j2 e = 0.1",
       [] {
         chief_orbit c = chief_orbit::from_semi_major_axis(7900e3, 0.3);
         c.eccentricity = 0.1;
         c.inclination_rad = 45.0 * constants::deg;
         c.arg_perigee_rad = 2.0;
         return make_planner_model(planner_model_kind::j2, c, 4 * 7000.0, false);
       }},
      {"j2 low inclination",
       [] {
         chief_orbit c = sun_synchronous_chief();
         c.inclination_rad = 28.5 * constants::deg;
         c.eccentricity = 0.02;
         return make_planner_model(planner_model_kind::j2, c, 5 * 5900.0, false);
       }},
  };
  return models;
}

// The costates a planar problem has: ix and iy zero.
vec6 restrict_costates(const planner_model& model, vec6 w) {
  if (model.planar()) w.tail<2>().setZero();
  return w;
}

// d2p/dt2 for p = primer_map(t) lambda0, exactly: (B'' - 2 A B' - A' B + A^2 B)^T Phi(0, t)^T
// lambda0 (lambda' = -A^T lambda, lambda'' = (-A'^T + A^T A^T) lambda; A' = 0 but for the
// J2 plant of an eccentric chief).
vec3 primer_accel(const planner_model& model, const vec6& lambda0, double t) {
  mat63 b, b_rate, b_accel;
  model.control_matrices(t, b, &b_rate, &b_accel);
  const mat6 a = model.state_matrix_at(t), a_rate = model.state_matrix_rate_at(t);
  const vec6 lambda = model.transition(0.0, t).transpose() * lambda0;
  return (b_accel - 2.0 * a * b_rate - a_rate * b + a * a * b).transpose() * lambda;
}

}  // namespace

TEST_CASE("primer_accel_bound bounds the primer's curvature, every model", "[numeric][switch_search]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (const search_model& entry : search_models()) {
    const auto model = entry.make();
    INFO(entry.name);
    // The base class's structure where A is constant; the J2 plant of an eccentric chief
    // (A varying) proves its own bound (j2_mean_model.cpp).
    REQUIRE(model->costates_linear_but_rotating_pair() == !model->state_matrix_varies());
    if (model->kind() == planner_model_kind::j2) {
      // B_mean's harmonics, every one of which the bound sums: up to k = 20, at least the
      // J2 short-period ones (k <= 5 are above 1e-7 of B at e = 0).
      CHECK(model->harmonic_bounds().size() >= 5);
      CHECK(model->harmonic_bounds().size() <= 20);
    }
    const double n = model->mean_motion();
    double tightest = 1e300;
    for (int trial = 0; trial < 60; ++trial) {
      vec6 w;
      for (int i = 0; i < 6; ++i) w(i) = uniform(rng);
      w = restrict_costates(*model, w);
      // Intervals from 1/64 revolution to 3 revolutions, anywhere in 5 revolutions.
      const double t0 = (1 + uniform(rng)) * 2.5 * constants::two_pi / n;
      const double t1 = t0 + std::pow(10.0, -1.8 + 1.1 * (1 + uniform(rng))) * constants::two_pi / n;
      const double bound = model->primer_accel_bound(w, t0, t1);
      double worst = 0;
      for (int j = 0; j <= 400; ++j) worst = std::max(worst, primer_accel(*model, w, t0 + (t1 - t0) * j / 400).norm());
      INFO("trial " << trial << ": max |p''| " << worst << ", bound " << bound);
      CHECK(worst <= bound);
      tightest = std::min(tightest, bound / worst);
    }
    // Not vacuous: the bound sums the harmonics' and rows' norms, each attained at some
    // theta but not all at once; measured within a factor 5 on these costates.
    INFO("smallest bound / max ratio " << tightest);
    CHECK(tightest < 5);
  }
}

TEST_CASE("primer_accel_bound refuses a model whose costates are not linear but for the rotating pair",
          "[unit][switch_search]") {
  // A plant with a damped a-component (A[a][a] != 0): lambda_a is exponential, not
  // linear, so neither the base class's curvature bound nor its remainder bound holds.
  class damped_model final : public planner_model {
   public:
    damped_model() : planner_model(chief_orbit::from_semi_major_axis(7e6, 0), damped(), 1e-3, false) {
      set_control_harmonics(mat63::Zero(), {mat63::Identity()}, {mat63::Identity()});
    }
    planner_model_kind kind() const override { return planner_model_kind::keplerian; }
    mat6 transition(double t_s, double s_s) const override {
      mat6 phi = mat6::Identity();
      phi(roe_a, roe_a) = std::exp(-1e-4 * (t_s - s_s));
      return phi;
    }
    void control_matrices(double, mat63& b, mat63* b_rate, mat63* b_accel) const override {
      b = mat63::Identity();
      if (b_rate) b_rate->setZero();
      if (b_accel) b_accel->setZero();
    }

   private:
    static mat6 damped() {
      mat6 a = mat6::Zero();
      a(roe_a, roe_a) = -1e-4;
      return a;
    }
  };
  const damped_model model;
  CHECK_FALSE(model.costates_linear_but_rotating_pair());
  CHECK_THROWS_AS(model.primer_accel_bound(vec6::Ones(), 0, 100), std::logic_error);
  CHECK_THROWS_AS(model.primer_remainder_bound(model.expand_primer(vec6::Ones(), 10), 1), std::logic_error);
}

namespace {

// A primer q = G(tau) w (shooting_detail::primer_terms) whose |q|^2 = f has an
// inflection at tau_star with f' < 0 there: a hump and a dip of |q| `spacing` apart
// around tau_star (f'(tau_star + s) ~ f' + f''' s^2 / 2, roots at s = +-spacing/2, for
// f' = -f''' spacing^2 / 8), and |q(tau_star)| = 1. Found by Gauss-Newton (minimum-norm
// steps) on w from a random start; false if it does not converge or if f''' < 0 (a dip
// before the hump).
struct hidden_burn_primer {
  vec6 w;
  double f3 = 0;  // f''' at tau_star
};

bool construct_hidden_burn(const planner_model& model, double tau_star, double spacing, std::mt19937& rng,
                           hidden_burn_primer& out) {
  const double n = model.mean_motion();
  const double h = 1e-3;  // the finite-difference step in tau [rad] (relative truncation ~1e-7)
  const auto derivatives = [&](const vec6& w, double& f1, double& f2, double& f3, double& norm2) {
    shooting_detail::primer_terms terms{&model, n, w};
    vec3 q, q1, qm, q1m, qp, q1p;
    terms.primer_and_rate(tau_star, q, q1);
    terms.primer_and_rate(tau_star - h, qm, q1m);
    terms.primer_and_rate(tau_star + h, qp, q1p);
    const vec3 q2 = (q1p - q1m) / (2 * h), q3 = (q1p - 2 * q1 + q1m) / (h * h);
    norm2 = q.squaredNorm();
    f1 = 2 * q.dot(q1);
    f2 = 2 * (q1.squaredNorm() + q.dot(q2));
    f3 = 2 * (3 * q1.dot(q2) + q.dot(q3));
  };
  const auto residual = [&](const vec6& w) {
    double f1, f2, f3, norm2;
    derivatives(w, f1, f2, f3, norm2);
    return Eigen::Vector3d(f1 + f3 * spacing * spacing / 8, f2, norm2 - 1);
  };
  std::uniform_real_distribution<double> uniform(-1, 1);
  vec6 w;
  for (int i = 0; i < 6; ++i) w(i) = uniform(rng);
  w = restrict_costates(model, w);
  const int free = model.planar() ? 4 : 6;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const Eigen::Vector3d r = residual(w);
    if (r.norm() < 1e-13) {
      double f1, f2, f3, norm2;
      derivatives(w, f1, f2, f3, norm2);
      out = {w, f3};
      return f3 > 0;
    }
    Eigen::Matrix<double, 3, Eigen::Dynamic> jac(3, free);
    for (int c = 0; c < free; ++c) {
      vec6 wp = w, wm = w;
      wp(c) += 1e-6;
      wm(c) -= 1e-6;
      jac.col(c) = (residual(wp) - residual(wm)) / 2e-6;
    }
    const Eigen::VectorXd step = jac.transpose() * (jac * jac.transpose()).ldlt().solve(r);
    w.head(free) -= step;
  }
  return false;
}

}  // namespace

TEST_CASE("the switch search finds a burn between a hump and a dip 3 s apart, every model",
          "[numeric][switch_search]") {
  // The primer: |q| rises to a hump, falls to a dip 3 s later, and rises again. With
  // lambda_m at |q(tau_star)| (the level half-way between the two, by symmetry of the
  // cubic) and a coast (m~ = 1, S = |q| - lambda_m), S > 0 on (tau_star - 0.866 d,
  // tau_star) with d the spacing: a burn of 2.6 s, then a coast. The interval ends at
  // tau_star + 0.7 d, inside that coast (S < 0), and is 64 d long, so that a fixed
  // sampling of the last quarter at 8 points (spacing 2 d) can straddle the whole burn.
  std::mt19937 rng(3);
  for (const search_model& entry : search_models()) {
    const auto model = entry.make();
    INFO(entry.name);
    const double n = model->mean_motion();
    const double spacing = 3.0 * n;  // 3 s in tau
    const double tau_star = 1.37 * constants::two_pi;
    hidden_burn_primer primer;
    bool constructed = false;
    for (int attempt = 0; attempt < 40 && !constructed; ++attempt)
      constructed = construct_hidden_burn(*model, tau_star, spacing, rng, primer);
    REQUIRE(constructed);
    const shooting_detail::primer_terms terms{model.get(), n, primer.w};
    const double lambda_m = terms.primer(tau_star).norm();
    const auto switching_at = [&](double, double primer_norm) {
      return shooting_detail::switching_value{primer_norm - lambda_m, 1.0};
    };
    const double t1 = tau_star + 0.7 * spacing, t0 = t1 - 64 * spacing;
    // Brute force: S on a grid of 1e-3 s, then bisection to 1e-12 rad.
    const double step = 1e-3 * n;
    double expected = -1;
    for (double tau = t0; tau < t1; tau += step)
      if (terms.primer(tau + step).norm() - lambda_m > 0) {
        double lo = tau, hi = tau + step;
        while (hi - lo > 1e-12) {
          const double mid = 0.5 * (lo + hi);
          (terms.primer(mid).norm() - lambda_m > 0 ? hi : lo) = mid;
        }
        expected = 0.5 * (lo + hi);
        break;
      }
    // The construction: the first switch is the hump's, about 0.866 d before tau_star,
    // and S < 0 at t1 (the burn closes before it).
    INFO("expected first switch at tau_star " << (expected - tau_star) / n << " s");
    REQUIRE(expected > tau_star - 1.0 * spacing);
    REQUIRE(expected < tau_star - 0.7 * spacing);
    REQUIRE(terms.primer(t1).norm() - lambda_m < 0);
    const double found = shooting_detail::locate_switch(terms, t0, t1, -1.0, false, switching_at);
    INFO("found " << (found - tau_star) / n << " s");
    // TOMS 748's tolerance (2^-49 relative) and the brute force's bisection: 1e-9 s; but
    // S is flat where it crosses zero here (its slope, measured over +-1 ms, is 3e-10 to
    // 3e-9 per s) and |q| rounds to ~6e-16 (measured over 100 ns about the root), so both
    // roots are only defined to the rounding over the slope: the tolerance adds 1e-15 /
    // slope (the rounding doubled; 0.4 to 4 us for these models) to the 1e-6 s.
    const double ds = 1e-3 * n;
    const double slope = std::abs(terms.primer(expected + ds).norm() - terms.primer(expected - ds).norm()) / (2 * ds);
    INFO("slope of S " << slope * n << " per s");
    CHECK(std::abs(found - expected) < 1e-6 * n + 1e-15 / slope);
  }
}
