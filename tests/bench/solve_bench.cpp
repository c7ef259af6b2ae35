// Benchmark: time per cold and per warm-started solve of the thesis cases.
// Usage: roeopt_bench_solve CONFIG.yaml... (run pinned to one core by scripts/bench-solve.sh)
//
// Cold: no guess (convex companion + exact shooting + verification).
// Warm: started from the converged solution of a neighbouring problem, as a sweep
// does: the target dlambda moved by 20 m (about one cell of a 101 x 101 map).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "io/case_config.hpp"
#include "solve/solver.hpp"

#include "bench_util.hpp"

using namespace roeopt;

using roeopt::bench::median;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CONFIG.yaml...\n", argv[0]);
    return 2;
  }
  const int repeats = 30;
  std::printf("%-36s %8s %10s %8s %10s %8s %8s\n", "case", "status", "cold_ms", "cold_it", "warm_ms", "warm_it",
              "dv_mps");
  for (int a = 1; a < argc; ++a) {
    const case_config config = load_case_config(argv[a]);
    std::vector<double> cold_ms, warm_ms;
    solve_result cold, warm;
    transfer_problem neighbour = config.problem;
    neighbour.roe_final_m(roe_l) += 20.0;
    const solve_result neighbour_solution = solve(neighbour, config.solver);
    for (int k = 0; k < repeats; ++k) {
      auto t0 = std::chrono::steady_clock::now();
      cold = solve(config.problem, config.solver);
      auto t1 = std::chrono::steady_clock::now();
      cold_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (neighbour_solution.status == solve_status::converged) {
        t0 = std::chrono::steady_clock::now();
        warm = solve(config.problem, config.solver, neighbour_solution.as_guess());
        t1 = std::chrono::steady_clock::now();
        warm_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      }
    }
    std::string name = argv[a];
    name = name.substr(name.find_last_of('/') + 1);
    std::printf("%-36s %8s %10.2f %8d %10.2f %8d %8.4f\n", name.c_str(), to_string(cold.status), median(cold_ms),
                cold.iterations, warm_ms.empty() ? NAN : median(warm_ms), warm_ms.empty() ? -1 : warm.iterations,
                cold.delta_v_mps);
  }
  std::printf("(median of %d runs; warm = started from the solution with the target dlambda moved by 20 m)\n", repeats);
  return 0;
}
