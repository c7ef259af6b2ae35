#include "solve/multi_arc.hpp"

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <optional>

namespace roeopt {
namespace {

struct arc {
  double start_s, end_s;
};

// Sorted, disjoint intervals.
std::vector<arc> merged(std::vector<arc> arcs) {
  std::sort(arcs.begin(), arcs.end(), [](const arc& a, const arc& b) { return a.start_s < b.start_s; });
  std::vector<arc> out;
  for (const arc& a : arcs) {
    if (!out.empty() && a.start_s <= out.back().end_s)
      out.back().end_s = std::max(out.back().end_s, a.end_s);
    else
      out.push_back(a);
  }
  return out;
}

std::vector<arc> subtract(const std::vector<arc>& from, const std::vector<arc>& cut) {
  std::vector<arc> out;
  for (arc a : from) {
    for (const arc& c : cut) {
      if (c.end_s <= a.start_s || c.start_s >= a.end_s) continue;
      if (c.start_s > a.start_s) out.push_back({a.start_s, c.start_s});
      a.start_s = c.end_s;
      if (a.start_s >= a.end_s) break;
    }
    if (a.start_s < a.end_s) out.push_back(a);
  }
  return out;
}

// The intervals where f > 0 that a grid misses or that the smoothing blurs, around the
// local maxima of f on the grid: a maximum above zero between two grid points below it
// (a short feature, from root to root), or one within 3 widths below zero (the smoothed
// problem's partial throttle there: an interval of the throttle's integrated length,
// centred on the maximum or anchored at the end it sits at). `throttle` is
// sigma(f / width); the maxima considered are those within 6 widths below zero (only
// those at zero for the exact structure, width nullopt).
template <class F, class Sigma>
std::vector<arc> hidden_features(const F& f, const Sigma& throttle, const std::vector<double>& grid_t,
                                 const std::vector<double>& grid_f, std::optional<double> width) {
  const double lowest_max = width ? -6 * *width : 0.0;
  const int points = static_cast<int>(grid_t.size()) - 1;
  const double tf = grid_t.back();
  boost::math::tools::eps_tolerance<double> tol(50);
  std::vector<arc> features;
  for (int i = 0; i <= points; ++i) {
    const bool is_max = (i == 0 || grid_f[i] >= grid_f[i - 1]) && (i == points || grid_f[i] > grid_f[i + 1]);
    if (!is_max || grid_f[i] > 0 || grid_f[i] < lowest_max) continue;
    double t_max = grid_t[i];
    if (i > 0 && i < points) {  // ternary search on the unimodal bracket
      double lo = grid_t[i - 1], hi = grid_t[i + 1];
      for (int k = 0; k < 60; ++k) {
        const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
        if (f(m1) < f(m2))
          lo = m1;
        else
          hi = m2;
      }
      t_max = 0.5 * (lo + hi);
    }
    const double f_max = f(t_max);
    if (f_max > 0) {  // between grid points (i interior: at an end f_max = grid_f[i] <= 0)
      std::uintmax_t it1 = 100, it2 = 100;
      const auto r1 = boost::math::tools::toms748_solve(f, grid_t[i - 1], t_max, grid_f[i - 1], f_max, tol, it1);
      const auto r2 = boost::math::tools::toms748_solve(f, t_max, grid_t[i + 1], f_max, grid_f[i + 1], tol, it2);
      features.push_back({0.5 * (r1.first + r1.second), 0.5 * (r2.first + r2.second)});
      continue;
    }
    // The throttle integrated on a 0.01-s grid out to where it falls below 1e-4 (at
    // most 100 s either side).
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
    if (i == 0)
      features.push_back({0.0, std::min(length, tf)});
    else if (i == points)
      features.push_back({std::max(tf - length, 0.0), tf});
    else
      features.push_back({std::max(t_max - 0.5 * length, 0.0), std::min(t_max + 0.5 * length, tf)});
  }
  return features;
}

// The structure of sorted, disjoint burns (arcs shorter than 1e-6 s dropped), and back.
burn_structure structure_of_burns(const std::vector<arc>& burns, double tf) {
  burn_structure s;
  for (const arc& a : burns) {
    if (!(a.end_s - a.start_s > 1e-6)) continue;
    if (a.start_s <= 0)
      s.on_at_start = true;
    else
      s.switch_times_s.push_back(a.start_s);
    if (a.end_s < tf) s.switch_times_s.push_back(a.end_s);
  }
  return s;
}

std::vector<arc> burns_of_structure(const burn_structure& s, double tf) {
  std::vector<arc> burns;
  bool on = s.on_at_start;
  double start = 0;
  for (double t : s.switch_times_s) {
    if (on) burns.push_back({start, t});
    start = t;
    on = !on;
  }
  if (on) burns.push_back({start, tf});
  return burns;
}

// A grid of 10000 points per revolution (0.6 s at 750 km): the humps and dips that
// matter are 10 s apart or more.
int switching_grid_points(const transfer_problem& problem) {
  const double revolutions = problem.revolutions();
  return std::max(4000, static_cast<int>(std::ceil(10000 * revolutions)));
}

// c S(t) of `unknowns` at constant mass and lambda_m = lambda_m0: the mass and
// mass-costate terms of c S change by ~1e-7 over a transfer and cancel in dS/dt on a
// burn (model.md sec. 4), so this is the exact c S to that order, and cheap.
class constant_mass_switching {
 public:
  constant_mass_switching(const shooting_problem& shooting, const vecx& unknowns)
      : m_shooting(shooting), m_costates(shooting.costates_from_unknowns(unknowns)) {}
  double operator()(double t) const {
    const transfer_problem& problem = m_shooting.problem();
    return problem.exhaust_velocity_mps *
           m_shooting.switching_function(m_costates, t, problem.mass_kg, m_costates.lambda_m0);
  }

