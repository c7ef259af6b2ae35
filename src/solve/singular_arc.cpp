#include "solve/singular_arc.hpp"

#include <algorithm>
#include <cmath>

#include "core/constants.hpp"
#include "solve/multi_arc.hpp"

namespace roeopt {

double primer_flatness(const shooting_problem& shooting, const vec6& nu) {
  const transfer_problem& problem = shooting.problem();
  const double tf = problem.duration_s;
  const int count = std::max(16, static_cast<int>(std::ceil(360 * problem.revolutions())));
  double lo = INFINITY, hi = 0;
  for (int j = 0; j <= count; ++j) {
    const double t = tf * j / count;
    const double primer = (shooting.model().final_influence(t, tf).transpose() * nu).norm();
    lo = std::min(lo, primer);
    hi = std::max(hi, primer);
  }
  return hi - lo;
}

bool is_singular(const shooting_problem& shooting, const impulsive_result& impulses) {
  return impulses.status == impulsive_status::converged && !impulses.impulses.empty() &&
         primer_flatness(shooting, impulses.nu) <= singular_flatness_limit;
}

vec6 costates_of_impulsive_dual(const shooting_problem& shooting, const vec6& nu, double mass_kg) {
  const transfer_problem& problem = shooting.problem();
  return (mass_kg / problem.exhaust_velocity_mps) *
         (shooting.model().transition(problem.duration_s, 0.0).transpose() * nu);
}

namespace {

// The smallest b in [a, b_max] with integral of nu over [a, b] >= thrust_s (b_max if none):
// bisection on the monotone integral, to 1e-9 of the interval.
double end_of_thrust(const thrust_availability& nu, double a, double b_max, double thrust_s) {
  if (nu.integral(a, b_max) <= thrust_s) return b_max;
  double lo = a, hi = b_max;
  for (int k = 0; k < 60 && hi - lo > 1e-9 * (b_max - a); ++k) {
    const double mid = 0.5 * (lo + hi);
    (nu.integral(a, mid) < thrust_s ? lo : hi) = mid;
  }
  return hi;
}

// The arc of an impulse at t where the thrust is restricted: `length` seconds of full
// thrust (the integral of nu over the arc) inside the interval where nu > 0 that holds t.
// The masked impulsive optimum puts impulses on the interval's ends, where the umbra
// ends or begins and nu = 0: an arc centred there would thrust in the dark for half its
// length, and in the penumbra nu is small. Such an arc runs into the lit side until it
// holds its thrust, and on the dark side it reaches to the middle of the dark stretch
// (where thrust costs nothing, so that its root of S is free to move there), or to 0 or
// tf when the dark stretch reaches them: the impulsive dual's primer exceeds 1 in the
// dark next to such an impulse, so S > 0 there, and a transfer that starts in the dark
// starts with the thrust on. An interior impulse's arc is centred and grows until it
// holds its thrust. Arcs stay inside [0, tf].
std::pair<double, double> lit_arc(const thrust_availability& nu, double t, double length, double tf) {
  constexpr double at_edge_s = 1e-6;  // impulse times reach the edges to rounding (phi = n t)
  const auto lit = nu.available_intervals();
  for (std::size_t k = 0; k < lit.size(); ++k) {
    const auto [lo, hi] = lit[k];
    if (t < lo - at_edge_s || t > hi + at_edge_s) continue;
    if (nu.integral(lo, hi) <= length) return {lo, hi};
    if (t - lo <= at_edge_s) {
      const double dark_start = k == 0 ? 0.0 : lit[k - 1][1];
      return {dark_start == 0.0 ? 0.0 : 0.5 * (dark_start + lo), end_of_thrust(nu, lo, hi, length)};
    }
    if (hi - t <= at_edge_s) {
      // Mirrored: the largest a with integral over [a, hi] >= length.
      double a_lo = lo, a_hi = hi;
      for (int j = 0; j < 60 && a_hi - a_lo > 1e-9 * (hi - lo); ++j) {
        const double mid = 0.5 * (a_lo + a_hi);
        (nu.integral(mid, hi) < length ? a_hi : a_lo) = mid;
      }
      const double dark_end = k + 1 == lit.size() ? tf : lit[k + 1][0];
      return {a_lo, dark_end == tf ? tf : 0.5 * (hi + dark_end)};
    }
    double w_lo = 0, w_hi = std::max(t - lo, hi - t);
    for (int j = 0; j < 60 && w_hi - w_lo > 1e-9 * (hi - lo); ++j) {
      const double mid = 0.5 * (w_lo + w_hi);
      (nu.integral(std::max(lo, t - mid), std::min(hi, t + mid)) < length ? w_lo : w_hi) = mid;
    }
    return {std::max(lo, t - w_hi), std::min(hi, t + w_hi)};
  }
  const double start = std::clamp(t - 0.5 * length, 0.0, tf - length);
  return {start, start + length};
}

}  // namespace

burn_structure arcs_from_impulses(const transfer_problem& problem, const impulsive_result& impulses, double period_s) {
  const double c = problem.exhaust_velocity_mps, tf = problem.duration_s;
  // The impulses, each spread over the times at its phase if asked (by time: the mass
  // below is spent in that order).
  std::vector<std::pair<double, double>> spread;  // (time, delta-v)
  for (const impulse& k : impulses.impulses) {
    if (!(period_s > 0)) {
      spread.emplace_back(k.time_s, k.dv_mps);
      continue;
    }
    const double first = k.time_s - std::floor(k.time_s / period_s) * period_s;
    const int copies = static_cast<int>(std::floor((tf - first) / period_s)) + 1;
    for (int j = 0; j < copies; ++j) spread.emplace_back(first + j * period_s, k.dv_mps / copies);
  }
  std::sort(spread.begin(), spread.end());
  std::vector<std::pair<double, double>> arcs;
  double mass = problem.mass_kg;
  for (const auto& [time_s, dv_mps] : spread) {
    const double propellant = mass * (1.0 - std::exp(-dv_mps / c));
    const double length = std::min(propellant * c / problem.thrust_N, tf);
    mass -= propellant;
    if (!(length > 1e-6)) continue;  // an impulse too small to make an arc of
    if (problem.thrust_restricted()) {
      arcs.push_back(lit_arc(*problem.availability, time_s, length, tf));
      continue;
    }
    const double start = std::clamp(time_s - 0.5 * length, 0.0, tf - length);
    arcs.emplace_back(start, start + length);
  }
  return structure_of_arcs(arcs, tf);
}

namespace {

// The propagation with the thrust `schedule`, and the ROE rows of its terminal residual
// over their tolerances (empty if the propagation fails: a burn exhausting the mass).
struct scheduled_propagation {
  shooting_evaluation evaluation;
  vecx residual;
};

scheduled_propagation propagate(const shooting_problem& shooting, const vecx& unknowns, const burn_structure& schedule,
                                const vecx& tolerances) {
  const int nd = shooting.problem().dimension;
  scheduled_propagation out{shooting.evaluate(unknowns, false, {}, nullptr, &schedule), {}};
  if (out.evaluation.ok) out.residual = out.evaluation.residual.head(nd).cwiseQuotient(tolerances.head(nd));
  return out;
}

vecx scaled_residual(const shooting_problem& shooting, const vecx& unknowns, const burn_structure& schedule,
                     const vecx& tolerances) {
  return propagate(shooting, unknowns, schedule, tolerances).residual;
}

// Arcs that a step has shrunk to nothing (shorter than `collapse_s`) are removed: two
// switches that meet, a first switch at 0 (the thrust at the start changes), a last at tf.
void drop_collapsed_arcs(burn_structure& schedule, double tf, double collapse_s) {
  auto& t = schedule.switch_times_s;
  while (!t.empty() && t.front() <= collapse_s) {
    schedule.on_at_start = !schedule.on_at_start;
    t.erase(t.begin());
  }
  while (!t.empty() && t.back() >= tf - collapse_s) t.pop_back();
  for (std::size_t i = 0; i + 1 < t.size();) {
    if (t[i + 1] - t[i] <= collapse_s)
      t.erase(t.begin() + static_cast<std::ptrdiff_t>(i), t.begin() + static_cast<std::ptrdiff_t>(i + 2));
    else
      ++i;
  }
}

// Near the minimum thrust the impulses' arcs merge into a few long burns, and their
// switch times alone are fewer than the ROE to be met. A short coast (2 % of the burn) at
// the middle of the longest burn adds two, until there are `wanted`.
void split_longest_burns(burn_structure& schedule, double tf, std::size_t wanted) {
  for (int splits = 0; schedule.switch_times_s.size() < wanted && splits < 8; ++splits) {
    auto& t = schedule.switch_times_s;
    double longest = 0;
    std::size_t at = 0;  // the longest burn is [start, end), start = t[at - 1] or 0
    bool on = schedule.on_at_start;
    for (std::size_t j = 0; j <= t.size(); ++j, on = !on) {
      const double start = j > 0 ? t[j - 1] : 0.0, end = j < t.size() ? t[j] : tf;
      if (on && end - start > longest) {
        longest = end - start;
        at = j;
      }
    }
    if (longest <= 0) return;
    const double start = at > 0 ? t[at - 1] : 0.0, mid = start + 0.5 * longest;
    const auto where = t.begin() + static_cast<std::ptrdiff_t>(at);
    t.insert(where, {mid - 0.01 * longest, mid + 0.01 * longest});
  }
}

// d(scaled residual)/d t_i by central differences: the terminal state is smooth in each
// switch time between its neighbours (a burn's effect is an integral over its arc), and
// the step, a quarter of the nearer neighbour's distance and at most 1 s, keeps the order.
// Measured against steps 10x smaller: the columns agree to 1e-6 relative.
matx schedule_jacobian(const shooting_problem& shooting, const vecx& unknowns, const burn_structure& schedule,
                       const vecx& tolerances, bool& ok) {
  const int nd = shooting.problem().dimension;
  const double tf = shooting.problem().duration_s;
  const auto& t = schedule.switch_times_s;
  matx jacobian(nd, static_cast<Eigen::Index>(t.size()));
  ok = true;
  for (std::size_t i = 0; i < t.size() && ok; ++i) {
    const double before = i > 0 ? t[i - 1] : 0.0, after = i + 1 < t.size() ? t[i + 1] : tf;
    const double h = std::min(1.0, 0.25 * std::min(t[i] - before, after - t[i]));
    burn_structure plus = schedule, minus = schedule;
    plus.switch_times_s[i] += h;
    minus.switch_times_s[i] -= h;
    const vecx rp = scaled_residual(shooting, unknowns, plus, tolerances);
    const vecx rm = scaled_residual(shooting, unknowns, minus, tolerances);
    ok = rp.size() == nd && rm.size() == nd;
    if (ok) jacobian.col(static_cast<Eigen::Index>(i)) = (rp - rm) / (2 * h);
  }
  return jacobian;
}

// Gauss-Newton on the switch times of `schedule`, the costates (`unknowns`) fixed: the
// schedule that reaches the target, if found from this start.
// The schedule from `schedule` that reaches the target, with its propagation (the
// answer's: solve() reports it).
std::optional<std::pair<burn_structure, shooting_evaluation>> reach_target(const shooting_problem& shooting,
                                                                           const vecx& unknowns,
                                                                           burn_structure schedule,
                                                                           const vecx& tolerances, int& iterations) {
  const int nd = shooting.problem().dimension;
  const double tf = shooting.problem().duration_s;
  split_longest_burns(schedule, tf, static_cast<std::size_t>(nd) + 2);
  // An arc shorter than this is gone (1e-9 of tf: well below any burn that matters, and
  // well above the rounding of the switch times).
  const double collapse_s = 1e-9 * tf;
  scheduled_propagation current = propagate(shooting, unknowns, schedule, tolerances);
  const vecx& residual = current.residual;
  constexpr int max_iterations = 40;
  for (int iteration = 0; iteration < max_iterations; ++iteration, ++iterations) {
    if (residual.size() != nd) return std::nullopt;
    if (residual.lpNorm<Eigen::Infinity>() <= 1.0) return std::pair{std::move(schedule), std::move(current.evaluation)};
    auto& t = schedule.switch_times_s;
    if (t.empty()) return std::nullopt;
    bool ok = false;
    const matx jacobian = schedule_jacobian(shooting, unknowns, schedule, tolerances, ok);
    if (!ok) return std::nullopt;
    // The minimum-norm Gauss-Newton step (more switch times than ROE, as a rule), cut
    // where it would first make an arc vanish; that arc is then removed.
    const vecx step = -jacobian.completeOrthogonalDecomposition().solve(residual);
    double to_collapse = INFINITY;
    for (std::size_t j = 0; j <= t.size(); ++j) {
      const double lo = j > 0 ? t[j - 1] : 0.0, hi = j < t.size() ? t[j] : tf;
      const double lo_rate = j > 0 ? step(static_cast<Eigen::Index>(j - 1)) : 0.0;
      const double hi_rate = j < t.size() ? step(static_cast<Eigen::Index>(j)) : 0.0;
      if (hi_rate < lo_rate) to_collapse = std::min(to_collapse, (hi - lo) / (lo_rate - hi_rate));
    }
    double fraction = std::min(1.0, to_collapse);
    bool accepted = false;
    for (int halving = 0; halving < 30 && !accepted; ++halving, fraction *= 0.5) {
      burn_structure trial = schedule;
      for (std::size_t i = 0; i < t.size(); ++i)
        trial.switch_times_s[i] += fraction * step(static_cast<Eigen::Index>(i));
      // Short of the collision the order must hold as it is (rounding could break it at
      // the collision itself, where drop_collapsed_arcs removes the arc that vanished).
      const auto& moved = trial.switch_times_s;
      if (fraction != to_collapse &&
          !(std::is_sorted(moved.begin(), moved.end()) && moved.front() > 0 && moved.back() < tf))
        continue;
      drop_collapsed_arcs(trial, tf, collapse_s);
      scheduled_propagation next = propagate(shooting, unknowns, trial, tolerances);
      if (next.residual.size() == nd && next.residual.norm() < residual.norm()) {
        schedule = std::move(trial);
        current = std::move(next);
        accepted = true;
      }
    }
    if (!accepted) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

std::optional<singular_solution> solve_singular(const shooting_problem& shooting, const impulsive_result& impulses,
                                                const vecx& tolerances) {
  const transfer_problem& problem = shooting.problem();
  // Every schedule along the primer that reaches the target costs delta-v = nu^T d, so
  // the final mass is known before the schedule is: lambda0 = (mf/c) Phi(tf, 0)^T nu and
  // lambda_m0 = mf/m0 give S = 0 throughout (|q| = mf/m0 = lambda_m0) and lambda_m(tf) =
  // |q| / m~(tf) = 1.
  const double final_mass = problem.mass_kg * std::exp(-impulses.delta_v_mps / problem.exhaust_velocity_mps);
  singular_solution out;
  out.costates.lambda0 = costates_of_impulsive_dual(shooting, impulses.nu, final_mass);
  out.costates.lambda_m0 = final_mass / problem.mass_kg;
  out.unknowns = shooting.unknowns_from_costates(out.costates);
  const vecx& unknowns = out.unknowns;
  // First the impulses' own arcs; then (near the minimum thrust, where they merge into
  // long burns whose phase is lost) each impulse spread over every revolution at its
  // phase: the primer's direction and the influence on every ROE but delta-lambda repeat
  // each revolution, so the spread impulses make the same change but in delta-lambda,
  // which the switch times then correct. Measured: the two singular random problems at
  // 1.4 and 2.7 T_min fail from the first start and converge from the second.
  const double period_s = constants::two_pi / shooting.model().arg_latitude_rate();
  for (const double spread_period_s : {0.0, period_s}) {
    const burn_structure start = arcs_from_impulses(problem, impulses, spread_period_s);
    if (start.empty()) continue;
    if (auto reached = reach_target(shooting, unknowns, start, tolerances, out.iterations)) {
      out.schedule = std::move(reached->first);
      out.evaluation = std::move(reached->second);
      return out;
    }
  }
  return std::nullopt;
}

}  // namespace roeopt
