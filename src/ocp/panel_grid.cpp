// The fixed panels of a transfer with the model's primer matrices at their quarter points
// and Gauss nodes (shooting_detail::panel_grid), cached per thread: the table the
// semi-analytic shooting map (ocp/burn_quadrature.cpp) and the certificate
// (solve/convex_dual.cpp) integrate on.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "dynamics/planner_model.hpp"
#include "ocp/problem.hpp"
#include "ocp/legendre_fit.hpp"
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
  // Cut at breaks: the uncut panels are the plain grid's (cached; their rows shared), the
  // cut ones new.
  std::shared_ptr<const panel_grid> plain;
  if (!breaks_tau.empty()) plain = make_panel_grid(model, problem, tau_final, panel);
  auto grid = std::make_shared<panel_grid>();
  grid->panel = panel;
  grid->plain = plain;
  grid->bounds.push_back(0.0);
  for (int k = 1; k * panel < tau_final * (1 - 1e-12); ++k) grid->bounds.push_back(k * panel);
  for (double b : breaks_tau)
    if (b > 0 && b < tau_final) grid->bounds.push_back(b);
  std::sort(grid->bounds.begin(), grid->bounds.end());
  grid->bounds.erase(std::unique(grid->bounds.begin(), grid->bounds.end()), grid->bounds.end());
  grid->bounds.push_back(tau_final);
  const std::size_t count = grid->bounds.size() - 1;
  // The plain panel of each panel, or none where it is cut.
  constexpr std::size_t cut = static_cast<std::size_t>(-1);
  std::vector<std::size_t> shared(count, cut);
  std::size_t own = count;
  if (plain) {
    std::size_t j_plain = 0;  // the plain panel that starts at or before t1
    for (std::size_t k = 0; k < count; ++k) {
      const double t1 = grid->bounds[k], t2 = grid->bounds[k + 1];
      while (j_plain + 1 < plain->panels() && plain->bounds[j_plain + 1] <= t1) ++j_plain;
      if (plain->bounds[j_plain] == t1 && plain->bounds[j_plain + 1] == t2) {
        shared[k] = j_plain;
        --own;
      }
    }
  }
  // Reserved whole: the rows point into these.
  grid->own_checks.reserve(own);
  grid->own_nodes.reserve(own);
  grid->checks.rows.reserve(count);
  grid->nodes.rows.reserve(count);
  const double n = model.mean_motion();
  for (std::size_t k = 0; k < count; ++k) {
    if (shared[k] != cut) {
      grid->checks.rows.push_back(plain->checks.rows[shared[k]]);
      grid->nodes.rows.push_back(plain->nodes.rows[shared[k]]);
      continue;
    }
    const double t1 = grid->bounds[k], t2 = grid->bounds[k + 1];
    std::array<primer_point, 5>& checks = grid->own_checks.emplace_back();
    for (int j = 0; j <= 4; ++j) {
      primer_point& point = checks[static_cast<std::size_t>(j)];
      point.tau = j == 4 ? t2 : t1 + (t2 - t1) * j / 4;
      mat36 map;
      model.primer_maps(point.tau / n, map, point.rate);
      point.g = n * map;
    }
    grid->checks.rows.push_back(&checks);
    std::array<mat36, 8>& nodes = grid->own_nodes.emplace_back();
    const double half = 0.5 * (t2 - t1), mid = 0.5 * (t1 + t2);
    for (std::size_t j = 0; j < gauss_nodes.size(); ++j)
      nodes[j] = n * model.primer_map((mid + half * gauss_nodes[j]) / n);
    grid->nodes.rows.push_back(&nodes);
  }
  // A restricted solve holds the shooting's grid (cut at nu's edges), the certificate's
  // (cut at its breaks too) and the unrestricted reference's; a sweep over a shadow's axis
  // (RAAN, epoch) meets each shadow again at its next thrust only after every other
  // shadow of the axis. So up to 128 entries and grid_cache_panels panels (about 2.6 kB a
  // panel: 21 MB a thread at most), the least recently used out first. A grid's panels are
  // its own rows (a shared row is a pointer) and, for a cut grid whose plain grid has left
  // the cache but lives on in it, that plain grid's (counted once).
  constexpr std::size_t grid_cache_panels = 8192;
  cache.push_back({problem.model, c.semi_major_axis_m, c.theta0_rad, c.eccentricity, c.inclination_rad, raan,
                   c.arg_perigee_rad, problem.duration_s, tau_final, panel, problem.dimension, reference, breaks_tau,
                   grid});
  const auto held_panels = [] {  // cache: thread_local, not captured
    std::vector<const panel_grid*> cached, outside;
    for (const auto& e : cache) cached.push_back(e.value.get());
    std::size_t panels = 0;
    for (const auto& e : cache) {
      panels += e.value->own_checks.size();
      const panel_grid* p = e.value->plain.get();
      if (p && std::find(cached.begin(), cached.end(), p) == cached.end() &&
          std::find(outside.begin(), outside.end(), p) == outside.end()) {
        outside.push_back(p);
        panels += p->own_checks.size();
      }
    }
    return panels;
  };
  while (cache.size() > 1 && (cache.size() > 128 || held_panels() > grid_cache_panels)) cache.erase(cache.begin());
  return grid;
}

