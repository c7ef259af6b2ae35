#include "solve/passive_safety.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "core/constants.hpp"
#include "solve/verification.hpp"

namespace roeopt {

namespace {

Eigen::Vector2d e_vector(const vec6& x) { return {x[roe_ex], x[roe_ey]}; }
Eigen::Vector2d i_vector(const vec6& x) { return {x[roe_ix], x[roe_iy]}; }

// The plan's min_rn_distance_m at sorted times in [0, tf] (sample_plan's X(t)).
class plan_sampler {
 public:
  plan_sampler(const transfer_problem& problem, const solver_options& options, const solve_result& result)
      : m_problem(problem), m_options(options), m_result(result) {}

  // False if the propagation failed; `last` (if given) gets X at the last time.
  bool distances(const std::vector<double>& times, std::vector<double>& out, vec6* last = nullptr) const {
    const auto samples = sample_plan(m_problem, m_options, m_result, times);
    if (samples.size() != times.size()) return false;
    out.resize(times.size());
    for (std::size_t i = 0; i < times.size(); ++i) out[i] = min_rn_distance_m(samples[i].roe_m);
    if (last) *last = samples.back().roe_m;
    return true;
  }

 private:
  const transfer_problem& m_problem;
  const solver_options& m_options;
  const solve_result& m_result;
};

struct path_minimum {
  double distance_m = INFINITY, time_s = NAN, resolution_s = NAN;
};

// The minima over brackets [lo, hi] around local minima of the samples: each round
// resamples a bracket at `subintervals` and shrinks it to the two intervals beside its
// lowest sample, until the spacing is below `resolution_s`. The brackets go through their
// rounds together, every unfinished bracket's times in one propagation of the plan: a
// sample's value depends on its own time only (the propagation does not depend on the
// times asked for), so each bracket sees the samples, and ends at the minimum, it would
// alone, for a third of the propagations. `best` takes them in the brackets' order.
bool refine_brackets(const plan_sampler& sampler, const std::vector<std::array<double, 2>>& brackets,
                     path_minimum& best) {
  constexpr int subintervals = 32;
  constexpr double resolution_s = 1e-3;  // far below any burn-timing precision that matters for safety
  constexpr int max_rounds = 12;         // 16x shrink per round: 1e-3 s from 2.8e11 s
  constexpr std::size_t per_bracket = subintervals + 1;
  struct bracket_state {
    double lo, hi, h = NAN;
    path_minimum local;
    bool done = false;
  };
  std::vector<bracket_state> state;
  for (const auto& b : brackets) state.push_back({b[0], b[1], NAN, path_minimum{}, false});
  std::vector<double> times, sorted_times, sorted_d, d;
  std::vector<std::size_t> active, order;
  for (int round = 0; round < max_rounds; ++round) {
    active.clear();
    times.clear();
    for (std::size_t m = 0; m < state.size(); ++m) {
      if (state[m].done) continue;
      active.push_back(m);
      bracket_state& b = state[m];
      b.h = (b.hi - b.lo) / subintervals;
      for (int j = 0; j <= subintervals; ++j) times.push_back(b.lo + b.h * j);
    }
    if (active.empty()) break;
    // The propagation wants sorted times: sample them sorted, then put them back.
    order.resize(times.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return times[a] < times[b]; });
    sorted_times.resize(times.size());
    for (std::size_t i = 0; i < order.size(); ++i) sorted_times[i] = times[order[i]];
    if (!sampler.distances(sorted_times, sorted_d)) return false;
    d.resize(times.size());
    for (std::size_t i = 0; i < order.size(); ++i) d[order[i]] = sorted_d[i];
    for (std::size_t a = 0; a < active.size(); ++a) {
      bracket_state& b = state[active[a]];
      const auto first = d.begin() + static_cast<std::ptrdiff_t>(a * per_bracket);
      const auto k = static_cast<std::size_t>(std::min_element(first, first + per_bracket) - first);
      const double* t = times.data() + a * per_bracket;
      if (first[static_cast<std::ptrdiff_t>(k)] <= b.local.distance_m)
        b.local = {first[static_cast<std::ptrdiff_t>(k)], t[k], b.h};  // (a tie: the finer spacing)
      if (b.h < resolution_s) {
        b.done = true;
        continue;
      }
      b.lo = t[k == 0 ? 0 : k - 1];
      b.hi = t[std::min(k + 1, per_bracket - 1)];
    }
  }
  for (const bracket_state& b : state)
    if (b.local.distance_m < best.distance_m) best = b.local;
  return true;
}

}  // namespace

