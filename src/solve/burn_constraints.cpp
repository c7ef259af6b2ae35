#include "solve/burn_constraints.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "dynamics/thrust_availability.hpp"
#include "solve/damped_newton.hpp"
#include "solve/duty_bound.hpp"
#include "solve/fixed_steering.hpp"
#include "solve/solve_steps.hpp"
#include "solve/verification.hpp"

namespace roeopt {

namespace {

// removal: an arc of the unconstrained optimum being removed, its length continued to
// removal_length_s before its neighbours are merged (a homotopy, not a constraint).
// split_coast: a coast inserted into a burn longer than max_burn_s to split it, held at
// min_coast_s, or at removal_length_s where min_coast_s is 0 (switch times must stay
// distinct: the pieces' trajectory is then the unsplit burn's to 1 ms of thrust).
enum class hold_kind { min_burn, min_coast, max_burn, removal, split_coast };
constexpr double removal_length_s = 1e-3;
const char* to_text(hold_kind kind) {
  switch (kind) {
    case hold_kind::min_burn: return "min_burn";
    case hold_kind::min_coast: return "min_coast";
    case hold_kind::max_burn: return "max_burn";
    case hold_kind::removal: return "removal";
    case hold_kind::split_coast: return "min_coast";
  }
  return "";
}

// One arc of a schedule: [start, end], burn or coast, perhaps held at a limit.
struct arc {
  double start = 0, end = 0;
  bool burn = false;
  std::optional<hold_kind> hold;
  // The length a held arc is solved at: its limit, or a step of the continuation towards it.
  double target = NAN;
  double length() const { return end - start; }
};

std::vector<arc> arcs_of(bool on_at_start, const std::vector<double>& switches, double tf) {
  std::vector<arc> out;
  double start = 0;
  bool burn = on_at_start;
  for (std::size_t i = 0; i <= switches.size(); ++i) {
    const double end = i < switches.size() ? switches[i] : tf;
    out.push_back({start, end, burn, std::nullopt});
    start = end;
    burn = !burn;
  }
  return out;
}

// The arcs of the thrust arcs `burns` ([[start, end], ...], sorted, disjoint) over [0, tf].
std::vector<arc> arcs_of_burns(const std::vector<std::array<double, 2>>& burns, double tf) {
  std::vector<double> switches;
  for (const auto& b : burns)
    for (double t : b)
      if (t > 0 && t < tf) switches.push_back(t);
  return arcs_of(!burns.empty() && burns.front()[0] <= 0, switches, tf);
}

// Whether nu < 1 anywhere inside one of `burns`: a shadow edge would end it, or a
// penumbra lower its thrust, where the active set assumes neither.
bool shadow_touches(const thrust_availability& nu, const std::vector<std::array<double, 2>>& burns) {
  for (const auto& b : burns)
    for (const auto& p : nu.pieces())
      if (p.kind != thrust_availability::level::full && p.t1_s > b[0] && p.t0_s < b[1]) return true;
  return false;
}

// Adjacent arcs of the same kind merged (a removed burn joins its coasts); a merged arc
// keeps no hold.
std::vector<arc> merged(const std::vector<arc>& arcs) {
  std::vector<arc> out;
  for (const arc& a : arcs) {
    if (!out.empty() && out.back().burn == a.burn) {
      out.back().end = a.end;
      out.back().hold.reset();
    } else {
      out.push_back(a);
    }
  }
  return out;
}

struct operations_limits {
  double min_burn, min_coast, max_burn;
  // The duty cycle: at most max_on of burn in any window of window_s (NAN without one).
  double window = NAN, max_on = NAN;
  bool duty() const { return std::isfinite(window); }
  double limit_of(hold_kind kind) const {
    switch (kind) {
      case hold_kind::min_burn: return min_burn;
      case hold_kind::min_coast: return min_coast;
      case hold_kind::max_burn: return max_burn;
      case hold_kind::removal: return removal_length_s;
      case hold_kind::split_coast: return std::max(min_coast, removal_length_s);
    }
    return NAN;
  }
};

// An interior coast lies between two burns (a coast at t = 0 or tf has no restart limit).
bool interior(const std::vector<arc>& arcs, std::size_t j) { return j > 0 && j + 1 < arcs.size(); }

// The limit an arc breaks, if any (a tolerance of 1e-6 s: the switch times' accuracy).
constexpr double slack_s = 1e-6;
std::optional<hold_kind> broken_limit(const std::vector<arc>& arcs, std::size_t j, const operations_limits& lim) {
  const arc& a = arcs[j];
  if (a.burn && a.length() < lim.min_burn - slack_s) return hold_kind::min_burn;
  if (a.burn && a.length() > lim.max_burn + slack_s) return hold_kind::max_burn;
  if (!a.burn && interior(arcs, j) && a.length() < lim.min_coast - slack_s) return hold_kind::min_coast;
  return std::nullopt;
}

// A duty window held at its budget. The burn time of the window [tau, tau + W] is
// piecewise linear in tau with slope [burning at tau + W] - [burning at tau], so its local
// maxima are plateaus of two kinds: (a) both edges in coasts (or at 0, tf), the window
// holding burns first..last whole (their span <= W), burn time sum of their lengths; (b)
// both edges inside burns first < last, burn time W - (the coasts between them). Either is
// linear in the switch times: (a) sum of burn lengths <= max_on, (b) sum of coast lengths
// >= W - max_on. A burn longer than W is held as (a) alone (first == last).
struct window_hold {
  int first = 0, last = 0;  // burn arcs
  bool straddling = false;  // kind (b)
  double target = NAN;      // the value it is solved at (the continuation's step), else its limit
};

// The windows' local maxima of a schedule, their burn time, and whether the configuration
// still exists (a window of W can still hold burns first..last whole, or straddle them).
struct window_maximum {
  window_hold hold;
  double on_s = 0;
};
double window_value(const std::vector<arc>& arcs, const window_hold& w, double window_s) {
  double sum = 0;
  for (int j = w.straddling ? w.first + 1 : w.first; j <= w.last; j += 2)
    sum += arcs[static_cast<std::size_t>(j)].length();
  return w.straddling ? window_s - sum : sum;
}
bool window_exists(const std::vector<arc>& arcs, const window_hold& w, double window_s, double tolerance) {
  const arc &p = arcs[static_cast<std::size_t>(w.first)], &q = arcs[static_cast<std::size_t>(w.last)];
  if (w.first == w.last) return true;
  if (!w.straddling) return q.end - p.start <= window_s + tolerance;
  return std::max(p.start, q.start - window_s) < std::min(p.end, q.end - window_s) + tolerance;
}
std::vector<window_maximum> window_maxima(const std::vector<arc>& arcs, double window_s) {
  std::vector<window_maximum> out;
  const int count = static_cast<int>(arcs.size());
  for (int p = 0; p < count; ++p) {
    if (!arcs[static_cast<std::size_t>(p)].burn) continue;
    for (int q = p; q < count; q += 2) {
      for (bool straddling : {false, true}) {
        if (straddling && q == p) continue;
        const window_hold w{p, q, straddling};
        if (!window_exists(arcs, w, window_s, 0)) continue;
        out.push_back({w, window_value(arcs, w, window_s)});
      }
    }
  }
  return out;
}

// A held constraint as a linear form in the nodes t_0 = 0, t_1..t_k, t_{k+1} = tf:
// value = sum coefficient t_node, solved at `limit`; g = sense (value - limit) >= 0 is
// the inequality whose KKT multiplier must be >= 0.
struct linear_hold {
  std::vector<std::pair<int, double>> terms;
  double limit = 0;
  double sense = 1;
};

// The held constraints of a schedule: its held arcs in arc order, then its windows.
std::vector<linear_hold> holds_of(const std::vector<arc>& arcs, const std::vector<window_hold>& windows,
                                  const operations_limits& lim) {
  std::vector<linear_hold> out;
  const auto add_arc = [](linear_hold& h, int j) {
    h.terms.push_back({j + 1, 1.0});
    h.terms.push_back({j, -1.0});
  };
  for (int j = 0; j < static_cast<int>(arcs.size()); ++j) {
    const arc& a = arcs[static_cast<std::size_t>(j)];
    if (!a.hold) continue;
    linear_hold h;
    add_arc(h, j);
    h.limit = std::isfinite(a.target) ? a.target : lim.limit_of(*a.hold);
    h.sense = *a.hold == hold_kind::max_burn ? -1.0 : 1.0;
    out.push_back(h);
  }
  for (const window_hold& w : windows) {
    linear_hold h;
    for (int j = w.straddling ? w.first + 1 : w.first; j <= w.last; j += 2) add_arc(h, j);
    h.limit = std::isfinite(w.target) ? w.target : w.straddling ? lim.window - lim.max_on : lim.max_on;
    h.sense = w.straddling ? 1.0 : -1.0;
    out.push_back(h);
  }
  return out;
}

// The switches t_1..t_k the holds touch, in order (the columns of their system).
std::vector<int> touched_switches(const std::vector<linear_hold>& holds, int k) {
  std::vector<int> touched;
  for (const auto& h : holds)
    for (const auto& [node, c] : h.terms)
      if (node >= 1 && node <= k && std::find(touched.begin(), touched.end(), node) == touched.end())
        touched.push_back(node);
  std::sort(touched.begin(), touched.end());
  return touched;
}

// The multiple-arc system of a schedule with held constraints: unknowns [u, t_1..t_k];
// rows [terminal residual, k more]: n (value - limit) per held constraint, and the
// stationarity of the switches in the directions the holds leave free. With A the
// holds' coefficients on the switches they touch and N a basis of A's null space, the
// reduced gradient of m(tf), d m(tf)/dt_i = s_i T S(t_i) (s_i = +1 where a burn ends,
// -1 where one starts), must vanish along N: sum_i N_i s_i c S(t_i) = 0 per column; a
// switch no hold touches gives c S(t_i) = 0 (a run of held arcs strictly inside (0, tf)
// gives its translation, N = ones). The KKT multipliers then follow from the whole
// gradient (multipliers()).
struct arc_system {
  struct row {
    enum type { free_switch, held, stationary };
    type kind = free_switch;
    int node = 0;                               // free_switch: the switch (1..k)
    linear_hold hold;                           // held
    std::vector<std::pair<int, double>> nodes;  // stationary: (switch, N_i s_i)
    double weight = 1;                          // stationary: sum |N_i| (its tolerance's scale)
  };
  bool on_at_start = false;
  int k = 0;
  std::vector<row> rows;
  bool valid = false;
};

int switch_sign(const std::vector<arc>& arcs, int i) { return arcs[static_cast<std::size_t>(i - 1)].burn ? 1 : -1; }

arc_system system_of(const std::vector<arc>& arcs, const std::vector<window_hold>& windows,
                     const operations_limits& lim) {
  arc_system sys;
  sys.on_at_start = arcs.front().burn;
  sys.k = static_cast<int>(arcs.size()) - 1;
  const int k = sys.k;
  const std::vector<linear_hold> holds = holds_of(arcs, windows, lim);
  // The switches the holds touch, in order, and A restricted to them.
  const std::vector<int> touched = touched_switches(holds, k);
  const int m = static_cast<int>(holds.size()), nt = static_cast<int>(touched.size());
  if (m > nt) return sys;  // more holds than switches: over-determined
  for (const auto& h : holds) {
    arc_system::row r;
    r.kind = arc_system::row::held;
    r.hold = h;
    sys.rows.push_back(r);
  }
  if (m > 0) {
    matx a = matx::Zero(m, nt);
    for (int c = 0; c < m; ++c)
      for (const auto& [node, coefficient] : holds[static_cast<std::size_t>(c)].terms) {
        const auto at = std::find(touched.begin(), touched.end(), node);
        if (at != touched.end()) a(c, static_cast<int>(at - touched.begin())) += coefficient;
      }
    const Eigen::FullPivLU<matx> lu(a);
    if (lu.rank() < m) return sys;  // dependent holds (every node of a run fixed twice)
    if (nt > m) {
      const matx kernel = lu.kernel();
      for (int col = 0; col < kernel.cols(); ++col) {
        const double scale = kernel.col(col).cwiseAbs().maxCoeff();
        arc_system::row r;
        r.kind = arc_system::row::stationary;
        r.weight = 0;
        for (int t = 0; t < nt; ++t) {
          // The kernel of a matrix of +-1 entries: entries below 1e-12 are rounding.
          const double v = kernel(t, col) / scale;
          if (std::abs(v) < 1e-12) continue;
          const int node = touched[static_cast<std::size_t>(t)];
          r.nodes.push_back({node, v * switch_sign(arcs, node)});
          r.weight += std::abs(v);
        }
        sys.rows.push_back(r);
      }
    }
  }
  for (int i = 1; i <= k; ++i)
    if (std::find(touched.begin(), touched.end(), i) == touched.end()) {
      arc_system::row r;
      r.kind = arc_system::row::free_switch;
      r.node = i;
      sys.rows.push_back(r);
    }
  sys.valid = static_cast<int>(sys.rows.size()) == k;
  return sys;
}

struct arc_solution {
  bool converged = false;
  vecx unknowns;  // shooting unknowns u
  std::vector<double> switches;
  structured_evaluation at;  // the propagation at the solution
  int iterations = 0;
  std::string message;
};

// known: a solution already propagated (its `at` with the Jacobian); where it is the
// start (the same unknowns, switch times and first arc), Newton's first evaluation is
// taken from it instead of propagating again: the step of a continuation starts where
// the last one converged. The solution's own `at` carries the Jacobian for that reason.
arc_solution solve_arc_system(const shooting_problem& shooting, const solver_options& options, const vecx& start_u,
                              const std::vector<arc>& arcs, const std::vector<window_hold>& windows,
                              const operations_limits& lim, int max_iterations, const vecx* offset = nullptr,
                              vecx* residual_at_start = nullptr, const arc_solution* known = nullptr,
                              bool waypoint = false) {
  arc_solution out;
  const arc_system sys = system_of(arcs, windows, lim);
  if (!sys.valid) {
    out.message = "the held constraints fix every switch";
    return out;
  }
  const int nu = static_cast<int>(start_u.size());
  const int k = sys.k;
  const int size = nu + k;
  const double tf = shooting.problem().duration_s;
  const double n = shooting.problem().chief.mean_motion_rad_s;
  vecx z(size);
  z.head(nu) = start_u;
  for (int i = 0; i < k; ++i) z(nu + i) = arcs[static_cast<std::size_t>(i)].end;
  const auto node = [&](const vecx& x, int i) { return i == 0 ? 0.0 : i == k + 1 ? tf : x(nu + i - 1); };
  const auto sorted = [&](const vecx& x) {
    for (int i = 0; i <= k; ++i)
      if (!(node(x, i + 1) > node(x, i))) return false;
    return true;
  };
  const auto rows_of = [&](const vecx& x, const structured_evaluation& e) {
    vecx r(size);
    r.head(nu) = e.terminal.residual;
    for (int q = 0; q < k; ++q) {
      const auto& row = sys.rows[static_cast<std::size_t>(q)];
      double v = 0;
      if (row.kind == arc_system::row::free_switch) v = e.switching[static_cast<std::size_t>(row.node - 1)];
      if (row.kind == arc_system::row::held) {
        for (const auto& [i, c] : row.hold.terms) v += c * node(x, i);
        v = n * (v - row.hold.limit);
      }
      if (row.kind == arc_system::row::stationary)
        for (const auto& [i, s] : row.nodes) v += s * e.switching[static_cast<std::size_t>(i - 1)];
      r(nu + q) = v;
    }
    if (offset) r -= *offset;
    return r;
  };
  const auto times_of = [&](const vecx& x) { return std::vector<double>(x.data() + nu, x.data() + size); };
  // The start's residual, propagated with the Jacobian: `out` then carries that
  // propagation (out.at, with converged set as for a solution) for the homotopy's first
  // step, which starts there and would otherwise propagate the same point again.
  if (residual_at_start) {
    out.at = shooting.evaluate_structured(start_u, sys.on_at_start, times_of(z), true);
    out.message = out.at.terminal.ok ? "" : out.at.terminal.error;
    if (!out.at.terminal.ok) return out;
    *residual_at_start = rows_of(z, out.at);
    out.unknowns = start_u;
    out.switches = times_of(z);
    out.converged = true;
    return out;
  }
  // The propagations of the last two evaluations (the solution's is among them), and
  // the known one at the start.
  struct propagated {
    vecx x;
    structured_evaluation at;
  };
  std::vector<propagated> recent;
  const auto known_at = [&](const vecx& x, bool with_jacobian) -> const structured_evaluation* {
    for (const propagated& p : recent)
      if (p.x == x && (!with_jacobian || p.at.terminal.jacobian.size() > 0)) return &p.at;
    if (known && known->converged && known->at.terminal.jacobian.size() > 0 &&
        known->at.terminal.thrust_on_at_start == sys.on_at_start && known->unknowns == x.head(nu) &&
        known->switches == times_of(x))
      return &known->at;
    return nullptr;
  };
  const auto propagate = [&](const vecx& x, bool with_jacobian) -> const structured_evaluation& {
    if (const structured_evaluation* at = known_at(x, with_jacobian)) return *at;
    if (recent.size() == 2) recent.erase(recent.begin());
    recent.push_back({x, shooting.evaluate_structured(x.head(nu), sys.on_at_start, times_of(x), with_jacobian)});
    return recent.back().at;
  };
  const auto function = [&](const vecx& x, bool with_jacobian) {
    newton_evaluation r;
    if (!sorted(x)) {
      r.error = "switch times out of order";
      return r;
    }
    const structured_evaluation& e = propagate(x, with_jacobian);
    r.ok = e.terminal.ok;
    r.error = e.terminal.error;
    if (!r.ok) return r;
    r.residual = rows_of(x, e);
    if (!with_jacobian) return r;
    r.jacobian = matx::Zero(size, size);
    // The columns for t_j are exact (evaluate_structured's switch-time columns; the held
    // rows are linear). Forward differences took one more propagation a switch, for the
    // same answers (measured on the 35 pairs of scripts/bench-operations.sh: switch times
    // within 2e-11 s, delta-v to every printed digit).
    r.jacobian.topLeftCorner(nu, nu) = e.terminal.jacobian;
    r.jacobian.topRightCorner(nu, k) = e.terminal_time_jacobian;
    for (int q = 0; q < k; ++q) {
      const auto& row = sys.rows[static_cast<std::size_t>(q)];
      if (row.kind == arc_system::row::free_switch) {
        r.jacobian.block(nu + q, 0, 1, nu) = e.switching_jacobian.row(row.node - 1);
        r.jacobian.block(nu + q, nu, 1, k) = e.switching_time_jacobian.row(row.node - 1);
      }
      if (row.kind == arc_system::row::stationary)
        for (const auto& [i, s] : row.nodes) {
          r.jacobian.block(nu + q, 0, 1, nu) += s * e.switching_jacobian.row(i - 1);
          r.jacobian.block(nu + q, nu, 1, k) += s * e.switching_time_jacobian.row(i - 1);
        }
      if (row.kind == arc_system::row::held)
        for (const auto& [i, c] : row.hold.terms)
          if (i >= 1 && i <= k) r.jacobian(nu + q, nu + i - 1) += n * c;
    }
    return r;
  };
  vecx tolerances(size);
  tolerances.head(nu) = solve_steps::shooting_tolerances(shooting, options);
  // c S(t_i) to 1e-14 (solve/rescues.cpp's switching tolerance); a held value to 1e-9 s
  // (n 1e-9 ~ 1e-12); a stationarity row sums two or more c S values (at least 4e-14).
  for (int q = 0; q < k; ++q) {
    const auto& row = sys.rows[static_cast<std::size_t>(q)];
    tolerances(nu + q) = row.kind == arc_system::row::held         ? n * 1e-9
                         : row.kind == arc_system::row::stationary ? 1e-14 * std::max(4.0, row.weight)
                                                                   : 1e-14;
  }
  newton_settings settings = solve_steps::newton_from(options);
  // 8 bisections (a step cut to 1/256): a converging solve here never needed more on the
  // thesis cases and the operations grid, and a failing one spends most of its time on
  // them (20 gave the same plans, 1.5 times slower).
  settings.max_bisections = std::max(options.max_bisections, 8);
  settings.max_iterations = max_iterations;
  // A solve in Newton's quadratic phase at its cap is let finish: the caps above are where
  // converging solves on the thesis cases ended, and one that needs one more iteration
  // than that is not a failure (scripts/compare_answers.py --operations-grid: with 4, 12
  // plans cheaper and 4 more converged, none dearer, none lost, together with the 30
  // iterations of a single step).
  settings.quadratic_grace_iterations = 4;
  settings.least_squares_if_singular = true;
  // A least-squares minimum is left after two steps that each change E_max by under
  // 1e-9 of it: on the thesis cases' 35 operations pairs, the one solve that stalls (case
  // B 12.7 under min_coast_s 3300, E_max 4.6e7) took 15 more of its 30 iterations after
  // that, while no converging solve changed E_max by less than 3e-5 of it in a step.
  settings.stall_relative_change = 1e-9;
  // Every trial with its Jacobian: with the switch-time columns exact, a propagation
  // with the sensitivities costs 1.7 times one without, and an accepted trial (most of
  // them) needed both; the iterates are the same.
  settings.eager_jacobian = true;
  // A waypoint of a continuation (s < 1) is only the next step's start: it is not
  // polished (the polish's chord steps, and the propagation with the Jacobian its last
  // point then needs, serve the answer's reproducibility, which the last step's own
  // polish gives).
  if (waypoint) settings.polish_error = 1.0;
  const newton_outcome newton = damped_newton(function, z, tolerances, settings);
  out.iterations = newton.iterations;
  out.message = newton.message;
  out.unknowns = newton.unknowns.head(nu);
  out.switches = times_of(newton.unknowns);
  if (newton.status != newton_status::converged) return out;
  out.at = propagate(newton.unknowns, true);
  out.converged = out.at.terminal.ok;
  return out;
}

// The arcs' switch times moved to a solution's.
void take_switches(std::vector<arc>& arcs, const arc_solution& sol, double tf) {
  for (std::size_t j = 0; j < arcs.size(); ++j) {
    arcs[j].start = j == 0 ? 0.0 : sol.switches[j - 1];
    arcs[j].end = j + 1 < arcs.size() ? sol.switches[j] : tf;
  }
}

// The path both continuations below follow: s from 0 to 1 in steps, each solved from the
// last by solve_at(next, u); a converged step takes its switches into `arcs` and doubles
// the step (to at most 1), a failed one halves it from its real length (a step cut short
// by s + step > 1 included). The path is given up below smallest_step or after more than
// max_failures failures: a path that needs more crosses a change of structure.
// stop_at_vanishing_arc: also given up at a failed step after a waypoint where an arc's
// length, carried on along the line of the last step taken (its change over that step),
// reaches zero before s = 1. The path is then heading for a change of structure, an arc
// that has to go, and a shorter step only comes closer to it. A rule, measured, not
// proven (solve_homotopy).
template <class SolveAt>
arc_solution follow_path(SolveAt&& solve_at, vecx u, std::vector<arc>& arcs, double tf, double step,
                         double smallest_step, int max_failures, int& iterations, arc_solution last,
                         bool stop_at_vanishing_arc = false) {
  double s = 0;
  int failures = 0;
  std::optional<arc_solution> converged;  // the last converged step (where the next starts)
  bool vanishing = false;
  while (s < 1) {
    const double next = std::min(1.0, s + step);
    arc_solution sol = solve_at(next, u, converged ? &*converged : nullptr);
    iterations += sol.iterations;
    if (sol.converged) {
      const double taken = next - s;
      std::vector<double> lengths_before;
      if (stop_at_vanishing_arc)
        for (const arc& a : arcs) lengths_before.push_back(a.length());
      s = next;
      u = sol.unknowns;
      take_switches(arcs, sol, tf);
      converged = sol;
      last = std::move(sol);
      step = std::min(1.0, 2 * taken);
      vanishing = false;
      for (std::size_t j = 0; j < lengths_before.size(); ++j) {
        const double rate = (arcs[j].length() - lengths_before[j]) / taken;
        vanishing = vanishing || arcs[j].length() + rate * (1 - s) <= 0;
      }
    } else {
      if (vanishing) {
        last = std::move(sol);
        last.converged = false;
        last.message = "an arc vanishes along the path (" + last.message + ")";
        return last;
      }
      last = std::move(sol);
      last.converged = false;
      step = (next - s) / 2;
      if (step < smallest_step || ++failures > max_failures) return last;
    }
  }
  return last;
}

// solve_arc_system with each held constraint continued from its value in `arcs` to its
// limit: a burn of 0.5 s held at 10 s moves the target by far more than Newton's basin
// (the plan's delta-v grows 20 times), so the limit is reached in steps, each solved
// from the last, doubled after a success and halved after a failure (down to
// smallest_step; 1 makes it a single solve). A step that needs more iterations than a
// converging one takes here is halved rather than iterated further.
arc_solution solve_continued(const shooting_problem& shooting, const solver_options& options, const vecx& start_u,
                             std::vector<arc>& arcs, std::vector<window_hold>& windows, const operations_limits& lim,
                             int& iterations, double smallest_step = 1.0 / 64, const arc_solution* known = nullptr) {
  std::vector<double> from(arcs.size(), NAN), to(arcs.size(), NAN);
  for (std::size_t j = 0; j < arcs.size(); ++j)
    if (arcs[j].hold) from[j] = arcs[j].length(), to[j] = lim.limit_of(*arcs[j].hold);
  std::vector<double> window_from, window_to;
  for (const window_hold& w : windows) {
    window_from.push_back(w.straddling ? lim.window - window_value(arcs, w, lim.window)
                                       : window_value(arcs, w, lim.window));
    window_to.push_back(w.straddling ? lim.window - lim.max_on : lim.max_on);
  }
  const double tf = shooting.problem().duration_s;
  arc_solution last;
  last.message = "no step taken";
  // A step of the continuation gets the 14 iterations a converging step took at most on
  // the thesis cases and the operations grid (10 lost a plan: case C 50.9 with min_burn_s
  // 300 came back 3.6 times dearer); a single step (no continuation behind it: a merged
  // schedule solved directly) gets 30: from the unconstrained costates such a solve can
  // wander at E_max ~1e13 for 15 iterations before it falls into a root's basin (case C
  // 25.4 under min_coast_s 3300 converged at its 20th, the cap before; B 25.4 under
  // min_burn_s 200 and min_coast_s 3500 at its 23rd).
  constexpr int step_iterations = 14, single_step_iterations = 30;
  // A continuation that fails more often is crossing a change of structure (an arc about
  // to vanish) that smaller steps do not pass: on the thesis cases and the operations
  // grid, every continuation that reached its limit failed at most twice on the way.
  constexpr int max_failures = 2;
  // Without a hold there is nothing to continue: one solve, with the 30 iterations a
  // merged structure from the unconstrained costates may need.
  const bool holds =
      windows.size() > 0 || std::any_of(arcs.begin(), arcs.end(), [](const arc& a) { return a.hold.has_value(); });
  if (!holds) {
    arc_solution sol = solve_arc_system(shooting, options, start_u, arcs, windows, lim, 30, nullptr, nullptr, known);
    iterations += sol.iterations;
    if (sol.converged) take_switches(arcs, sol, tf);
    return sol;
  }
  auto held_at = [&](double next, const vecx& u, const arc_solution* start) {
    std::vector<arc> trial = arcs;
    std::vector<window_hold> trial_windows = windows;
    for (std::size_t j = 0; j < trial.size(); ++j)
      if (trial[j].hold) trial[j].target = from[j] + next * (to[j] - from[j]);
    for (std::size_t w = 0; w < windows.size(); ++w)
      trial_windows[w].target = window_from[w] + next * (window_to[w] - window_from[w]);
    return solve_arc_system(shooting, options, u, trial, trial_windows, lim,
                            smallest_step < 1 ? step_iterations : single_step_iterations, nullptr, nullptr,
                            start ? start : known, next < 1);
  };
  last = follow_path(held_at, start_u, arcs, tf, 1.0, smallest_step, max_failures, iterations, std::move(last));
  if (!last.converged) return last;
  for (auto& a : arcs) a.target = NAN;
  for (auto& w : windows) w.target = NAN;
  return last;
}

// solve_arc_system by a Newton homotopy: with r0 the system's residual at the schedule
// as it is (its switch times and start_u, every held constraint at its limit), the system
// r(z) = (1 - s) r0 is solved for s from 0 (solved by the start itself) to 1 (the system
// itself), each step from the last, doubled after a success and halved after a failure.
// It serves a start far from every solution, where the held values' continuation
// (solve_continued) has no path: a schedule whose coasts were merged, with coasts opened
// at its ends, whose terminal state is hundreds of metres off.
arc_solution solve_homotopy(const shooting_problem& shooting, const solver_options& options, const vecx& start_u,
                            std::vector<arc>& arcs, const operations_limits& lim, int& iterations) {
  for (auto& a : arcs) a.target = NAN;
  const std::vector<window_hold> none;
  vecx r0;
  // The start, propagated with its Jacobian (solve_arc_system's residual_at_start): the
  // `known` evaluation of every step that starts from start_u (the first, and its retries).
  const arc_solution start = solve_arc_system(shooting, options, start_u, arcs, none, lim, 0, nullptr, &r0);
  arc_solution last;
  last.message = start.message;
  if (r0.size() == 0) {
    if (last.message.empty()) last.message = "the homotopy's start does not propagate";
    return last;
  }
  const double tf = shooting.problem().duration_s;
  // The step limits of solve_continued's continuation: 14 iterations a step, down to
  // 1/64 of the path; but at most one failed step, where the continuation allows two (on
  // the thesis cases' 35 operations pairs no homotopy that converged took a failed step;
  // on 119 more solves, the seven cases under min_coast_s 600-4500 s and six pairs of
  // minimum burn and coast, 26 of the 124 that converged took one). And a failed step
  // after a waypoint whose line takes an arc to zero before s = 1 ends the path
  // (follow_path's stop_at_vanishing_arc): the other 362 of those 486 homotopies fail,
  // most with an arc shrinking step by step towards zero (case B 12.7 under min_coast_s
  // 3300: 1135, 817, 142 s at s = 0, 0.25, 0.75, then a failed step). Both are rules,
  // not proofs; with them no answer changed on the 35 pairs and the 448 settings of
  // scripts/compare_answers.py --operations-grid (every status the same, delta-v
  // identical), and case B 12.7 under min_coast_s 3300 takes 101.1 M instructions
  // instead of 115.7 M (README, "Flyable plans"). Stopping at a waypoint whose line takes
  // an arc to zero, without waiting for a failed step, lost a plan (case C 50.9 under
  // min_coast_s 4350: an arc of 350, 237, 44 s at s = 0, 0.25, 0.75 came back to 343 s
  // at s = 1).
  constexpr double smallest_step = 1.0 / 64;
  constexpr int step_iterations = 14, max_failures = 1;
  auto offset_at = [&](double next, const vecx& u, const arc_solution* from) {
    const vecx offset = (1 - next) * r0;
    return solve_arc_system(shooting, options, u, arcs, none, lim, step_iterations, &offset, nullptr,
                            from ? from : &start, next < 1);
  };
  return follow_path(offset_at, start_u, arcs, tf, 0.25, smallest_step, max_failures, iterations, std::move(last),
                     true);
}

// The KKT multipliers of the held constraints (holds_of's order): d m/dt_i + sum_c mu_c
// d g_c/dt_i = 0 at every switch a hold touches, solved in the least-squares sense.
std::vector<double> multipliers(const std::vector<arc>& arcs, const std::vector<window_hold>& windows,
                                const operations_limits& lim, const std::vector<double>& switching, double thrust_N,
                                double exhaust_velocity_mps) {
  const std::vector<linear_hold> holds = holds_of(arcs, windows, lim);
  const int k = static_cast<int>(arcs.size()) - 1;
  const std::vector<int> touched = touched_switches(holds, k);
  const int m = static_cast<int>(holds.size()), nt = static_cast<int>(touched.size());
  std::vector<double> mu(holds.size(), NAN);
  if (m == 0 || nt == 0) return mu;
  matx g = matx::Zero(nt, m);
  vecx dm(nt);
  for (int r = 0; r < nt; ++r) {
    const int i = touched[static_cast<std::size_t>(r)];
    dm(r) = switch_sign(arcs, i) * thrust_N * switching[static_cast<std::size_t>(i - 1)] / exhaust_velocity_mps;
  }
  for (int c = 0; c < m; ++c)
    for (const auto& [node, coefficient] : holds[static_cast<std::size_t>(c)].terms) {
      const auto at = std::find(touched.begin(), touched.end(), node);
      if (at != touched.end())
        g(static_cast<int>(at - touched.begin()), c) += holds[static_cast<std::size_t>(c)].sense * coefficient;
    }
  const vecx solved = g.colPivHouseholderQr().solve(-dm);
  for (int c = 0; c < m; ++c) mu[static_cast<std::size_t>(c)] = solved(c);
  return mu;
}

struct candidate_plan {
  std::vector<arc> arcs;
  std::vector<window_hold> windows;
  arc_solution solution;
  std::vector<double> mu;  // holds_of's order
  std::vector<std::string> decisions;
  bool ok = false;
  std::string why;
  double final_mass = -INFINITY;
  // Set where the merged schedule of a removed coast, solved directly (active_set's
  // round 0), did not converge: that solve's message.
  std::optional<std::string> merged_failure;
  // Its merged schedule solved to one an earlier structure's had reached (not solved on).
  bool repeated = false;
};

// Two solved schedules alike: the same arcs, kinds and holds, every switch within 1e-6 s
// (the switch times' accuracy, slack_s): the same root of the same system, from which the
// active set goes on alike.
bool same_solved_schedule(const std::vector<arc>& a, const std::vector<arc>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t j = 0; j < a.size(); ++j)
    if (a[j].burn != b[j].burn || a[j].hold != b[j].hold || std::abs(a[j].end - b[j].end) > slack_s) return false;
  return true;
}

// The active-set loop from a schedule: solve, hold any free arc that breaks a limit and
// any window over its budget, release any hold whose multiplier has the wrong sign (or a
// window whose configuration no longer exists), until neither happens.
// The schedule once the arcs being removed are flipped and merged with their neighbours.
std::vector<arc> without_removed(std::vector<arc> arcs) {
  for (arc& a : arcs)
    if (a.hold == hold_kind::removal) a.burn = !a.burn, a.hold.reset();
  return merged(arcs);
}

// The schedule with a coast opened at t = 0 before its first burn (at_start) and at tf
// after its last (at_end), each a quarter of the burn it is cut from (a coast at either
// end is not between two burns: no limit holds it).
std::vector<arc> with_end_coasts(const std::vector<arc>& arcs, bool at_start, bool at_end) {
  std::vector<arc> out = arcs;
  if (at_end && out.back().burn && out.size() > 1) {
    arc& last = out.back();
    const double cut = last.end - 0.25 * last.length();
    const arc coast{cut, last.end, false, std::nullopt};
    last.end = cut;
    out.push_back(coast);
  }
  if (at_start && out.front().burn && out.size() > 1) {
    arc& first = out.front();
    const double cut = first.start + 0.25 * first.length();
    const arc coast{first.start, cut, false, std::nullopt};
    first.start = cut;
    out.insert(out.begin(), coast);
  }
  return out;
}

bool same_window(const window_hold& a, const window_hold& b) {
  return a.first == b.first && a.last == b.last && a.straddling == b.straddling;
}

// A schedule's held constraints as text: "burn 2 at min_burn_s, window over burns 4-6
// (straddling)".
std::string active_set_text(const std::vector<arc>& arcs, const std::vector<window_hold>& windows) {
  std::ostringstream out;
  const char* separator = "";
  for (std::size_t j = 0; j < arcs.size(); ++j)
    if (arcs[j].hold) {
      out << separator << (arcs[j].burn ? "burn " : "coast ") << j << " at " << to_text(*arcs[j].hold) << "_s";
      separator = ", ";
    }
  for (const window_hold& w : windows) {
    out << separator << "window over burn" << (w.first == w.last ? " " : "s ") << w.first;
    if (w.last != w.first) out << "-" << w.last;
    if (w.straddling) out << " (straddling)";
    separator = ", ";
  }
  return out.str();
}

// The burn time the held whole windows allow, where every burn lies in one of them: each
// holds at most max_on_s, and the sum over the windows counts every burn at least once
// (INFINITY where a burn lies in none).
double whole_windows_burn_cap_s(const std::vector<arc>& arcs, const std::vector<window_hold>& windows,
                                const operations_limits& lim) {
  double cap = 0;
  std::vector<bool> covered(arcs.size(), false);
  for (const window_hold& w : windows) {
    if (w.straddling) continue;
    cap += lim.max_on;
    for (int j = w.first; j <= w.last; ++j) covered[static_cast<std::size_t>(j)] = true;
  }
  for (std::size_t j = 0; j < arcs.size(); ++j)
    if (arcs[j].burn && !covered[j]) return INFINITY;
  return cap;
}

// The most burn time a schedule of `burns` burns can have under the limits: its interior
// coasts at least min_coast each, its burns at most max_burn each, and the duty cycle's
// floor(tf / W) whole windows and the rest.
double schedule_burn_bound_s(int burns, const operations_limits& lim, double tf) {
  double most = std::min(tf - (burns - 1) * lim.min_coast, burns * lim.max_burn);
  if (lim.duty()) {
    const double whole = std::floor(tf / lim.window);
    most = std::min(most, whole * lim.max_on + std::min(lim.max_on, tf - whole * lim.window));
  }
  return most;
}

// needed_burn_s: the burn time every plan needs, from the certified dual bound (a schedule
// that cannot burn as long cannot reach the target, and is not solved).
// open_ends: 0, or a merged schedule that does not converge from the unconstrained
// costates retried with a coast opened at its start (1), at its end (2) or at both (3)
// (with_end_coasts) by the Newton homotopy;
// known_merged_failure: that direct solve's message where a first pass already made it
// (the same solve from the same start: it is not repeated).
// merged_solved: the merged schedules solved so far (round 0), each structure's added; a
// structure whose merged schedule solves to one of them is not solved on (plan.repeated):
// the active set would go on from the same point. (Case C 25.4 under min_coast_s 3900:
// structures with removed coasts 1 and 3 or 1 and 5, a coast opened at t = 0, solve to
// the same two-burn schedule.)
// exact: the production quadrature, on which each plan found on `shooting`'s (the
// search's) is solved again.
candidate_plan active_set(const shooting_problem& shooting, const shooting_problem& exact,
                          const solver_options& options, const vecx& start_u, std::vector<arc> arcs,
                          const operations_limits& lim, double needed_burn_s, int& iterations, int open_ends,
                          const std::string* known_merged_failure, std::vector<std::vector<arc>>& merged_solved) {
  candidate_plan plan;
  const transfer_problem& p = shooting.problem();
  const double tf = p.duration_s;
  // The multipliers' scale is the engine's mass flow T/c (|S| ~ 1/c): -1e-6 of it is
  // rounding, not a wrong sign.
  const double mu_tolerance = 1e-6 * p.thrust_N / p.exhaust_velocity_mps;
  vecx u = start_u;
  std::vector<window_hold> windows;
  // The schedule may need no solve yet: the windows it breaks are held first.
  const auto add_windows = [&](const std::vector<arc>& now, std::vector<window_hold>& held) {
    if (!lim.duty()) return false;
    std::vector<window_maximum> over;
    for (const auto& w : window_maxima(now, lim.window))
      if (w.on_s > lim.max_on + slack_s) over.push_back(w);
    std::sort(over.begin(), over.end(), [](const auto& x, const auto& y) { return x.on_s > y.on_s; });
    bool added = false;
    const std::size_t before = held.size();
    for (const auto& w : over) {
      // A window sharing a burn with one added in this round waits for the next (holding
      // the worst may bring the other under its budget); one already held is not added twice.
      const bool shares =
          std::any_of(held.begin() + static_cast<std::ptrdiff_t>(before), held.end(),
                      [&](const window_hold& h) { return w.hold.first <= h.last && h.first <= w.hold.last; });
      const bool again = std::any_of(held.begin(), held.end(), [&](const window_hold& h) {
        return h.first == w.hold.first && h.last == w.hold.last && h.straddling == w.hold.straddling;
      });
      if (shares || again) continue;
      held.push_back(w.hold);
      added = true;
    }
    return added;
  };
  std::size_t windows_solved = 0;  // windows[0, windows_solved) were held by the last converged solve
  add_windows(arcs, windows);
  std::vector<std::string> seen;         // the active sets of the rounds so far
  std::optional<arc_solution> previous;  // the last round's solution (where the next one starts)
  // Pivots out of a cycle (below): each moves to a new active set; two bound the loop.
  constexpr int max_pivots = 2;
  int pivots = 0;
  constexpr int max_rounds = 12;
  for (int round = 0; round < max_rounds; ++round) {
    const std::vector<arc> after = without_removed(arcs);
    const int burns = static_cast<int>(std::count_if(after.begin(), after.end(), [](const arc& a) { return a.burn; }));
    const double most = schedule_burn_bound_s(burns, lim, tf);
    if (most < needed_burn_s) {
      std::ostringstream why;
      why << "a schedule of " << burns << " burns can burn at most " << most << " s under the limits, below the "
          << needed_burn_s << " s every plan needs";
      plan.why = why.str();
      return plan;
    }
    std::vector<arc> arcs_before = arcs;
    const std::vector<window_hold> windows_before = windows;
    // Arcs to remove: a removed burn is shrunk to removal_length_s in steps (then merged
    // below); a removed coast merges its two burns at once, the merged schedule solved
    // directly from these costates. (Shrinking a coast stalls short of the merge, its
    // two burns' primer peaks staying apart: measured on case B 25.4 with min_coast_s
    // 3300, at 85 % after 20 solves.)
    const bool removing_coast =
        std::any_of(arcs.begin(), arcs.end(), [](const arc& a) { return a.hold == hold_kind::removal && !a.burn; });
    if (round == 0 && removing_coast) {
      std::vector<arc> direct = after;
      std::vector<window_hold> none;
      arc_solution d;
      if (known_merged_failure)
        d.message = *known_merged_failure;
      else
        d = solve_continued(shooting, options, u, direct, none, lim, iterations, 1.0);
      if (!d.converged) plan.merged_failure = d.message;
      // Merging coasts adds burn time, and the plan's ends are pinned at 0 and tf: a
      // merged schedule burns more than the target takes, and its primer-steered
      // terminal state (on the boundary of what its arcs reach) cannot come back to the
      // target unless its burns leave t = 0 or tf. Measured: case B and C 12.7 with
      // min_coast_s 3300, whose two-burn optimum starts with a coast of 1358 s (B).
      if (open_ends != 0 && !d.converged) {
        // (The caller asks only for an opening the schedule has: an end that burns.)
        direct = with_end_coasts(after, (open_ends & 1) != 0, (open_ends & 2) != 0);
        d = solve_homotopy(shooting, options, u, direct, lim, iterations);
      }
      if (!d.converged) {
        plan.why = "the merged schedule did not converge (" + d.message + ")";
        return plan;
      }
      if (std::any_of(merged_solved.begin(), merged_solved.end(),
                      [&](const std::vector<arc>& solved) { return same_solved_schedule(solved, direct); })) {
        plan.repeated = true;
        plan.why = "its merged schedule solves to one another structure reached";
        return plan;
      }
      merged_solved.push_back(direct);
      arcs = direct;
      u = d.unknowns;
      windows.clear();
      windows_solved = 0;
      add_windows(arcs, windows);
      continue;
    }
    // Windows held whole that hold every burn between them cap the plan's burn time at
    // their number times max_on_s (each burn counted at least once): below what every
    // plan needs, the holds cannot reach the target and are not solved.
    const double capped = whole_windows_burn_cap_s(arcs, windows, lim);
    arc_solution s;
    if (capped < needed_burn_s) {
      std::ostringstream why;
      why << "windows held whole cap the burn at " << capped << " s, below the " << needed_burn_s
          << " s every plan needs";
      s.message = why.str();
    } else {
      s = solve_continued(shooting, options, u, arcs, windows, lim, iterations, 1.0 / 64,
                          previous ? &*previous : nullptr);
    }
    // A window newly held whole (its burns' lengths summed to the budget) may leave too
    // little burn time to reach the target; its alternative is the same burns pulled
    // apart, the window straddling them (the coasts between them >= W - max_on).
    if (!s.converged && windows.size() > windows_solved) {
      std::vector<window_hold> other = windows;
      bool flipped = false;
      for (std::size_t w = windows_solved; w < other.size(); ++w)
        if (other[w].first != other[w].last) other[w].straddling = !other[w].straddling, flipped = true;
      if (flipped) {
        arcs = arcs_before;
        arc_solution t;
        if (whole_windows_burn_cap_s(arcs, other, lim) >= needed_burn_s)
          t = solve_continued(shooting, options, u, arcs, other, lim, iterations);
        if (t.converged)
          s = std::move(t), windows = other;
        else
          arcs = arcs_before;
      }
    }
    if (!s.converged) {
      plan.why = capped < needed_burn_s && s.iterations == 0
                     ? s.message
                     : "the multiple-arc Newton did not converge (" + s.message + ")";
      return plan;
    }
    u = s.unknowns;
    previous = s;
    std::vector<arc> now = arcs;
    for (std::size_t j = 0; j < now.size(); ++j) {
      now[j].start = j == 0 ? 0.0 : s.switches[j - 1];
      now[j].end = j + 1 < now.size() ? s.switches[j] : tf;
    }
    // Arcs being removed have reached removal_length_s: flip them and merge their
    // neighbours, and solve the merged schedule from here (its windows found afresh).
    if (std::any_of(now.begin(), now.end(), [](const arc& a) { return a.hold == hold_kind::removal; })) {
      arcs = without_removed(now);
      if (arcs.size() == 1 && !arcs.front().burn) {
        plan.why = "no burn left after the removals";
        return plan;
      }
      windows.clear();
      windows_solved = 0;
      add_windows(arcs, windows);
      continue;
    }
    const auto mu = multipliers(now, windows, lim, s.at.switching, p.thrust_N, p.exhaust_velocity_mps);
    bool changed = false;
    std::size_t c = 0;
    for (std::size_t j = 0; j < now.size(); ++j)
      if (now[j].hold && mu[c++] < -mu_tolerance) {
        now[j].hold.reset();
        changed = true;
      }
    std::vector<window_hold> kept;
    for (const window_hold& w : windows) {
      if (mu[c++] < -mu_tolerance || !window_exists(now, w, lim.window, slack_s)) {
        changed = true;
        continue;
      }
      kept.push_back(w);
    }
    windows_solved = kept.size();
    if (!changed) {
      for (std::size_t j = 0; j < now.size(); ++j)
        if (!now[j].hold)
          if (const auto broken = broken_limit(now, j, lim)) {
            now[j].hold = broken;
            changed = true;
          }
      changed = add_windows(now, kept) || changed;
    }
    arcs = now;
    windows = kept;
    // An active set met before is a cycle: a window released for its multiplier's sign,
    // then broken again without it. Measured: case C 25.4 under 600 s in any 3000 s
    // alternates between the window over burns 4-6 held straddling (B without the other),
    // and that one with the window over burn 6 alone (A), which then exists only at the
    // start tf - W, where it is the straddling window's end: a kink of the largest window's
    // burn time. At A the negative multiplier prices a feasible move that gains: burn 6
    // shorter and burn 4 longer by as much, the coasts between them kept (the window
    // [tf - W, tf] then holds burn 4's tail and burn 6, still the budget), a move that
    // leaves the other window (A's) for the straddling one alone. Newton on B's set
    // does not follow it (it returns to B, a stationary point the move leaves). The pivot
    // follows it to the first limit it meets, as the simplex method's ratio test: the
    // window over the straddling window's other burn (burn 4) filling its budget, or the
    // released window's burn shrinking to min_burn_s (held there, or removed without a
    // minimum). The plan it leads to is checked as every other (signs, windows, S = 0).
    const std::string held_now = active_set_text(arcs, windows);
    if (changed && std::find(seen.begin(), seen.end(), held_now) != seen.end()) {
      std::optional<window_hold> released;
      for (const window_hold& w : windows_before)
        if (std::none_of(windows.begin(), windows.end(), [&](const window_hold& h) { return same_window(h, w); }))
          released = w;
      std::optional<int> partner;
      if (released && released->first == released->last)
        for (const window_hold& h : windows)
          if (h.straddling && (h.first == released->first || h.last == released->first))
            partner = h.first == released->first ? h.last : h.first;
      if (!partner || pivots >= max_pivots) {
        plan.why = "the active set cycles through {" + held_now + "} and {" + seen.back() + "}";
        return plan;
      }
      ++pivots;
      const std::size_t q = static_cast<std::size_t>(released->first), p_burn = static_cast<std::size_t>(*partner);
      const double to_budget = lim.max_on - arcs[p_burn].length();
      const double to_minimum = arcs[q].length() - std::max(lim.min_burn, removal_length_s);
      const window_hold over_partner{*partner, *partner, false};
      const bool held = std::any_of(windows.begin(), windows.end(),
                                    [&](const window_hold& h) { return same_window(h, over_partner); });
      if (!held && to_budget <= to_minimum)
        windows.push_back(over_partner);
      else
        arcs[q].hold = lim.min_burn > removal_length_s ? hold_kind::min_burn : hold_kind::removal;
      windows_solved = 0;
      seen.clear();
      continue;
    }
    seen.push_back(held_now);
    if (!changed) {
      // The search's quadrature found the plan; the answer is the root of the same
      // system under the production quadrature (`exact`), solved from there: the two
      // differ by rounding where the primer is smooth on the search's panels (a Newton
      // step, or none), and by up to 0.07 m at tf where a burn crosses a near-zero primer
      // (case C 12.7 under min_coast_s 4200), well inside Newton's basin.
      constexpr int exact_iterations = 20;
      arc_solution answer = solve_arc_system(exact, options, s.unknowns, arcs, windows, lim, exact_iterations);
      iterations += answer.iterations;
      if (!answer.converged) {
        plan.why = "the plan did not converge under the production quadrature (" + answer.message + ")";
        return plan;
      }
      take_switches(arcs, answer, tf);
      plan.arcs = arcs;
      plan.windows = windows;
      plan.mu = multipliers(arcs, windows, lim, answer.at.switching, p.thrust_N, p.exhaust_velocity_mps);
      plan.solution = std::move(answer);
      plan.ok = true;
      plan.final_mass = plan.solution.at.terminal.mass_final_kg;
      return plan;
    }
    // (a newly held constraint is continued to its limit by the next solve)
  }
  plan.why = "the active set did not settle in 12 rounds";
  return plan;
}

std::string seconds(double s) {
  std::ostringstream out;
  out.precision(4);
  out << s << " s";
  return out.str();
}

}  // namespace