namespace {

using piece = thrust_availability::piece;

bool same_pieces(const std::vector<piece>& a, const std::vector<piece>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const piece& x, const piece& y) {
    return x.t0_s == y.t0_s && x.t1_s == y.t1_s && x.kind == y.kind && x.legendre == y.legendre;
  });
}

// integral of nu P_i(x) from t1 to upper [rad], i = 0..7, x the span panel [t1, t2]'s
// coordinate: the 8-point rule on each piece's part of [t1, upper], exact for the
// degree-14 product of a piece's series and P_i (nu clamped to [0, 1] at the rule's
// nodes, as the per-piece quadrature evaluates it).
std::array<double, 8> legendre_moments(const std::vector<piece>& pieces, double n, double t1, double t2, double upper) {
  std::array<double, 8> moments{};
  const double half = 0.5 * (t2 - t1), mid = 0.5 * (t1 + t2);
  for (const piece& p : pieces) {
    const double a = std::max(t1, n * p.t0_s), b = std::min(upper, n * p.t1_s);
    if (!(b > a) || p.kind == thrust_availability::level::none) continue;
    const double half_ab = 0.5 * (b - a), mid_ab = 0.5 * (a + b);
    for (std::size_t m = 0; m < gauss_nodes.size(); ++m) {
      const double tau = mid_ab + half_ab * gauss_nodes[m];
      const double weight = half_ab * gauss_weights[m] * p.value(tau / n);
      const double x = (tau - mid) / half;
      double p_prev = 1, p_cur = x;
      moments[0] += weight;
      moments[1] += weight * x;
      for (std::size_t j = 1; j + 1 < 8; ++j) {
        const double jd = static_cast<double>(j);
        const double next = ((2.0 * jd + 1.0) * x * p_cur - jd * p_prev) / (jd + 1.0);
        moments[j + 1] += weight * next;
        p_prev = p_cur;
        p_cur = next;
      }
    }
  }
  return moments;
}

