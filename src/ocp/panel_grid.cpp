// The fixed panels of a transfer with the model's primer matrices at their quarter points
// and Gauss nodes (shooting_detail::panel_grid), cached per thread: the table the
// semi-analytic shooting map (ocp/burn_quadrature.cpp) and the certificate
// (solve/convex_dual.cpp) integrate on.
#include <algorithm>
#include <array>
#include <memory>
#include <vector>

#include "dynamics/planner_model.hpp"
#include "ocp/problem.hpp"
#include "ocp/shooting_detail.hpp"

namespace roeopt::shooting_detail {

std::shared_ptr<const panel_grid> make_panel_grid(const planner_model& model, const transfer_problem& problem,
                                                  double tau_final, double panel,
                                                  const std::vector<double>& breaks_tau) {
  struct cache_entry {
    planner_model_kind kind;
    double a, theta0, e, i, raan, omega, duration, tau_final, panel;
    int dimension;
    vec6 reference;
    std::vector<double> breaks;
    std::shared_ptr<const panel_grid> value;
  };
  thread_local std::vector<cache_entry> cache;
  const chief_orbit& c = problem.chief;
  const vec6 reference = problem.planner_reference_roe_m();
  // The Keplerian plant's A and B depend on n and theta0 alone (model.md sec. 3): its
  // grid is the same double for every RAAN (the RAAN axis of a sweep builds it once).
  // The J2 and eccentric models pass the RAAN through Cartesian conversions, whose
  // rounding it changes: keyed by it.
  const double raan = problem.model == planner_model_kind::keplerian ? 0.0 : c.raan_rad;
  for (auto it = cache.begin(); it != cache.end(); ++it) {
    const cache_entry& e = *it;
    if (e.kind == problem.model && e.a == c.semi_major_axis_m && e.theta0 == c.theta0_rad && e.e == c.eccentricity &&
        e.i == c.inclination_rad && e.raan == raan && e.omega == c.arg_perigee_rad &&
        e.duration == problem.duration_s && e.tau_final == tau_final && e.panel == panel &&
        e.dimension == problem.dimension && e.reference == reference && e.breaks == breaks_tau) {
      // Least recently used out: the plain grid, read by every cut one, stays.
      std::rotate(it, it + 1, cache.end());
      return cache.back().value;
    }
  }
  // Cut at breaks: the uncut panels are the plain grid's (cached), the cut ones new.
  std::shared_ptr<const panel_grid> plain;
  if (!breaks_tau.empty()) plain = make_panel_grid(model, problem, tau_final, panel);
  auto grid = std::make_shared<panel_grid>();
  grid->panel = panel;
  grid->bounds.push_back(0.0);
  for (int k = 1; k * panel < tau_final * (1 - 1e-12); ++k) grid->bounds.push_back(k * panel);
  for (double b : breaks_tau)
    if (b > 0 && b < tau_final) grid->bounds.push_back(b);
  std::sort(grid->bounds.begin(), grid->bounds.end());
  grid->bounds.erase(std::unique(grid->bounds.begin(), grid->bounds.end()), grid->bounds.end());
  grid->bounds.push_back(tau_final);
  const double n = model.mean_motion();
  std::size_t j_plain = 0;  // the plain panel that starts at or before t1
  for (std::size_t k = 0; k + 1 < grid->bounds.size(); ++k) {
    const double t1 = grid->bounds[k], t2 = grid->bounds[k + 1];
    if (plain) {
      while (j_plain + 1 < plain->panels() && plain->bounds[j_plain + 1] <= t1) ++j_plain;
      if (plain->bounds[j_plain] == t1 && plain->bounds[j_plain + 1] == t2) {
        grid->checks.push_back(plain->checks[j_plain]);
        grid->nodes.push_back(plain->nodes[j_plain]);
        continue;
      }
    }
    std::array<primer_point, 5> checks;
    for (int j = 0; j <= 4; ++j) {
      primer_point& point = checks[static_cast<std::size_t>(j)];
      point.tau = j == 4 ? t2 : t1 + (t2 - t1) * j / 4;
      mat36 map;
      model.primer_maps(point.tau / n, map, point.rate);
      point.g = n * map;
    }
    grid->checks.push_back(checks);
    std::array<mat36, 8> nodes;
    const double half = 0.5 * (t2 - t1), mid = 0.5 * (t1 + t2);
    for (std::size_t j = 0; j < gauss_nodes.size(); ++j)
      nodes[j] = n * model.primer_map((mid + half * gauss_nodes[j]) / n);
    grid->nodes.push_back(nodes);
  }
  // Eight entries: a restricted solve holds the shooting's grid (cut at nu's edges), the
  // certificate's (cut at its breaks too) and the unrestricted reference's.
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.push_back({problem.model, c.semi_major_axis_m, c.theta0_rad, c.eccentricity, c.inclination_rad, raan,
                   c.arg_perigee_rad, problem.duration_s, tau_final, panel, problem.dimension, reference, breaks_tau,
                   grid});
  return grid;
}

}  // namespace roeopt::shooting_detail
