#include "solve/multi_arc.hpp"

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>

#include "core/constants.hpp"

namespace roeopt {
namespace {

struct arc {
  double start_s, end_s;
};

}  // namespace

burn_structure structure_of_smoothed(const shooting_problem& shooting, const vecx& unknowns, double width) {
  const transfer_problem& problem = shooting.problem();
  const shooting_costates costates = shooting.costates_from_unknowns(unknowns);
  const double tf = problem.duration_s;
  const double c = problem.exhaust_velocity_mps;
  // c S at constant mass and lambda_m = lambda_m0: the mass and mass-costate terms of
  // c S change by ~1e-7 over a transfer and cancel in dS/dt on a burn (model.md sec. 4).
  auto cs = [&](double t) { return c * shooting.switching_function(costates, t, problem.mass_kg, costates.lambda_m0); };
  auto throttle = [&](double t) { return 1.0 / (1.0 + std::exp(-cs(t) / width)); };

  // A grid of 10000 points per revolution (0.6 s at 750 km): the humps and dips that
  // matter are 10 s apart or more.
  const double revolutions = tf * problem.chief.mean_motion_rad_s / constants::two_pi;
  const int points = std::max(4000, static_cast<int>(std::ceil(10000 * revolutions)));
  std::vector<double> grid_t(points + 1), grid_cs(points + 1);
  for (int i = 0; i <= points; ++i) {
    grid_t[i] = tf * i / points;
    grid_cs[i] = cs(grid_t[i]);
  }
  boost::math::tools::eps_tolerance<double> tol(50);
  auto root_between = [&](int i, int j) {  // grid points with cS of opposite signs
    std::uintmax_t iterations = 100;
    const auto r = boost::math::tools::toms748_solve(cs, grid_t[i], grid_t[j], grid_cs[i], grid_cs[j], tol, iterations);
    return 0.5 * (r.first + r.second);
  };

  std::vector<arc> arcs;
  for (int i = 0; i <= points; ++i) {
    const bool is_max = (i == 0 || grid_cs[i] >= grid_cs[i - 1]) && (i == points || grid_cs[i] > grid_cs[i + 1]);
    if (!is_max || grid_cs[i] < -3 * width) continue;
    double t_max = grid_t[i];
    if (i > 0 && i < points) {  // ternary search on the unimodal bracket
      double lo = grid_t[i - 1], hi = grid_t[i + 1];
      for (int k = 0; k < 60; ++k) {
        const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
        if (cs(m1) < cs(m2)) lo = m1;
        else hi = m2;
      }
      t_max = 0.5 * (lo + hi);
    }
    arc a{};
    const double cs_max = cs(t_max);
    if (cs_max > 0 && grid_cs[i] > 0) {
      int left = i, right = i;
      while (left > 0 && grid_cs[left - 1] > 0) --left;
      while (right < points && grid_cs[right + 1] > 0) ++right;
      a.start_s = left == 0 ? 0.0 : root_between(left - 1, left);
      a.end_s = right == points ? tf : root_between(right, right + 1);
    } else if (cs_max > 0) {  // a hump above zero between grid points
      std::uintmax_t it1 = 100, it2 = 100;
      const auto r1 = boost::math::tools::toms748_solve(cs, grid_t[i - 1], t_max, grid_cs[i - 1], cs_max, tol, it1);
      const auto r2 = boost::math::tools::toms748_solve(cs, t_max, grid_t[i + 1], cs_max, grid_cs[i + 1], tol, it2);
      a = {0.5 * (r1.first + r1.second), 0.5 * (r2.first + r2.second)};
    } else {
      // The smoothed burn's length: the throttle integrated on a 0.01-s grid out to
      // where it falls below 1e-4 (at most 100 s either side).
      const double h = 0.01;
      double length = 0;
      for (int side = -1; side <= 1; side += 2)
        for (int k = side < 0 ? 1 : 0; k < 10000; ++k) {
          const double t = t_max + side * k * h;
          if (t < 0 || t > tf) break;
          const double sigma = throttle(t);
          if (sigma < 1e-4 && k * h > 1.0) break;
          length += sigma * h;
        }
      if (i == 0) a = {0.0, length};
      else if (i == points) a = {tf - length, tf};
      else a = {t_max - 0.5 * length, t_max + 0.5 * length};
    }
    a.start_s = std::max(a.start_s, 0.0);
    a.end_s = std::min(a.end_s, tf);
    if (!(a.end_s - a.start_s > 1e-6)) continue;
    if (!arcs.empty() && a.start_s <= arcs.back().end_s) arcs.back().end_s = std::max(arcs.back().end_s, a.end_s);
    else arcs.push_back(a);
  }
  burn_structure s;
  s.on_at_start = !arcs.empty() && arcs.front().start_s <= 0;
  for (const arc& a : arcs) {
    if (a.start_s > 0) s.switch_times_s.push_back(a.start_s);
    if (a.end_s < tf) s.switch_times_s.push_back(a.end_s);
  }
  return s;
}

multi_arc_outcome solve_multi_arc(const shooting_problem& shooting, const vecx& unknowns,
                                  const burn_structure& structure, const vecx& tolerances,
                                  double switching_tolerance, const newton_settings& settings) {
  multi_arc_outcome out;
  out.structure = structure;
  out.unknowns = unknowns;
  const int nu = static_cast<int>(unknowns.size());
  const int k = static_cast<int>(structure.switch_times_s.size());
  const int size = nu + k;
  const double tf = shooting.problem().duration_s;
  vecx z(size);
  z.head(nu) = unknowns;
  for (int i = 0; i < k; ++i) z(nu + i) = structure.switch_times_s[i];
  vecx all_tolerances(size);
  all_tolerances.head(nu) = tolerances;
  all_tolerances.tail(k).setConstant(switching_tolerance);

  auto times_of = [&](const vecx& x) { return std::vector<double>(x.data() + nu, x.data() + size); };
  auto residual_of = [&](const structured_evaluation& e) {
    vecx r(size);
    r.head(nu) = e.terminal.residual;
    for (int i = 0; i < k; ++i) r(nu + i) = e.switching[i];
    return r;
  };
  auto function = [&](const vecx& x, bool with_jacobian) {
    newton_evaluation r;
    const vecx u = x.head(nu);
    const std::vector<double> times = times_of(x);
    const auto e = shooting.evaluate_structured(u, structure.on_at_start, times, with_jacobian);
    r.ok = e.terminal.ok;
    r.error = e.terminal.error;
    if (!r.ok) return r;
    r.residual = residual_of(e);
    if (!with_jacobian) return r;
    r.jacobian = matx::Zero(size, size);
    r.jacobian.topLeftCorner(nu, nu) = e.terminal.jacobian;
    r.jacobian.block(nu, 0, k, nu) = e.switching_jacobian;
    // d/dt_j: central differences, the step kept inside the neighbouring arcs. The
    // residual is smooth in t_j (an arc end moves the impulse continuously).
    for (int j = 0; j < k; ++j) {
      const double before = j == 0 ? times[j] : times[j] - times[j - 1];
      const double after = (j + 1 < k ? times[j + 1] : tf) - times[j];
      const double h = std::min(1e-3, 0.25 * std::min(before, after));
      std::vector<double> plus = times, minus = times;
      plus[j] += h;
      minus[j] -= h;
      const auto ep = shooting.evaluate_structured(u, structure.on_at_start, plus, false);
      const auto em = shooting.evaluate_structured(u, structure.on_at_start, minus, false);
      if (!ep.terminal.ok || !em.terminal.ok) {
        r.ok = false;
        r.error = "multiple-arc difference step failed";
        return r;
      }
      r.jacobian.col(nu + j) = (residual_of(ep) - residual_of(em)) / (2 * h);
    }
    return r;
  };
  if (k == 0 && !structure.on_at_start) {
    out.newton.status = newton_status::evaluation_failed;
    out.newton.message = "no burn in the structure";
    return out;
  }
  out.newton = damped_newton(function, z, all_tolerances, settings);
  out.unknowns = out.newton.unknowns.head(nu);
  out.structure.switch_times_s = times_of(out.newton.unknowns);
  return out;
}

}  // namespace roeopt
