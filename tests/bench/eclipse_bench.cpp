// Benchmark: what the Earth's shadow costs a solve. For each config (its eclipse on) and
// each chief RAAN given, the median time of a cold and of a warm-started solve with the
// shadow, and of the same solves with the shadow off (the same problem, its thrust
// availability dropped), interleaved so that a loaded machine slows both alike, and
// their ratios; then the time to compute the shadow itself (the decode's timeline), and
// a cold solve in the deputy's own shadow (eclipse.shadow_of: deputy).
// Each figure is the best of the runs: on a shared machine a solve of 2 ms is often cut
// by another process's time slice (a bimodal 2 / 6 ms), which a median does not remove.
// Usage: roeopt_bench_eclipse CONFIG.yaml [RAAN_DEG...]   (scripts/bench-eclipse.sh)
//
// Warm: started from the converged solution of a neighbouring problem, as a sweep does:
// the target dlambda moved by 20 m (solve_bench.cpp's neighbour).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "dynamics/eclipse.hpp"
#include "io/case_config.hpp"
#include "solve/deputy_shadow.hpp"
#include "solve/solver.hpp"

using namespace roeopt;

namespace {

double best(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CONFIG.yaml [RAAN_DEG...]\n", argv[0]);
    return 2;
  }
  std::vector<std::string> raans;
  for (int a = 2; a < argc; ++a) raans.emplace_back(argv[a]);
  if (raans.empty()) raans.emplace_back("");
  const int repeats = 30;
  std::printf("%-8s %9s %9s %9s %6s %9s %9s %6s %9s %10s %8s %6s\n", "raan_deg", "dv_mps", "cold_ms", "off_ms", "ratio",
              "warm_ms", "off_ms", "ratio", "shadow_ms", "status", "own_ms", "rounds");
  for (const std::string& raan : raans) {
    std::vector<std::string> overrides;
    if (!raan.empty()) overrides.push_back("chief.raan_deg=" + raan);
    const case_config config = load_case_config(argv[1], overrides);
    if (!config.problem.thrust_restricted()) {
      std::printf("%-8s (no shadow on this transfer)\n", raan.c_str());
      continue;
    }
    transfer_problem off = config.problem;
    off.availability.reset();
    transfer_problem neighbour = config.problem, neighbour_off = off;
    neighbour.roe_final_m(roe_l) += 20.0;
    neighbour_off.roe_final_m(roe_l) += 20.0;
    const solve_result start = solve(neighbour, config.solver), start_off = solve(neighbour_off, config.solver);
    std::vector<double> cold, cold_off, warm, warm_off, shadow, own;
    int rounds = 0;
    solve_result answer;
    for (int k = 0; k < repeats; ++k) {
      auto t0 = std::chrono::steady_clock::now();
      answer = solve(config.problem, config.solver);
      cold.push_back(ms_since(t0));
      t0 = std::chrono::steady_clock::now();
      solve(off, config.solver);
      cold_off.push_back(ms_since(t0));
      if (start.status == solve_status::converged && start_off.status == solve_status::converged) {
        t0 = std::chrono::steady_clock::now();
        solve(config.problem, config.solver, start.as_guess());
        warm.push_back(ms_since(t0));
        t0 = std::chrono::steady_clock::now();
        solve(off, config.solver, start_off.as_guess());
        warm_off.push_back(ms_since(t0));
      }
      // A cold solve in the deputy's own shadow (eclipse.shadow_of: deputy, with its re-plans).
      t0 = std::chrono::steady_clock::now();
      const solve_result in_own = solve_in_shadow(config.problem, config.solver, std::nullopt, {}, config.eclipse.model,
                                                  shadow_body::deputy, config.epoch->julian_date());
      own.push_back(ms_since(t0));
      rounds = in_own.planned_shadow ? in_own.planned_shadow->shadow_rounds : -1;
      t0 = std::chrono::steady_clock::now();
      // The ephemeris overload: computed each time (the other one is cached per thread).
      const eclipse_timeline timeline =
          chief_eclipses(config.eclipse.model,
                         chief_ephemeris(config.problem.chief, config.problem.model, config.epoch->julian_date()),
                         config.problem.duration_s);
      shadow.push_back(ms_since(t0));
      if (timeline.availability.pieces().size() != config.problem.availability->pieces().size()) return 1;
    }
    const double c = best(cold), co = best(cold_off);
    const double w = warm.empty() ? NAN : best(warm), wo = warm_off.empty() ? NAN : best(warm_off);
    std::printf("%-8s %9.5f %9.2f %9.2f %6.2f %9.2f %9.2f %6.2f %9.2f %10s %8.2f %6d\n",
                raan.empty() ? "-" : raan.c_str(), answer.delta_v_mps, c, co, c / co, w, wo, w / wo, best(shadow),
                to_string(answer.status), best(own), rounds);
  }
  std::printf(
      "(best of %d runs each, interleaved; off = the same problem without its shadow; warm = started from\n"
      " the solution with the target dlambda moved by 20 m; shadow_ms = the timeline alone, not\n"
      " cached: what a sweep point with a new chief pays at its decode; own_ms = a cold solve with\n"
      " eclipse.shadow_of deputy, its re-plans included, and rounds = their number)\n",
      repeats);
  return 0;
}