 private:
  const shooting_problem& m_shooting;
  shooting_costates m_costates;
};

}  // namespace

burn_structure structure_of_arcs(const std::vector<std::pair<double, double>>& arcs, double tf) {
  std::vector<arc> burns;
  burns.reserve(arcs.size());
  for (const auto& [start_s, end_s] : arcs) burns.push_back({start_s, end_s});
  return structure_of_burns(merged(std::move(burns)), tf);
}

double peak_switching(const shooting_problem& shooting, const vecx& unknowns) {
  const transfer_problem& problem = shooting.problem();
  const constant_mass_switching switching_value_at(shooting, unknowns);
  const int points = switching_grid_points(problem);
  double peak = -INFINITY;
  for (int i = 0; i <= points; ++i) peak = std::max(peak, switching_value_at(problem.duration_s * i / points));
  return peak;
}

namespace {

// structure_of_smoothed at `width`, or exact_structure for nullopt (the throttle's limit,
// a step: 1 where c S > 0, 0 where < 0, 1/2 at zero).
burn_structure structure_at(const shooting_problem& shooting, const vecx& unknowns, std::optional<double> width) {
  const transfer_problem& problem = shooting.problem();
  const double tf = problem.duration_s;
  const constant_mass_switching switching_value_at(shooting, unknowns);
  auto minus_switching_value_at = [&](double t) { return -switching_value_at(t); };
  auto on_level = [&](double t) {
    const double value = switching_value_at(t);
    if (!width) return value > 0 ? 1.0 : value < 0 ? 0.0 : 0.5;
    return 1.0 / (1.0 + std::exp(-value / *width));
  };
  auto off_level = [&](double t) { return 1.0 - on_level(t); };

  const int points = switching_grid_points(problem);
  std::vector<double> grid_t(points + 1), grid_switching(points + 1), grid_minus(points + 1);
  for (int i = 0; i <= points; ++i) {
    grid_t[i] = tf * i / points;
    grid_switching[i] = switching_value_at(grid_t[i]);
    grid_minus[i] = -grid_switching[i];
  }
  // The burns: where c S > 0 on the grid (from root to root), plus the burns hidden
  // between grid points or blurred by the smoothing, minus the coasts hidden likewise.
  boost::math::tools::eps_tolerance<double> tol(50);
  auto root_between = [&](int i, int j) {
    std::uintmax_t iterations = 100;
    const auto r = boost::math::tools::toms748_solve(switching_value_at, grid_t[i], grid_t[j], grid_switching[i],
                                                     grid_switching[j], tol, iterations);
    return 0.5 * (r.first + r.second);
  };
  std::vector<arc> burns;
  for (int i = 0; i <= points; ++i) {
    if (grid_switching[i] <= 0) continue;
    int j = i;
    while (j < points && grid_switching[j + 1] > 0) ++j;
    burns.push_back({i == 0 ? 0.0 : root_between(i - 1, i), j == points ? tf : root_between(j, j + 1)});
    i = j;
  }
  for (const arc& a : hidden_features(switching_value_at, on_level, grid_t, grid_switching, width)) burns.push_back(a);
  burns =
      subtract(merged(burns), merged(hidden_features(minus_switching_value_at, off_level, grid_t, grid_minus, width)));

  return structure_of_burns(burns, tf);
}

}  // namespace

burn_structure structure_of_smoothed(const shooting_problem& shooting, const vecx& unknowns, double width) {
  return structure_at(shooting, unknowns, width);
}

burn_structure exact_structure(const shooting_problem& shooting, const vecx& unknowns) {
  return structure_at(shooting, unknowns, std::nullopt);
}

burn_structure insert_violated_arcs(const shooting_problem& shooting, const vecx& unknowns,
                                    const burn_structure& structure) {
  const transfer_problem& problem = shooting.problem();
  const double tf = problem.duration_s;
  const constant_mass_switching switching_value_at(shooting, unknowns);
  const std::vector<arc> burns = burns_of_structure(structure, tf);
  std::vector<arc> coasts;
  double t = 0;
  for (const arc& b : burns) {
    if (b.start_s > t) coasts.push_back({t, b.start_s});
    t = b.end_s;
  }
  if (t < tf) coasts.push_back({t, tf});
  double shortest_burn = tf, shortest_coast = tf;
  for (const arc& b : burns) shortest_burn = std::min(shortest_burn, b.end_s - b.start_s);
  for (const arc& k : coasts) shortest_coast = std::min(shortest_coast, k.end_s - k.start_s);
  const int points = switching_grid_points(problem);
  // The worst point of `f` (cS on a coast, -cS on a burn) inside an arc, if f > 0 there:
  // a new arc of a quarter of the shorter of the violated region and `typical`.
  auto violation = [&](const arc& a, double sign, double typical, std::vector<arc>& out) {
    const int first = static_cast<int>(std::ceil(a.start_s / tf * points));
    const int last = static_cast<int>(std::floor(a.end_s / tf * points));
    double best_t = NAN, best_f = 0;
    for (int i = std::max(first, 0); i <= std::min(last, points); ++i) {
      const double ti = tf * i / points;
      const double fi = sign * switching_value_at(ti);
      if (fi > best_f) best_f = fi, best_t = ti;
    }
    if (std::isnan(best_t)) return;
    double left = best_t, right = best_t;
    const double step = tf / points;
    while (left - step > a.start_s && sign * switching_value_at(left - step) > 0) left -= step;
    while (right + step < a.end_s && sign * switching_value_at(right + step) > 0) right += step;
    const double length = 0.25 * std::min(right - left + step, typical);
    out.push_back({std::max(a.start_s, best_t - 0.5 * length), std::min(a.end_s, best_t + 0.5 * length)});
  };
  std::vector<arc> new_burns, new_coasts;
  for (const arc& k : coasts) violation(k, 1.0, shortest_burn, new_burns);
  for (const arc& b : burns) violation(b, -1.0, shortest_coast, new_coasts);
  std::vector<arc> all = burns;
  all.insert(all.end(), new_burns.begin(), new_burns.end());
  return structure_of_burns(subtract(merged(all), merged(new_coasts)), tf);
}

multi_arc_outcome solve_multi_arc(const shooting_problem& shooting, const vecx& unknowns,
                                  const burn_structure& structure, const vecx& tolerances, double switching_tolerance,
                                  const newton_settings& settings) {
  multi_arc_outcome out;
  out.structure = structure;
  out.unknowns = unknowns;
  const int nu = static_cast<int>(unknowns.size());
  const int k = static_cast<int>(structure.switch_times_s.size());
  const int size = nu + k;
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
    const vecx costate_unknowns = x.head(nu);
    const std::vector<double> times = times_of(x);
    const auto e = shooting.evaluate_structured(costate_unknowns, structure.on_at_start, times, with_jacobian);
    r.ok = e.terminal.ok;
    r.error = e.terminal.error;
    if (!r.ok) return r;
    r.residual = residual_of(e);
    if (!with_jacobian) return r;
    r.jacobian = matx::Zero(size, size);
    r.jacobian.topLeftCorner(nu, nu) = e.terminal.jacobian;
    r.jacobian.block(nu, 0, k, nu) = e.switching_jacobian;
    // d/dt_j: exact (evaluate_structured's switch-time columns, checked against central
    // differences in tests/multi_arc_test.cpp).
    r.jacobian.topRightCorner(nu, k) = e.terminal_time_jacobian;
    r.jacobian.bottomRightCorner(k, k) = e.switching_time_jacobian;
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
