// Robustness on random problems: solves COUNT random transfers (seed SEED) and prints
// how many converge, with each failure. Not a unit test: the figures are quoted in
// the README, "Performance" (and their history in scripts/README.md, "Random problems"),
// with the machine they ran on.
//
//   build/roeopt_bench_random COUNT SEED [ANSWERS]
//
// With ANSWERS, each problem's answer goes to that file, a line per problem (index,
// status, delta-v [m/s], switch count, switch times [s]), so that two builds' answers
// can be compared line by line.
// The problems: tests/random_problems.hpp, with the thrust 10^0.02..10^3.02 times the
// problem's minimum thrust.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "../random_problems.hpp"
#include "solve/solver.hpp"

using namespace roeopt;

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: %s COUNT SEED [ANSWERS]\n", argv[0]);
    return 2;
  }
  std::FILE* answers = argc == 4 ? std::fopen(argv[3], "w") : nullptr;
  if (argc == 4 && !answers) {
    std::fprintf(stderr, "%s: cannot write %s\n", argv[0], argv[3]);
    return 2;
  }
  const int count = std::atoi(argv[1]);
  std::mt19937 rng(static_cast<unsigned>(std::atoi(argv[2])));
  int converged = 0, infeasible = 0, failed = 0;
  double total_s = 0, slowest_s = 0;
  for (int k = 0; k < count; ++k) {
    test::random_problem drawn = test::draw_random_problem(rng);
    transfer_problem& p = drawn.problem;
    const double revolutions = drawn.revolutions, scale = drawn.change_scale, ratio = drawn.thrust_ratio;
    const double min_thrust_N = solve(p, solver_options{}).min_thrust_N;
    if (!(min_thrust_N > 0)) {
      ++failed;
      std::printf("%d: no minimum thrust\n", k);
      continue;
    }
    p.thrust_N = min_thrust_N * ratio;
    const auto started = std::chrono::steady_clock::now();
    const solve_result r = solve(p, solver_options{});
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    total_s += s;
    if (answers) {
      std::fprintf(answers, "%d %s %.12g %zu", k, to_string(r.status), r.delta_v_mps, r.switch_times_s.size());
      for (const double t : r.switch_times_s) std::fprintf(answers, " %.9f", t);
      std::fprintf(answers, "\n");
    }
    slowest_s = std::max(slowest_s, s);
    if (r.status == solve_status::converged) {
      ++converged;
      if (s > 1.0)
        std::printf("%d: slow: %s, %.3f revolutions, thrust %.1f Tmin, path %s (%.2f s)\n", k,
                    p.dimension == 4 ? "planar" : "3D", revolutions, ratio, to_string(r.path), s);
    } else if (r.status == solve_status::infeasible) {
      ++infeasible;
    } else {
      ++failed;
      std::printf("%d: failed: %s, %.3f revolutions, thrust %.1f Tmin, change scale %.3g: %s (%.2f s)\n", k,
                  p.dimension == 4 ? "planar" : "3D", revolutions, ratio, scale, r.message.c_str(), s);
    }
  }
  std::printf("%d problems (seed %s): converged %d, infeasible %d, failed %d; solve time mean %.3f s, max %.3f s\n",
              count, argv[2], converged, infeasible, failed, total_s / count, slowest_s);
  if (answers) std::fclose(answers);
  return 0;
}