double max_window_on_time_s(const std::vector<std::array<double, 2>>& burns_s, double window_s, double tf_s) {
  if (window_s >= tf_s) {
    double total = 0;
    for (const auto& b : burns_s) total += b[1] - b[0];
    return total;
  }
  std::vector<double> starts = {0.0, tf_s - window_s};
  for (const auto& b : burns_s) starts.insert(starts.end(), {b[0], b[1], b[0] - window_s, b[1] - window_s});
  double best = 0;
  for (double tau : starts) {
    tau = std::clamp(tau, 0.0, tf_s - window_s);
    double on = 0;
    for (const auto& b : burns_s) on += std::max(0.0, std::min(b[1], tau + window_s) - std::max(b[0], tau));
    best = std::max(best, on);
  }
  return best;
}

void apply_operations(const transfer_problem& problem, const solver_options& options,
                      const operations_options& operations, solve_result& result) {
  if (!operations.enabled) return;
  operations_report report;
  report.delta_v_unconstrained_mps = result.delta_v_mps;
  const auto finish = [&] { result.operations = report; };
  // The solve ends with this status and message, the operations report saying the same.
  const auto end_with = [&](solve_status status, termination_type termination, std::string message) {
    result.status = status;
    result.termination = termination;
    result.message = std::move(message);
    report.message = result.message;
    finish();
  };
  if (result.status != solve_status::converged) {
    report.message = std::string("not applied: the unconstrained solve is ") + to_string(result.status);
    return finish();
  }
  const double tf = problem.duration_s;
  operations_limits lim{operations.min_burn_s, operations.min_coast_s, operations.max_burn_s};
  if (operations.duty_cycle) lim.window = operations.duty_cycle->window_s, lim.max_on = operations.duty_cycle->max_on_s;
  // A proof of infeasibility: the constraints bound the total burn time (at most
  // (tf + min_coast) / (min_burn + min_coast) burns of at most max_burn_s each, at most
  // max_on_s in each of the floor(tf / window_s) whole windows and in the last, shorter
  // piece at most its length), so the delta-v of any plan under them
  // is at most c ln(m0 / (m0 - T t_max / c)); below the certified dual bound, which every
  // plan's delta-v is above, no plan reaches the target.
  double on_max = tf;
  {
    if (std::isfinite(lim.max_burn) && lim.min_burn + lim.min_coast > 0)
      on_max = std::min(on_max, std::floor((tf + lim.min_coast) / (lim.min_burn + lim.min_coast)) * lim.max_burn);
    if (operations.duty_cycle) {
      // [0, tf] is floor(tf / W) whole windows and a last piece shorter than W.
      const double whole = std::floor(tf / lim.window);
      on_max = std::min(on_max, whole * lim.max_on + std::min(lim.max_on, tf - whole * lim.window));
    }
    const double spent = problem.thrust_N / problem.exhaust_velocity_mps * on_max;
    const double dv_max = spent < problem.mass_kg
                              ? problem.exhaust_velocity_mps * std::log(problem.mass_kg / (problem.mass_kg - spent))
                              : INFINITY;
    if (dv_max < result.dual_bound_mps) {
      std::ostringstream m;
      m << "infeasible under the operations constraints: they allow at most " << on_max << " s of burn, " << dv_max
        << " m/s, below the certified lower bound " << result.dual_bound_mps << " m/s of every plan";
      return end_with(solve_status::infeasible, termination_type::infeasible, m.str());
    }
  }
  const std::vector<arc> original = arcs_of(result.thrust_on_at_start, result.switch_times_s, tf);
  const auto burns_of = [](const std::vector<arc>& arcs) {
    std::vector<std::array<double, 2>> burns;
    for (const arc& a : arcs)
      if (a.burn) burns.push_back({a.start, a.end});
    return burns;
  };
  const auto window_ok = [&](const std::vector<arc>& arcs) {
    if (!operations.duty_cycle) return true;
    report.max_window_on_s = max_window_on_time_s(burns_of(arcs), operations.duty_cycle->window_s, tf);
    return report.max_window_on_s <= operations.duty_cycle->max_on_s + 1e-6;
  };
  // With a fixed nu (the chief's shadow) the burns flown are the arcs clipped to nu > 0
  // (a shadow edge ends a burn): the limits apply to them. The active set below moves
  // arcs between roots of S, which is sound only where nu = 1 on every burn.
  const thrust_availability* shadow = problem.thrust_restricted() ? problem.availability.get() : nullptr;
  if (shadow && shadow_touches(*shadow, burns_of(original))) {
    const std::vector<arc> flown = arcs_of_burns(burn_intervals_s(result, tf, shadow), tf);
    bool meets = window_ok(flown);
    for (std::size_t j = 0; j < flown.size(); ++j) meets = meets && !broken_limit(flown, j, lim);
    if (meets) {
      report.unconstrained_flyable = true;
      report.penalty_mps = 0;
      report.max_limit_violation_s = 0;
      report.message =
          "the unconstrained optimum meets every operations constraint (its burns as the shadow cuts them)";
      return finish();
    }
    return end_with(
        solve_status::failed, termination_type::not_converged,
        "operations: a limit binds on the unconstrained optimum's burns as the shadow cuts them; burn constraints "
        "on burns the shadow cuts or dims are not solved (only where the shadow lies in coasts)");
  }
  std::vector<std::size_t> short_arcs, long_burns;
  for (std::size_t j = 0; j < original.size(); ++j)
    if (const auto broken = broken_limit(original, j, lim))
      (*broken == hold_kind::max_burn ? long_burns : short_arcs).push_back(j);
  const bool free_drift = result.burn_arcs == 0;
  if (free_drift || (short_arcs.empty() && long_burns.empty() && window_ok(original))) {
    report.unconstrained_flyable = true;
    report.penalty_mps = 0;
    report.max_limit_violation_s = 0;
    report.message = "the unconstrained optimum meets every operations constraint";
    return finish();
  }

  const shooting_problem shooting(problem, solve_steps::integration_from(options));
  // The active set's search (its structures' continuations and homotopies, most of them
  // failing) evaluates its schedules on panels of pi/8, the semi-analytic map's longest
  // (planner_model::longest_gauss_panel_rad: its 8-point rule at rounding level on a
  // smooth integrand), half as many as the production panels of 1/32 revolution; each
  // plan found is then solved again on `shooting`'s (active_set). Case B 12.7 under
  // min_coast_s 3300: 100.9 M instructions to 73.1 M for the whole roeopt solve, the same
  // plan. The search's outcomes are not all the same: where a Newton solve wanders before
  // it converges, the last bits decide whether it does within its cap (README, "Flyable
  // plans").
  integration_settings search_settings = solve_steps::integration_from(options);
  search_settings.max_step_rad = std::max(search_settings.max_step_rad, shooting.model().longest_gauss_panel_rad());
  const shooting_problem search(problem, search_settings);
  // The burn time of a plan whose delta-v is the certified lower bound: every plan burns
  // at least this long (constant thrust and exhaust velocity: propellant = T/c burn time).
  const double needed_burn_s = problem.mass_kg * (1 - std::exp(-result.dual_bound_mps / problem.exhaust_velocity_mps)) /
                               (problem.thrust_N / problem.exhaust_velocity_mps);
  const vecx start_u = shooting.unknowns_from_costates({result.lambda0, result.lambda_m0});
  // Every combination of stretch (0) or remove (1) for the short arcs and of hold at
  // max_burn_s (0) or split (1) for the long burns, up to 6 such arcs (a short burn beside
  // a short coast near each end of a near-free-drift transfer); beyond that the two
  // uniform choices. Combinations that give the same schedule (a removed coast merges
  // its burns whatever was decided for them) are solved once.
  // Without min_coast_s a long burn is always split: its pieces 1 ms apart fly the
  // unconstrained optimum's trajectory but for 1 ms of thrust a split, and no plan is
  // cheaper than that optimum, so holding the burn at max_burn_s cannot win by more.
  const bool always_split = lim.min_coast == 0;
  std::vector<unsigned> choices;
  const std::size_t m = short_arcs.size(), choice_bits = m + (always_split ? 0 : long_burns.size());
  if (choice_bits <= 6)
    for (unsigned c = 0; c < (1u << choice_bits); ++c) choices.push_back(c);
  else
    choices = {0u, ~0u};
  std::vector<std::vector<double>> tried;
  // The first pass's outcome of each schedule it solved (by signature): the second pass
  // repeats only what it changes, the schedules whose merged solve failed, from the
  // opened ends on; the others would fail as before.
  struct first_pass_outcome {
    std::vector<double> signature;
    std::string why;
    std::optional<std::string> merged_failure;
  };
  std::vector<first_pass_outcome> first_pass;
  candidate_plan best;                          // the cheapest plan found
  std::vector<candidate_plan> plans;            // every plan found
  std::vector<std::vector<arc>> merged_solved;  // active_set's merged schedules, both passes
  std::string last_why;
  int iterations = 0;
  // A first pass as the structures come; only if none converges, a second in which the
  // merged schedules are retried with coasts opened at the plan's ends (active_set's
  // open_ends), so that a plan the first pass finds costs no more.
  for (const bool open_ends : {false, true}) {
    if (best.ok) break;
    tried.clear();
    for (unsigned choice : choices) {
      std::vector<arc> arcs = original;
      std::vector<std::string> decisions;
      bool fits = true;
      for (std::size_t q = 0; q < m && fits; ++q) {
        const std::size_t j = short_arcs[q];
        const bool remove = (choice >> q) & 1u;
        std::ostringstream d;
        d << (arcs[j].burn ? "burn" : "coast") << " " << j << " (" << seconds(original[j].length()) << "): ";
        if (remove) {
          arcs[j].hold = hold_kind::removal;  // shrunk, then merged with its neighbours
          d << "removed";
        } else {
          const hold_kind kind = arcs[j].burn ? hold_kind::min_burn : hold_kind::min_coast;
          arcs[j].hold = kind;  // continued to its limit by the solve
          d << "stretched to " << to_text(kind) << "_s";
        }
        decisions.push_back(d.str());
      }
      // A long burn held at max_burn_s, or split into ceil(length / max_burn_s) equal
      // pieces with coasts of removal_length_s between them, held at their limit, and
      // continued to pieces of max_burn_s and the rest. From the last burn back, so that
      // the earlier indices stay.
      for (std::size_t r = long_burns.size(); r-- > 0;) {
        const std::size_t j = long_burns[r];
        const bool split = always_split || ((choice >> (m + r)) & 1u);
        std::ostringstream d;
        d << "burn " << j << " (" << seconds(original[j].length()) << "): ";
        if (!split) {
          arcs[j].hold = hold_kind::max_burn;
          d << "held at max_burn_s";
        } else {
          const double start = arcs[j].start, length = arcs[j].length();
          const int pieces = static_cast<int>(std::ceil(length / lim.max_burn));
          const double piece = (length - (pieces - 1) * removal_length_s) / pieces;
          std::vector<arc> inserted;
          for (int q = 0; q < pieces; ++q) {
            const double s0 = start + q * (piece + removal_length_s);
            // Every piece but the last held at max_burn_s: a coast inside a burn is stationary
            // only where S peaks, so without the holds the split has no solution where S is
            // monotone over the burn (the active set releases a hold of the wrong sign).
            inserted.push_back({s0, q + 1 == pieces ? arcs[j].end : s0 + piece, true,
                                q + 1 == pieces ? std::nullopt : std::optional<hold_kind>(hold_kind::max_burn)});
            if (q + 1 < pieces)
              inserted.push_back({s0 + piece, s0 + piece + removal_length_s, false, hold_kind::split_coast});
          }
          arcs.erase(arcs.begin() + static_cast<std::ptrdiff_t>(j));
          arcs.insert(arcs.begin() + static_cast<std::ptrdiff_t>(j), inserted.begin(), inserted.end());
          d << "split into " << pieces << " burns";
        }
        decisions.push_back(d.str());
      }
      if (!fits) continue;
      // The schedule once its removed arcs are merged, and its signature: its first arc's
      // kind, then each arc's end and hold.
      const std::vector<arc> after = without_removed(arcs);
      if (after.size() == 1 && !after.front().burn) continue;  // no burn left: the target is not the free drift
      std::vector<double> signature{after.front().burn ? 1.0 : 0.0};
      for (const arc& a : after)
        signature.insert(signature.end(), {a.end, a.hold ? 1.0 + static_cast<double>(*a.hold) : 0.0});
      if (std::find(tried.begin(), tried.end(), signature) != tried.end()) continue;
      tried.push_back(signature);
      const bool removes_coast =
          std::any_of(arcs.begin(), arcs.end(), [](const arc& a) { return a.hold == hold_kind::removal && !a.burn; });
      if (open_ends && !removes_coast) continue;  // the second pass changes nothing else
      const std::string* known_merged_failure = nullptr;
      if (open_ends) {
        const auto before = std::find_if(first_pass.begin(), first_pass.end(),
                                         [&](const first_pass_outcome& o) { return o.signature == signature; });
        if (before != first_pass.end() && !before->merged_failure) {
          if (!before->why.empty()) last_why = before->why;
          continue;
        }
        if (before != first_pass.end()) known_merged_failure = &*before->merged_failure;
      } else {
        ++report.candidates;
      }
      // The second pass solves each way of opening the ends as a plan of its own, and
      // keeps the cheapest: the first that converged was not always the cheapest (case A
      // under min_coast_s 3600: a coast opened at t = 0 gave 0.489 m/s, one at each end
      // 0.321 m/s; scripts/compare_answers.py --operations-grid).
      for (const int ends : open_ends ? std::vector<int>{1, 2, 3} : std::vector<int>{0}) {
        // (An end that is a coast already has none to open.)
        if (ends != 0 && with_end_coasts(after, (ends & 1) != 0, (ends & 2) != 0).size() == after.size()) continue;
        candidate_plan plan = active_set(search, shooting, options, start_u, arcs, lim, needed_burn_s, iterations, ends,
                                         known_merged_failure, merged_solved);
        if (plan.repeated) {
          // The structure that reached it first stands for it (its merged solve converged:
          // the second pass does not repeat it; no message of its own).
          if (!open_ends) first_pass.push_back({signature, "", std::nullopt});
          continue;
        }
        if (!plan.ok) {
          last_why = plan.why;
          if (!open_ends) first_pass.push_back({signature, plan.why, plan.merged_failure});
          continue;
        }
        plan.decisions = decisions;
        if (plan.arcs.front().burn != original.front().burn) plan.decisions.push_back("a coast opened at t = 0");
        if (plan.arcs.back().burn != original.back().burn) plan.decisions.push_back("a coast opened at tf");
        plans.push_back(plan);
        if (!best.ok || plan.final_mass > best.final_mass) best = std::move(plan);
      }
    }
  }
  result.iterations += iterations;
  std::string not_proven = "not proven infeasible";
  if (!best.ok && operations.duty_cycle) {
    // Where the windows let the thrust act: a proof that uses the cells' positions
    // (solve/duty_bound.hpp), at the lightest mass the burn time above allows.
    const double lightest_kg = problem.mass_kg - problem.thrust_N / problem.exhaust_velocity_mps * on_max;
    const duty_infeasibility proof = duty_cycle_infeasibility(problem, *operations.duty_cycle, lightest_kg);
    report.duty_reach_bound_mps = proof.reach_bound_mps;
    report.duty_target_mps = proof.target_mps;
    if (proof.proven) {
      return end_with(solve_status::infeasible, termination_type::infeasible,
                      "infeasible under the operations constraints: " + describe(proof, *operations.duty_cycle) + " (" +
                          std::to_string(report.candidates) + " structures tried" +
                          (last_why.empty() ? "" : "; last: " + last_why) + ")");
    }
    if (std::isfinite(proof.reach_bound_mps)) not_proven += ": " + describe(proof, *operations.duty_cycle);
  }
  // Every burn held at min_burn_s, or no plan: the cost is then fixed by the number of
  // burns and the primer law's system is singular; a plan of fewer burns, each in a
  // fixed direction, replaces the result where it is cheaper (solve/fixed_steering.hpp).
  const bool all_held = best.ok && std::all_of(best.arcs.begin(), best.arcs.end(),
                                               [](const arc& a) { return !a.burn || a.hold == hold_kind::min_burn; });
  if (!best.ok || all_held) {
    std::string why;
    if (apply_fixed_steering(problem, options, operations, needed_burn_s, best.ok ? best.final_mass : -INFINITY, result,
                             report, why))
      return finish();
    if (!best.ok && !why.empty()) last_why += (last_why.empty() ? "" : "; ") + ("fixed steering: " + why);
  }
  if (best.ok && shadow && shadow_touches(*shadow, burns_of(best.arcs))) {
    return end_with(solve_status::failed, termination_type::not_converged,
                    "operations: the constrained plan's burns reach into the shadow, where the active set does not "
                    "model the thrust's edges; not solved");
  }
  if (!best.ok) {
    return end_with(solve_status::failed, termination_type::not_converged,
                    "operations: no plan meets the burn constraints (" + std::to_string(report.candidates) +
                        " structures tried" + (last_why.empty() ? "" : "; last: " + last_why) + "); " + not_proven);
  }

  // The constrained plan replaces the result (its switch list is part of the answer), and
  // is verified. The plans are adopted cheapest first, each from the unconstrained result
  // and report: a plan that fails its verification gives way to the next that passes (case
  // B 12.7 under min_coast_s 3750: the cheapest, a coast opened at tf, lands 0.19 m off in
  // the independent flight; the next, a coast at t = 0, passes every check), and where
  // none passes, the cheapest's failure is the answer.
  const solve_result unconstrained_result = result;
  const operations_report unconstrained_report = report;
  const auto adopt = [&](const candidate_plan& plan) {
    result = unconstrained_result;
    report = unconstrained_report;
    const shooting_costates costates = shooting.costates_from_unknowns(plan.solution.unknowns);
    const shooting_evaluation& ev = plan.solution.at.terminal;
    result.lambda0 = costates.lambda0;
    result.lambda_m0 = costates.lambda_m0;
    result.final_mass_kg = ev.mass_final_kg;
    result.propellant_kg = problem.mass_kg - ev.mass_final_kg;
    result.delta_v_mps = problem.exhaust_velocity_mps * std::log(problem.mass_kg / ev.mass_final_kg);
    result.switch_times_s = plan.solution.switches;
    result.thrust_on_at_start = plan.arcs.front().burn;
    result.schedule_prescribed = true;
    result.singular_arc = false;
    double burn_time = 0;
    int burns = 0;
    for (const arc& a : plan.arcs)
      if (a.burn) burn_time += a.length(), ++burns;
    result.burn_time_s = burn_time;
    result.burn_arcs = burns;
    result.terminal_error_vector_m = ev.roe_final_m - problem.roe_final_m;
    result.terminal_error_m = result.terminal_error_vector_m.head(problem.dimension).lpNorm<Eigen::Infinity>();
    const double gap_unconstrained = result.optimality_gap;
    result.optimality_gap = (result.delta_v_mps - result.dual_bound_mps) / result.delta_v_mps;

    // Its conditions.
    report.solved = true;
    report.penalty_mps = result.delta_v_mps - report.delta_v_unconstrained_mps;
    report.decisions = plan.decisions;
    const double mu_tolerance = 1e-6 * problem.thrust_N / problem.exhaust_velocity_mps;
    bool multipliers_ok = true;
    report.max_free_switching = 0;
    report.max_limit_violation_s = 0;
    std::vector<bool> free_node(plan.arcs.size() + 1, true);
    for (std::size_t j = 0; j < plan.arcs.size(); ++j) {
      const arc& a = plan.arcs[j];
      if (const auto broken = broken_limit(plan.arcs, j, lim)) {
        const double limit = lim.limit_of(*broken);
        report.max_limit_violation_s = std::max(report.max_limit_violation_s, std::abs(a.length() - limit));
      }
      if (!a.hold) continue;
      free_node[j] = free_node[j + 1] = false;
      active_constraint c;
      c.kind = to_text(*a.hold);
      c.arc = static_cast<int>(j);
      c.start_s = a.start;
      c.end_s = a.end;
      c.limit_s = lim.limit_of(*a.hold);
      c.multiplier_kg_per_s = plan.mu[report.active.size()];
      c.sign_ok = c.multiplier_kg_per_s >= -mu_tolerance;
      multipliers_ok = multipliers_ok && c.sign_ok;
      report.max_limit_violation_s = std::max(report.max_limit_violation_s, std::abs(a.length() - c.limit_s));
      report.active.push_back(c);
    }
    const std::size_t held_arcs = report.active.size();
    for (std::size_t w = 0; w < plan.windows.size(); ++w) {
      const window_hold& h = plan.windows[w];
      active_constraint c;
      c.kind = "duty_cycle";
      c.arc = h.first;
      c.start_s = plan.arcs[static_cast<std::size_t>(h.first)].start;
      c.end_s = plan.arcs[static_cast<std::size_t>(h.last)].end;
      c.limit_s = lim.max_on;
      c.multiplier_kg_per_s = plan.mu[held_arcs + w];
      c.sign_ok = c.multiplier_kg_per_s >= -mu_tolerance;
      multipliers_ok = multipliers_ok && c.sign_ok;
      report.max_limit_violation_s =
          std::max(report.max_limit_violation_s, std::abs(window_value(plan.arcs, h, lim.window) - lim.max_on));
      for (int j = h.straddling ? h.first + 1 : h.first; j <= h.last; j += 2)
        free_node[static_cast<std::size_t>(j)] = free_node[static_cast<std::size_t>(j) + 1] = false;
      report.active.push_back(c);
    }
    for (std::size_t i = 1; i < plan.arcs.size(); ++i)
      if (free_node[i])
        report.max_free_switching = std::max(report.max_free_switching, std::abs(plan.solution.at.switching[i - 1]));

    // The verification's figures of the constrained plan (its schedule prescribed): the
    // terminal error, lambda_m(tf) and the primer alignment; the switching check is this
    // method's (free switches at S = 0, limits held, multipliers >= 0), and the gap check
    // the unconstrained optimum's (the constrained gap includes the penalty).
    const verification_report checked = verify_solution(problem, options, result);
    result.checks = checked;
    constexpr double free_switching_limit = 1e-9;  // c S(t_i); Newton solves it to 1e-14
    result.checks.switching_ok =
        multipliers_ok && report.max_free_switching <= free_switching_limit && report.max_limit_violation_s <= 1e-6;
    result.checks.gap_ok = gap_unconstrained <= options.accept_optimality_gap;
    const bool windows = window_ok(plan.arcs);
    std::ostringstream message;
    if (result.checks.all_ok() && windows) {
      result.status = solve_status::converged;
      result.termination = termination_type::converged;
      message << "converged under the operations constraints (" << report.active.size()
              << " held at a limit); every check passed";
    } else {
      result.status = solve_status::failed;
      result.termination = termination_type::verification_failed;
      message << "operations: the constrained plan fails:";
      if (!result.checks.terminal_ok) message << " terminal error";
      if (!result.checks.mass_costate_ok) message << " lambda_m(tf)";
      if (!result.checks.primer_ok) message << " primer alignment";
      if (!multipliers_ok) message << " a multiplier of the wrong sign";
      if (report.max_free_switching > free_switching_limit) message << " S != 0 at a free switch";
      if (report.max_limit_violation_s > 1e-6) message << " a limit broken";
      if (!windows) message << " the duty cycle (" << seconds(report.max_window_on_s) << " of burn in a window)";
    }
    result.message = message.str();
    report.message = result.message;
    return result.status == solve_status::converged;
  };
  // (The cheapest is first; the others reaching into the shadow are not adopted, as above.)
  std::stable_sort(plans.begin(), plans.end(),
                   [](const candidate_plan& x, const candidate_plan& y) { return x.final_mass > y.final_mass; });
  plans.erase(std::remove_if(
                  plans.begin() + 1, plans.end(),
                  [&](const candidate_plan& plan) { return shadow && shadow_touches(*shadow, burns_of(plan.arcs)); }),
              plans.end());
  std::size_t adopted = 0;
  while (!adopt(plans[adopted]) && adopted + 1 < plans.size()) ++adopted;
  if (result.status != solve_status::converged && adopted > 0) {
    adopt(plans.front());
  } else if (adopted > 0) {
    result.message +=
        " (" + std::to_string(adopted) + " cheaper plan" + (adopted > 1 ? "s" : "") + " found failed verification)";
    report.message = result.message;
  }
  finish();
}

solve_result solve_operational(const transfer_problem& problem, const solver_options& options,
                               const std::optional<costate_guess>& guess, const operations_options& operations) {
  solve_result result = solve(problem, options, guess);
  if (!operations.enabled) return result;
  const auto started = std::chrono::steady_clock::now();
  apply_operations(problem, options, operations, result);
  result.solve_time_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace roeopt
