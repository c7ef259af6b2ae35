#include "solve/isp_trade.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "core/constants.hpp"
#include "solve/convex_dual.hpp"
#include "solve/truth_check.hpp"

namespace roeopt {

namespace {

constexpr double golden = 0.6180339887498949;  // (sqrt 5 - 1) / 2

// The maximum of f on [a, b] by golden section, to (b - a) <= tolerance * |midpoint|;
// f is unimodal there (or the search ends at the better end).
template <class F>
double golden_maximum(F&& f, double a, double b, double tolerance) {
  double c = b - golden * (b - a), d = a + golden * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tolerance * std::abs(0.5 * (a + b))) {
    if (fc >= fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - golden * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + golden * (b - a);
      fd = f(d);
    }
  }
  return fc >= fd ? c : d;
}

}  // namespace

double eq91_payload_fraction(double c_over_dv, double k) {
  const double spent = -std::expm1(-1 / c_over_dv);  // 1 - e^(-dV/c), the propellant fraction
  return 1 - spent - k * c_over_dv * c_over_dv * spent;
}

double eq91_optimal_c_over_dv(double k) {
  if (!(k > 0) || !std::isfinite(k)) return NAN;
  // The fraction dips below 0 near x = 0 (e^(-1/x) vanishes faster than K x^2 grows),
  // peaks once, and falls as -K x for large x: the scan finds the peak's cell.
  constexpr int scan = 400;
  const double lo = std::log(1e-2), hi = std::log(1e6);
  int best = 0;
  double best_value = -INFINITY;
  for (int i = 0; i <= scan; ++i) {
    const double value = eq91_payload_fraction(std::exp(lo + (hi - lo) * i / scan), k);
    if (value > best_value) best_value = value, best = i;
  }
  const double a = lo + (hi - lo) * std::max(best - 1, 0) / scan, b = lo + (hi - lo) * std::min(best + 1, scan) / scan;
  const double log_x = golden_maximum([k](double s) { return eq91_payload_fraction(std::exp(s), k); }, a, b, 1e-14);
  return std::exp(log_x);
}

