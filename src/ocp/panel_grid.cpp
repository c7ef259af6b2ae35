// The fixed panels of a transfer with the model's primer matrices at their quarter points
// and Gauss nodes (shooting_detail::panel_grid), cached per thread: the table the
// semi-analytic shooting map (ocp/burn_quadrature.cpp) and the certificate
// (solve/convex_dual.cpp) integrate on.
#include <array>
#include <memory>
#include <vector>

#include "dynamics/planner_model.hpp"
#include "ocp/problem.hpp"
#include "ocp/shooting_detail.hpp"

namespace roeopt::shooting_detail {

std::shared_ptr<const panel_grid> make_panel_grid(const planner_model& model, const transfer_problem& problem,
                                                  double tau_final, double panel) {
  struct cache_entry {
    planner_model_kind kind;
    double a, theta0, e, i, raan, omega, duration, tau_final, panel;
    int dimension;
    vec6 reference;
    std::shared_ptr<const panel_grid> value;
  };
  thread_local std::vector<cache_entry> cache;
  const chief_orbit& c = problem.chief;
  const vec6 reference = problem.planner_reference_roe_m();
  for (const auto& e : cache)
    if (e.kind == problem.model && e.a == c.semi_major_axis_m && e.theta0 == c.theta0_rad && e.e == c.eccentricity &&
        e.i == c.inclination_rad && e.raan == c.raan_rad && e.omega == c.arg_perigee_rad &&
        e.duration == problem.duration_s && e.tau_final == tau_final && e.panel == panel &&
        e.dimension == problem.dimension && e.reference == reference)
      return e.value;
  auto grid = std::make_shared<panel_grid>();
  grid->panel = panel;
  grid->bounds.push_back(0.0);
  for (int k = 1; k * panel < tau_final * (1 - 1e-12); ++k) grid->bounds.push_back(k * panel);
  grid->bounds.push_back(tau_final);
  const double n = model.mean_motion();
  for (std::size_t k = 0; k + 1 < grid->bounds.size(); ++k) {
    const double t1 = grid->bounds[k], t2 = grid->bounds[k + 1];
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
  if (cache.size() >= 4) cache.erase(cache.begin());
  cache.push_back({problem.model, c.semi_major_axis_m, c.theta0_rad, c.eccentricity, c.inclination_rad, c.raan_rad,
                   c.arg_perigee_rad, problem.duration_s, tau_final, panel, problem.dimension, reference, grid});
  return grid;
}

}  // namespace roeopt::shooting_detail