double ei_separation_angle_deg(const vec6& roe_m) {
  const Eigen::Vector2d de = e_vector(roe_m), di = i_vector(roe_m);
  const double ne = de.norm(), ni = di.norm();
  if (!(ne > 0) || !(ni > 0)) return NAN;
  // atan2 of the cross and dot products: accurate near 0 and 180 deg, where acos is not.
  const double cross = de.x() * di.y() - de.y() * di.x();
  return std::atan2(std::abs(cross), de.dot(di)) * 180.0 / constants::pi;
}

double min_rn_distance_m(const vec6& roe_m) {
  const Eigen::Vector2d de = e_vector(roe_m), di = i_vector(roe_m);
  const double denominator = de.squaredNorm() + di.squaredNorm() + (de + di).norm() * (de - di).norm();
  if (!(denominator > 0)) return 0.0;  // both vectors zero: the relative orbit is the origin
  return std::sqrt(2.0) * std::abs(de.dot(di)) / std::sqrt(denominator);
}

safety_report assess_passive_safety(const transfer_problem& problem, const solver_options& options,
                                    const solve_result& result, const safety_options& safety) {
  safety_report report;
  if (safety.min_rn_distance_m) report.required_min_rn_distance_m = *safety.min_rn_distance_m;
  const plan_sampler sampler(problem, options, result);
  const int count = std::max(64, static_cast<int>(std::ceil(64 * problem.revolutions())));
  std::vector<double> times(static_cast<std::size_t>(count) + 1);
  for (int i = 0; i <= count; ++i) times[static_cast<std::size_t>(i)] = problem.duration_s * i / count;
  times.insert(times.end(), result.switch_times_s.begin(), result.switch_times_s.end());
  std::sort(times.begin(), times.end());
  std::vector<double> d;
  vec6 final_roe;
  if (!sampler.distances(times, d, &final_roe)) return report;
  report.min_rn_distance_m = min_rn_distance_m(final_roe);
  report.ei_angle_deg = ei_separation_angle_deg(final_roe);
  // No distance is below 0, so a sample at exactly 0 is the path minimum, its time known
  // exactly (resolution 0): nothing to refine. A planar transfer (di = 0) is at 0 all the
  // way, and case C (di = 0 at t = 0) at its first sample; the refinement found the same
  // 0 there, after five more propagations of the plan.
  if (const auto lowest = std::min_element(d.begin(), d.end()); lowest != d.end() && *lowest == 0) {
    report.path_min_rn_distance_m = 0;
    report.path_min_time_s = times[static_cast<std::size_t>(lowest - d.begin())];
    report.path_time_resolution_s = 0;
    return report;
  }
  // Local minima of the samples, lowest first; the three lowest are refined.
  std::vector<std::size_t> minima;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const bool left = i == 0 || d[i] <= d[i - 1];
    const bool right = i + 1 == d.size() || d[i] <= d[i + 1];
    if (left && right) minima.push_back(i);
  }
  std::sort(minima.begin(), minima.end(), [&](std::size_t a, std::size_t b) { return d[a] < d[b]; });
  path_minimum best;
  constexpr std::size_t refined_minima = 3;
  std::vector<std::array<double, 2>> brackets;
  for (std::size_t m = 0; m < std::min(refined_minima, minima.size()); ++m) {
    const std::size_t i = minima[m];
    brackets.push_back({times[i == 0 ? 0 : i - 1], times[std::min(i + 1, times.size() - 1)]});
  }
  if (!refine_brackets(sampler, brackets, best)) return report;
  report.path_min_rn_distance_m = best.distance_m;
  report.path_min_time_s = best.time_s;
  report.path_time_resolution_s = best.resolution_s;
  return report;
}

void add_passive_safety(const transfer_problem& problem, const solver_options& options, const safety_options& safety,
                        solve_result& result) {
  safety_report report = assess_passive_safety(problem, options, result, safety);
  if (safety.min_rn_distance_m && std::isfinite(report.path_min_rn_distance_m)) {
    report.passively_safe = report.path_min_rn_distance_m >= *safety.min_rn_distance_m;
    if (!*report.passively_safe) {
      std::ostringstream message;
      message << "not passively safe: the radial-normal separation falls to " << report.path_min_rn_distance_m
              << " m at t = " << report.path_min_time_s
              << " s, below safety.min_rn_distance_m = " << *safety.min_rn_distance_m << " m";
      result.warnings.push_back(message.str());
    }
  }
  result.safety = report;
}

}  // namespace roeopt
