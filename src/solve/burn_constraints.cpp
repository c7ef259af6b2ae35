#include "solve/burn_constraints.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "solve/damped_newton.hpp"
#include "solve/solve_steps.hpp"
#include "solve/verification.hpp"

namespace roeopt {

namespace {

enum class hold_kind { min_burn, min_coast, max_burn };
const char* to_text(hold_kind kind) {
  switch (kind) {
    case hold_kind::min_burn: return "min_burn";
    case hold_kind::min_coast: return "min_coast";
    case hold_kind::max_burn: return "max_burn";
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
  double limit_of(hold_kind kind) const {
    return kind == hold_kind::min_burn ? min_burn : kind == hold_kind::min_coast ? min_coast : max_burn;
  }
};

// An interior coast lies between two burns (a coast at t = 0 or tf has no restart limit).
bool interior(const std::vector<arc>& arcs, std::size_t j) { return j > 0 && j + 1 < arcs.size(); }

// The limit an arc breaks, if any (a tolerance of 1e-6 s: the switch times' accuracy).
std::optional<hold_kind> broken_limit(const std::vector<arc>& arcs, std::size_t j, const operations_limits& lim) {
  constexpr double slack_s = 1e-6;
  const arc& a = arcs[j];
  if (a.burn && a.length() < lim.min_burn - slack_s) return hold_kind::min_burn;
  if (a.burn && a.length() > lim.max_burn + slack_s) return hold_kind::max_burn;
  if (!a.burn && interior(arcs, j) && a.length() < lim.min_coast - slack_s) return hold_kind::min_coast;
  return std::nullopt;
}

// The multiple-arc system of a schedule with held arcs: unknowns [u, t_1..t_k]; rows
// [terminal residual, one per switch]: c S(t_i) for a free switch, n (length - limit)
// for a held arc, sum_i s_i c S(t_i) for the translation of a run of held arcs that
// touches neither end.
struct arc_system {
  struct row {
    enum type { free_switch, length, translation };
    type kind = free_switch;
    int node = 0;  // free_switch: the switch (1..k)
    int arc = 0;   // length: the arc
    double limit = 0;
    std::vector<std::pair<int, double>> nodes;  // translation: (switch, s_i)
  };
  bool on_at_start = false;
  int k = 0;
  std::vector<row> rows;
  std::vector<int> sign;  // s_i per switch (index 1..k; 0 unused)
  bool valid = false;
};

// The runs of consecutive held arcs, [first, last] by arc index: each is one block of
// the arc system (system_of) and of the KKT multipliers (multipliers).
std::vector<std::array<int, 2>> held_runs(const std::vector<arc>& arcs) {
  std::vector<std::array<int, 2>> runs;
  const int count = static_cast<int>(arcs.size());
  for (int a = 0; a < count;) {
    if (!arcs[static_cast<std::size_t>(a)].hold) {
      ++a;
      continue;
    }
    int b = a;
    while (b + 1 < count && arcs[static_cast<std::size_t>(b + 1)].hold) ++b;
    runs.push_back({a, b});
    a = b + 1;
  }
  return runs;
}

arc_system system_of(const std::vector<arc>& arcs, const operations_limits& lim) {
  arc_system sys;
  sys.on_at_start = arcs.front().burn;
  sys.k = static_cast<int>(arcs.size()) - 1;
  sys.sign.assign(static_cast<std::size_t>(sys.k) + 1, 0);
  for (int i = 1; i <= sys.k; ++i)
    sys.sign[static_cast<std::size_t>(i)] = arcs[static_cast<std::size_t>(i - 1)].burn ? 1 : -1;
  std::vector<bool> in_run(static_cast<std::size_t>(sys.k) + 2, false);
  const int count = static_cast<int>(arcs.size());  // (the over-determined test below)
  for (const auto& [a, b] : held_runs(arcs)) {
    if (a == 0 && b == count - 1) return sys;  // every node fixed: over-determined
    for (int j = a; j <= b; ++j) {
      arc_system::row r;
      r.kind = arc_system::row::length;
      r.arc = j;
      const arc& held = arcs[static_cast<std::size_t>(j)];
      r.limit = std::isfinite(held.target) ? held.target : lim.limit_of(*held.hold);
      sys.rows.push_back(r);
    }
    if (a >= 1 && b + 1 <= sys.k) {
      arc_system::row r;
      r.kind = arc_system::row::translation;
      for (int i = a; i <= b + 1; ++i) r.nodes.push_back({i, sys.sign[static_cast<std::size_t>(i)]});
      sys.rows.push_back(r);
    }
    for (int i = a; i <= b + 1; ++i) in_run[static_cast<std::size_t>(i)] = true;
  }
  for (int i = 1; i <= sys.k; ++i)
    if (!in_run[static_cast<std::size_t>(i)]) {
      arc_system::row r;
      r.kind = arc_system::row::free_switch;
      r.node = i;
      sys.rows.push_back(r);
    }
  sys.valid = static_cast<int>(sys.rows.size()) == sys.k;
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

arc_solution solve_arc_system(const shooting_problem& shooting, const solver_options& options, const vecx& start_u,
                              const std::vector<arc>& arcs, const operations_limits& lim) {
  arc_solution out;
  const arc_system sys = system_of(arcs, lim);
  if (!sys.valid) {
    out.message = "the held arcs fix every switch";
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
      if (row.kind == arc_system::row::length) v = n * (node(x, row.arc + 1) - node(x, row.arc) - row.limit);
      if (row.kind == arc_system::row::translation)
        for (const auto& [i, s] : row.nodes) v += s * e.switching[static_cast<std::size_t>(i - 1)];
      r(nu + q) = v;
    }
    return r;
  };
  const auto times_of = [&](const vecx& x) { return std::vector<double>(x.data() + nu, x.data() + size); };
  const auto function = [&](const vecx& x, bool with_jacobian) {
    newton_evaluation r;
    if (!sorted(x)) {
      r.error = "switch times out of order";
      return r;
    }
    const vecx u = x.head(nu);
    const std::vector<double> times = times_of(x);
    const auto e = shooting.evaluate_structured(u, sys.on_at_start, times, with_jacobian);
    r.ok = e.terminal.ok;
    r.error = e.terminal.error;
    if (!r.ok) return r;
    r.residual = rows_of(x, e);
    if (!with_jacobian) return r;
    r.jacobian = matx::Zero(size, size);
    r.jacobian.topLeftCorner(nu, nu) = e.terminal.jacobian;
    for (int q = 0; q < k; ++q) {
      const auto& row = sys.rows[static_cast<std::size_t>(q)];
      if (row.kind == arc_system::row::free_switch)
        r.jacobian.block(nu + q, 0, 1, nu) = e.switching_jacobian.row(row.node - 1);
      if (row.kind == arc_system::row::translation)
        for (const auto& [i, s] : row.nodes) r.jacobian.block(nu + q, 0, 1, nu) += s * e.switching_jacobian.row(i - 1);
    }
    // d/dt_j by central differences, the step inside the neighbouring arcs, as the
    // multiple-arc Newton does (solve/multi_arc.cpp): the residual is smooth in t_j.
    for (int j = 0; j < k; ++j) {
      const double before = node(x, j + 1) - node(x, j), after = node(x, j + 2) - node(x, j + 1);
      const double h = std::min(1e-3, 0.25 * std::min(before, after));
      vecx plus = x, minus = x;
      plus(nu + j) += h;
      minus(nu + j) -= h;
      const auto ep = shooting.evaluate_structured(u, sys.on_at_start, times_of(plus), false);
      const auto em = shooting.evaluate_structured(u, sys.on_at_start, times_of(minus), false);
      if (!ep.terminal.ok || !em.terminal.ok) {
        r.ok = false;
        r.error = "difference step failed";
        return r;
      }
      r.jacobian.col(nu + j) = (rows_of(plus, ep) - rows_of(minus, em)) / (2 * h);
    }
    return r;
  };
  vecx tolerances(size);
  tolerances.head(nu) = solve_steps::shooting_tolerances(shooting, options);
  // c S(t_i) to 1e-14 (solve/rescues.cpp's switching tolerance); a held length to
  // 1e-9 s (n 1e-9 ~ 1e-12); a translation row sums two or more c S values.
  for (int q = 0; q < k; ++q) {
    const auto kind = sys.rows[static_cast<std::size_t>(q)].kind;
    tolerances(nu + q) = kind == arc_system::row::length        ? n * 1e-9
                         : kind == arc_system::row::translation ? 4e-14
                                                                : 1e-14;
  }
  newton_settings settings = solve_steps::newton_from(options);
  settings.max_bisections = std::max(options.max_bisections, 20);
  settings.max_iterations = 30;
  settings.least_squares_if_singular = true;
  const newton_outcome newton = damped_newton(function, z, tolerances, settings);
  out.iterations = newton.iterations;
  out.message = newton.message;
  out.unknowns = newton.unknowns.head(nu);
  out.switches = times_of(newton.unknowns);
  if (newton.status != newton_status::converged) return out;
  out.at = shooting.evaluate_structured(out.unknowns, sys.on_at_start, out.switches, false);
  out.converged = out.at.terminal.ok;
  return out;
}

// solve_arc_system with each held arc's length continued from its length in `arcs` to its
// limit: a burn of 0.5 s held at 10 s moves the target by far more than Newton's basin
// (the plan's delta-v grows 20 times), so the limit is reached in steps, each solved
// from the last, doubled after a success and halved after a failure (down to 1/256).
arc_solution solve_continued(const shooting_problem& shooting, const solver_options& options, const vecx& start_u,
                             std::vector<arc>& arcs, const operations_limits& lim, int& iterations) {
  std::vector<double> from(arcs.size(), NAN), to(arcs.size(), NAN);
  for (std::size_t j = 0; j < arcs.size(); ++j)
    if (arcs[j].hold) from[j] = arcs[j].length(), to[j] = lim.limit_of(*arcs[j].hold);
  const double tf = shooting.problem().duration_s;
  vecx u = start_u;
  double s = 0, step = 1;
  arc_solution last;
  last.message = "no step taken";
  while (s < 1) {
    const double next = std::min(1.0, s + step);
    std::vector<arc> trial = arcs;
    for (std::size_t j = 0; j < trial.size(); ++j)
      if (trial[j].hold) trial[j].target = from[j] + next * (to[j] - from[j]);
    arc_solution sol = solve_arc_system(shooting, options, u, trial, lim);
    iterations += sol.iterations;
    if (sol.converged) {
      s = next;
      u = sol.unknowns;
      for (std::size_t j = 0; j < arcs.size(); ++j) {
        arcs[j].start = j == 0 ? 0.0 : sol.switches[j - 1];
        arcs[j].end = j + 1 < arcs.size() ? sol.switches[j] : tf;
      }
      last = std::move(sol);
      step = std::min(1.0, 2 * step);
    } else {
      last = std::move(sol);
      last.converged = false;
      step /= 2;
      if (step < 1.0 / 256) return last;
    }
  }
  for (auto& a : arcs) a.target = NAN;
  return last;
}

// The KKT multipliers of the held arcs: for each run of held arcs, d m/dt_i + sum_j mu_j
// d g_j/dt_i = 0 at each of its free switches (g_j = length - limit >= 0 for a minimum,
// limit - length >= 0 for a maximum), solved in the least-squares sense.
std::vector<double> multipliers(const std::vector<arc>& arcs, const std::vector<double>& switching, double thrust_N,
                                double exhaust_velocity_mps) {
  std::vector<double> mu(arcs.size(), NAN);
  const int k = static_cast<int>(arcs.size()) - 1;
  for (const auto& [a, b] : held_runs(arcs)) {
    std::vector<int> nodes;
    for (int i = a; i <= b + 1; ++i)
      if (i >= 1 && i <= k) nodes.push_back(i);
    matx g = matx::Zero(static_cast<int>(nodes.size()), b - a + 1);
    vecx dm(static_cast<int>(nodes.size()));
    for (std::size_t r = 0; r < nodes.size(); ++r) {
      const int i = nodes[r];
      const double s = arcs[static_cast<std::size_t>(i - 1)].burn ? 1.0 : -1.0;
      dm(static_cast<int>(r)) = s * thrust_N * switching[static_cast<std::size_t>(i - 1)] / exhaust_velocity_mps;
      for (int j = a; j <= b; ++j) {
        const double sense = *arcs[static_cast<std::size_t>(j)].hold == hold_kind::max_burn ? -1.0 : 1.0;
        if (i == j + 1) g(static_cast<int>(r), j - a) += sense;
        if (i == j) g(static_cast<int>(r), j - a) -= sense;
      }
    }
    const vecx m = g.colPivHouseholderQr().solve(-dm);
    for (int j = a; j <= b; ++j) mu[static_cast<std::size_t>(j)] = m(j - a);
  }
  return mu;
}

struct candidate_plan {
  std::vector<arc> arcs;
  arc_solution solution;
  std::vector<double> mu;
  std::vector<std::string> decisions;
  bool ok = false;
  std::string why;
  double final_mass = -INFINITY;
};

// The active-set loop from a schedule: solve, hold any free arc that breaks a limit,
// release any hold whose multiplier has the wrong sign, until neither happens.
candidate_plan active_set(const shooting_problem& shooting, const solver_options& options, const vecx& start_u,
                          std::vector<arc> arcs, const operations_limits& lim, int& iterations) {
  candidate_plan plan;
  const transfer_problem& p = shooting.problem();
  const double tf = p.duration_s;
  // The multipliers' scale is the engine's mass flow T/c (|S| ~ 1/c): -1e-6 of it is
  // rounding, not a wrong sign.
  const double mu_tolerance = 1e-6 * p.thrust_N / p.exhaust_velocity_mps;
  vecx u = start_u;
  constexpr int max_rounds = 8;
  for (int round = 0; round < max_rounds; ++round) {
    arc_solution s = solve_continued(shooting, options, u, arcs, lim, iterations);
    if (!s.converged) {
      plan.why = "the multiple-arc Newton did not converge (" + s.message + ")";
      return plan;
    }
    u = s.unknowns;
    std::vector<arc> now = arcs;
    for (std::size_t j = 0; j < now.size(); ++j) {
      now[j].start = j == 0 ? 0.0 : s.switches[j - 1];
      now[j].end = j + 1 < now.size() ? s.switches[j] : tf;
    }
    const auto mu = multipliers(now, s.at.switching, p.thrust_N, p.exhaust_velocity_mps);
    bool changed = false;
    for (std::size_t j = 0; j < now.size(); ++j)
      if (now[j].hold && mu[j] < -mu_tolerance) {
        now[j].hold.reset();
        changed = true;
      }
    if (!changed)
      for (std::size_t j = 0; j < now.size(); ++j)
        if (!now[j].hold)
          if (const auto broken = broken_limit(now, j, lim)) {
            now[j].hold = broken;
            changed = true;
          }
    arcs = now;
    if (!changed) {
      plan.arcs = arcs;
      plan.solution = std::move(s);
      plan.mu = mu;
      plan.ok = true;
      plan.final_mass = plan.solution.at.terminal.mass_final_kg;
      return plan;
    }
    // (a newly held arc is continued to its limit by the next solve)
  }
  plan.why = "the active set did not settle in 8 rounds";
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
  if (result.status != solve_status::converged) {
    report.message = std::string("not applied: the unconstrained solve is ") + to_string(result.status);
    return finish();
  }
  const double tf = problem.duration_s;
  const operations_limits lim{operations.min_burn_s, operations.min_coast_s, operations.max_burn_s};
  // A proof of infeasibility: the constraints bound the total burn time (at most
  // (tf + min_coast) / (min_burn + min_coast) burns of at most max_burn_s each, at most
  // max_on_s in each of ceil(tf / window_s) windows), so the delta-v of any plan under them
  // is at most c ln(m0 / (m0 - T t_max / c)); below the certified dual bound, which every
  // plan's delta-v is above, no plan reaches the target.
  {
    double on_max = tf;
    if (std::isfinite(lim.max_burn) && lim.min_burn + lim.min_coast > 0)
      on_max = std::min(on_max, std::floor((tf + lim.min_coast) / (lim.min_burn + lim.min_coast)) * lim.max_burn);
    if (operations.duty_cycle)
      on_max = std::min(on_max, std::ceil(tf / operations.duty_cycle->window_s) * operations.duty_cycle->max_on_s);
    const double spent = problem.thrust_N / problem.exhaust_velocity_mps * on_max;
    const double dv_max = spent < problem.mass_kg
                              ? problem.exhaust_velocity_mps * std::log(problem.mass_kg / (problem.mass_kg - spent))
                              : INFINITY;
    if (dv_max < result.dual_bound_mps) {
      std::ostringstream m;
      m << "infeasible under the operations constraints: they allow at most " << on_max << " s of burn, " << dv_max
        << " m/s, below the certified lower bound " << result.dual_bound_mps << " m/s of every plan";
      result.status = solve_status::infeasible;
      result.termination = termination_type::infeasible;
      result.message = m.str();
      report.message = result.message;
      return finish();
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
  std::vector<std::size_t> short_arcs, long_burns;
  for (std::size_t j = 0; j < original.size(); ++j)
    if (const auto broken = broken_limit(original, j, lim))
      (*broken == hold_kind::max_burn ? long_burns : short_arcs).push_back(j);
  const bool free_drift = result.burn_arcs == 0;
  if (free_drift || (short_arcs.empty() && long_burns.empty())) {
    report.unconstrained_flyable = true;
    report.penalty_mps = 0;
    report.max_limit_violation_s = 0;
    if (!window_ok(original)) {
      result.status = solve_status::failed;
      result.message = "operations: the plan breaks the duty cycle (" + seconds(report.max_window_on_s) +
                       " of burn in a window of " + seconds(operations.duty_cycle->window_s) +
                       "); roeopt checks the duty cycle but does not optimise under it";
      report.message = result.message;
    } else {
      report.message = "the unconstrained optimum meets every operations constraint";
    }
    return finish();
  }

  const shooting_problem shooting(problem, solve_steps::integration_from(options));
  const vecx start_u = shooting.unknowns_from_costates({result.lambda0, result.lambda_m0});
  // Every combination of stretch (0) or remove (1) for the short arcs, up to 6 of them
  // (a short burn beside a short coast near each end of a near-free-drift transfer);
  // beyond that the two uniform choices. Combinations that give the same schedule (a
  // removed coast merges its burns whatever was decided for them) are solved once.
  std::vector<unsigned> choices;
  const std::size_t m = short_arcs.size();
  if (m <= 6)
    for (unsigned c = 0; c < (1u << m); ++c) choices.push_back(c);
  else
    choices = {0u, ~0u};
  std::vector<std::vector<double>> tried;
  candidate_plan best;
  std::string last_why;
  int iterations = 0;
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
        arcs[j].burn = !arcs[j].burn;  // merged with its neighbours below
        d << "removed";
      } else {
        const hold_kind kind = arcs[j].burn ? hold_kind::min_burn : hold_kind::min_coast;
        arcs[j].hold = kind;  // continued to its limit by the solve
        d << "stretched to " << to_text(kind) << "_s";
      }
      decisions.push_back(d.str());
    }
    for (std::size_t j : long_burns) {
      arcs[j].hold = hold_kind::max_burn;
      decisions.push_back("burn " + std::to_string(j) + " (" + seconds(original[j].length()) + "): held at max_burn_s");
    }
    if (!fits) continue;
    arcs = merged(arcs);
    if (arcs.size() == 1 && !arcs.front().burn) continue;  // no burn left: the target is not the free drift
    // The schedule's signature: its first arc's kind, then each arc's end and hold.
    std::vector<double> signature{arcs.front().burn ? 1.0 : 0.0};
    for (const arc& a : arcs)
      signature.insert(signature.end(), {a.end, a.hold ? 1.0 + static_cast<double>(*a.hold) : 0.0});
    if (std::find(tried.begin(), tried.end(), signature) != tried.end()) continue;
    tried.push_back(signature);
    ++report.candidates;
    candidate_plan plan = active_set(shooting, options, start_u, arcs, lim, iterations);
    if (!plan.ok) {
      last_why = plan.why;
      continue;
    }
    plan.decisions = decisions;
    if (!best.ok || plan.final_mass > best.final_mass) best = std::move(plan);
  }
  result.iterations += iterations;
  if (!best.ok) {
    result.status = solve_status::failed;
    result.termination = termination_type::not_converged;
    result.message = "operations: no plan meets the burn constraints (" + std::to_string(report.candidates) +
                     " structures tried" + (last_why.empty() ? "" : "; last: " + last_why) + "); not proven infeasible";
    report.message = result.message;
    return finish();
  }

  // The constrained plan replaces the result; its switch list is part of the answer.
  const shooting_costates costates = shooting.costates_from_unknowns(best.solution.unknowns);
  const shooting_evaluation& ev = best.solution.at.terminal;
  result.lambda0 = costates.lambda0;
  result.lambda_m0 = costates.lambda_m0;
  result.final_mass_kg = ev.mass_final_kg;
  result.propellant_kg = problem.mass_kg - ev.mass_final_kg;
  result.delta_v_mps = problem.exhaust_velocity_mps * std::log(problem.mass_kg / ev.mass_final_kg);
  result.switch_times_s = best.solution.switches;
  result.thrust_on_at_start = best.arcs.front().burn;
  result.schedule_prescribed = true;
  result.singular_arc = false;
  double burn_time = 0;
  int burns = 0;
  for (const arc& a : best.arcs)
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
  report.decisions = best.decisions;
  const double mu_tolerance = 1e-6 * problem.thrust_N / problem.exhaust_velocity_mps;
  bool multipliers_ok = true;
  report.max_free_switching = 0;
  report.max_limit_violation_s = 0;
  std::vector<bool> free_node(best.arcs.size() + 1, true);
  for (std::size_t j = 0; j < best.arcs.size(); ++j) {
    const arc& a = best.arcs[j];
    if (const auto broken = broken_limit(best.arcs, j, lim)) {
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
    c.multiplier_kg_per_s = best.mu[j];
    c.sign_ok = best.mu[j] >= -mu_tolerance;
    multipliers_ok = multipliers_ok && c.sign_ok;
    report.max_limit_violation_s = std::max(report.max_limit_violation_s, std::abs(a.length() - c.limit_s));
    report.active.push_back(c);
  }
  for (std::size_t i = 1; i < best.arcs.size(); ++i)
    if (free_node[i])
      report.max_free_switching = std::max(report.max_free_switching, std::abs(best.solution.at.switching[i - 1]));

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
  const bool windows = window_ok(best.arcs);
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
    if (!windows)
      message << " the duty cycle (" << seconds(report.max_window_on_s)
              << " of burn in a window; roeopt checks the duty cycle but does not optimise under it)";
  }
  result.message = message.str();
  report.message = result.message;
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