double eq91_vanishing_k() {
  static const double value = [] {
    double lo = 0.1, hi = 2.0;  // the optimum's fraction is positive at 0.1, negative at 2
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (eq91_payload_fraction(eq91_optimal_c_over_dv(mid), mid) > 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }();
  return value;
}

namespace {

class trade_solver {
 public:
  trade_solver(const transfer_problem& problem, const solver_options& options, isp_trade_result& out)
      : m_problem(problem), m_options(options), m_out(out) {}

  // The point at `isp_s`, solved once (warm-started from the nearest converged point).
  const isp_trade_point& at(double isp_s, bool from_search) {
    if (auto it = m_points.find(isp_s); it != m_points.end()) return it->second;
    transfer_problem p = m_problem;
    p.exhaust_velocity_mps = isp_s * constants::g0;
    p.thrust_N = p.power->thrust_N(p.exhaust_velocity_mps);
    const solve_result r = solve(p, m_options, nearest_guess(isp_s));
    ++m_out.solves;
    isp_trade_point point;
    point.isp_s = isp_s;
    point.thrust_N = p.thrust_N;
    point.status = r.status;
    point.from_search = from_search;
    if (r.status == solve_status::converged) {
      point.propellant_kg = r.propellant_kg;
      point.payload_kg = r.payload_kg;
      point.delta_v_mps = r.delta_v_mps;
      point.burn_time_s = r.burn_time_s;
      m_guesses[isp_s] = r.as_guess();
    }
    return m_points.emplace(isp_s, point).first->second;
  }
  // The payload at `isp_s`, -inf where the transfer is not solved.
  double payload(double isp_s, bool from_search) {
    const isp_trade_point& point = at(isp_s, from_search);
    return point.status == solve_status::converged ? point.payload_kg : -INFINITY;
  }
  std::optional<costate_guess> guess_at(double isp_s) const {
    if (auto it = m_guesses.find(isp_s); it != m_guesses.end()) return it->second;
    return std::nullopt;
  }
  std::vector<isp_trade_point> curve() const {
    std::vector<isp_trade_point> out;
    for (const auto& [isp, point] : m_points) out.push_back(point);
    return out;
  }

 private:
  std::optional<costate_guess> nearest_guess(double isp_s) const {
    if (m_guesses.empty()) return std::nullopt;
    auto above = m_guesses.lower_bound(isp_s);
    if (above == m_guesses.begin()) return above->second;
    auto below = std::prev(above);
    if (above == m_guesses.end() || isp_s / below->first < above->first / isp_s) return below->second;
    return above->second;
  }

  const transfer_problem& m_problem;
  const solver_options& m_options;
  isp_trade_result& m_out;
  std::map<double, isp_trade_point> m_points;
  std::map<double, costate_guess> m_guesses;
};

}  // namespace

isp_trade_result isp_trade(const transfer_problem& problem, const solver_options& options,
                           const isp_trade_options& trade) {
  if (!problem.power) throw std::invalid_argument("isp trade: the problem has no power supply (deputy.power_W)");
  problem.validate();
  options.validate();
  if (trade.grid_points < 3) throw std::invalid_argument("isp trade: at least 3 grid points");
  if (!(trade.relative_tolerance > 0 && trade.relative_tolerance < 1))
    throw std::invalid_argument("isp trade: the relative tolerance must be in (0, 1)");
  const bool given_range = !std::isnan(trade.isp_low_s) || !std::isnan(trade.isp_high_s);
  if (given_range && !(trade.isp_low_s > 0 && trade.isp_high_s > trade.isp_low_s && std::isfinite(trade.isp_high_s)))
    throw std::invalid_argument("isp trade: the Isp range must be LO:HI with 0 < LO < HI");

  isp_trade_result out;
  const power_supply& power = *problem.power;
  out.generator_mass_kg = power.generator_mass_kg();
  // The reach limit is the constant-mass companion's (model.md sec. 6): the same at
  // every Isp, so the edge is where the thrust 2 eta_e P / c meets it.
  const convex_companion companion(problem, options.dual_quadrature_nodes_per_rev);
  const auto reach = companion.minimum_thrust();
  if (!reach.ok || !(reach.thrust_N > 0)) {
    out.message =
        reach.ok ? "the transfer needs no thrust (free drift): no Isp trade" : "could not compute the minimum thrust";
    return out;
  }
  out.min_thrust_N = reach.thrust_N;
  out.min_thrust_bracket_N = reach.bracket_N;
  const double isp_of_thrust = 2 * power.jet_power_W() / constants::g0;  // Isp = this / T
  out.feasibility_edge_isp_s = isp_of_thrust / reach.thrust_N;
  out.feasibility_edge_bracket_isp_s = {isp_of_thrust / reach.bracket_N[1], isp_of_thrust / reach.bracket_N[0]};
  const double low = given_range ? trade.isp_low_s : out.feasibility_edge_isp_s / 10;
  const double high = given_range ? trade.isp_high_s : out.feasibility_edge_isp_s * 1.05;

  trade_solver solver(problem, options, out);
  std::vector<double> grid;
  for (int i = 0; i < trade.grid_points; ++i)
    grid.push_back(low * std::pow(high / low, static_cast<double>(i) / (trade.grid_points - 1)));
  int best = -1;
  double best_payload = -INFINITY;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const double value = solver.payload(grid[i], false);
    if (value > best_payload) best_payload = value, best = static_cast<int>(i);
  }
  if (best < 0) {
    out.curve = solver.curve();
    out.message = "no Isp of the grid gives a solved transfer";
    return out;
  }
  // The bracket: the best grid point's neighbours; above it, no further than the Isp
  // proven reachable (the edge's lower end), where an unreachable neighbour lies.
  const auto b = static_cast<std::size_t>(best);
  double a_isp = b > 0 ? grid[b - 1] : grid[b];
  double b_isp = b + 1 < grid.size() ? grid[b + 1] : grid[b];
  if (b + 1 < grid.size() && !(solver.payload(grid[b + 1], false) > -INFINITY))
    b_isp = std::max(grid[b], std::min(b_isp, out.feasibility_edge_bracket_isp_s[0]));
  if (b_isp > a_isp)
    golden_maximum([&](double isp) { return solver.payload(isp, true); }, a_isp, b_isp, trade.relative_tolerance);
  out.curve = solver.curve();
  for (const isp_trade_point& point : out.curve)
    if (point.status == solve_status::converged && !(point.payload_kg <= out.optimum.payload_kg)) out.optimum = point;
  out.optimum_guess = solver.guess_at(out.optimum.isp_s);
  out.ok = true;
  if (out.optimum.isp_s == grid.front() || out.optimum.isp_s == grid.back())
    out.message = "the optimum is at an end of the Isp range: it may lie outside (widen --isp)";

  // Eq. 91 at the exact optimum's delta-v and burn time.
  isp_trade_closed_form& cf = out.closed_form;
  cf.delta_v_mps = out.optimum.delta_v_mps;
  cf.burn_time_s = out.optimum.burn_time_s;
  const double sized = power.specific_mass_kg_per_W * cf.delta_v_mps * cf.delta_v_mps / (2 * power.efficiency);
  cf.k = sized / cf.burn_time_s;
  cf.c_over_dv = eq91_optimal_c_over_dv(cf.k);
  cf.isp_s = cf.c_over_dv * cf.delta_v_mps / constants::g0;
  cf.payload_kg = problem.mass_kg * eq91_payload_fraction(cf.c_over_dv, cf.k);
  cf.min_duration_s = sized / eq91_vanishing_k();
  if (!(cf.k > 0))
    out.message += std::string(out.message.empty() ? "" : "; ") +
                   "specific_mass_kg_per_W is 0: eq. 91 has no optimum (no generator mass to trade)";
  return out;
}

solve_result solve_at_optimal_isp(const transfer_problem& problem, const solver_options& options,
                                  const truth_options& truth) {
  const isp_trade_result trade = isp_trade(problem, options);
  if (!trade.ok) {
    solve_result r;
    const bool unreachable = !trade.curve.empty() &&
                             std::all_of(trade.curve.begin(), trade.curve.end(),
                                         [](const isp_trade_point& p) { return p.status == solve_status::infeasible; });
    r.status = unreachable ? solve_status::infeasible : solve_status::failed;
    r.termination = unreachable ? termination_type::infeasible : termination_type::not_converged;
    r.message = "isp trade: " + trade.message;
    r.min_thrust_N = trade.min_thrust_N;
    r.min_thrust_bracket_N = trade.min_thrust_bracket_N;
    return r;
  }
  transfer_problem at = problem;
  at.exhaust_velocity_mps = trade.optimum.isp_s * constants::g0;
  at.thrust_N = at.power->thrust_N(at.exhaust_velocity_mps);
  return solve_with_truth(at, options, trade.optimum_guess, truth);
}

}  // namespace roeopt