span_panel make_span_panel(const planner_model& model, const thrust_availability& nu, double n, double t1, double t2) {
  span_panel s;
  s.t1 = t1;
  s.t2 = t2;
  // The same expressions as make_panel_grid's for a panel [t1, t2].
  for (int j = 0; j <= 4; ++j) {
    primer_point& point = s.checks[static_cast<std::size_t>(j)];
    point.tau = j == 4 ? t2 : t1 + (t2 - t1) * j / 4;
    mat36 map;
    model.primer_maps(point.tau / n, map, point.rate);
    point.g = n * map;
  }
  const double half = 0.5 * (t2 - t1), mid = 0.5 * (t1 + t2);
  for (std::size_t j = 0; j < gauss_nodes.size(); ++j) {
    const double tau = mid + half * gauss_nodes[j];
    s.nodes[j] = n * model.primer_map(tau / n);
    s.used[j] = n * nu.integral(t1 / n, tau / n);
  }
  // w_j = sum_i T(i, j) M_i: l_j's Legendre coefficients are T's column j
  // (legendre_from_nodes), M_i the moments above.
  const auto& t = legendre_from_nodes();
  for (std::size_t q = 0; q < 4; ++q) {
    const double upper = s.checks[q + 1].tau;
    const auto moments = legendre_moments(nu.pieces(), n, t1, t2, upper);
    for (std::size_t j = 0; j < 8; ++j) {
      double w = 0;
      for (std::size_t i = 0; i < 8; ++i) w += t[i][j] * moments[i];
      s.weights[q][j] = w;
    }
    s.used_to[q] = n * nu.integral(t1 / n, upper / n);
  }
  return s;
}

}  // namespace

std::shared_ptr<const penumbra_spans> make_penumbra_spans(const planner_model& model, const availability_view& nu,
                                                          const std::shared_ptr<const panel_grid>& grid) {
  if (!nu.active()) return nullptr;
  const std::vector<piece>& pieces = nu.nu->pieces();
  struct cache_entry {
    std::shared_ptr<const panel_grid> grid;  // held: its address cannot be reused while cached
    double n;
    std::vector<piece> pieces;
    std::shared_ptr<const penumbra_spans> value;
  };
  thread_local std::vector<cache_entry> cache;
  for (auto it = cache.begin(); it != cache.end(); ++it) {
    if (it->grid == grid && it->n == nu.n && same_pieces(it->pieces, pieces)) {
      std::rotate(it, it + 1, cache.end());
      return cache.back().value;
    }
  }
  auto spans = std::make_shared<penumbra_spans>();
  spans->starting_at.assign(grid->panels(), -1);
  const std::vector<double>& bounds = grid->bounds;
  const double h = grid->panel;
  const auto regular = [h](double tau) { return std::round(tau / h) * h == tau; };
  const double n = nu.n;
  for (const auto& [i, last] : nu.nu->partial_runs()) {
    const double s0 = i == 0 ? 0.0 : n * pieces[i].t0_s;
    const double s1 = last + 1 == pieces.size() ? bounds.back() : n * pieces[last].t1_s;
    auto first = std::lower_bound(bounds.begin(), bounds.end(), s0);
    if (first == bounds.end() || *first != s0) continue;  // not a bound of the grid: per piece
    std::size_t k = static_cast<std::size_t>(first - bounds.begin());
    while (k < grid->panels() && bounds[k] < s1) {
      std::size_t end = k + 1;
      while (end < grid->panels() && bounds[end] < s1 && !regular(bounds[end])) ++end;
      // A panel of one piece gains nothing: it stays the per-piece quadrature's.
      if (end - k >= 2) {
        span_panel s = make_span_panel(model, *nu.nu, n, bounds[k], bounds[end]);
        s.fine_begin = k;
        s.fine_end = end;
        for (std::size_t f = k; f < end; ++f) {
          const double a = bounds[f], b = bounds[f + 1];
          const piece& p = *nu.piece_from(a);
          const double a_s = a / n, b_s = b / n;
          s.piece_used.push_back(n * (b_s > a_s ? p.antiderivative(b_s) - p.antiderivative(a_s) : 0.0));
        }
        spans->starting_at[k] = static_cast<int>(spans->panels.size());
        spans->panels.push_back(s);
      }
      k = end;
    }
  }
  // As many as the grids' cache holds grids of one shadow (two), for a sweep's axis of shadows.
  if (cache.size() >= 64) cache.erase(cache.begin());
  cache.push_back({grid, n, pieces, spans});
  return spans;
}

}  // namespace roeopt::shooting_detail
