// The cost of the operations constraints on the thesis cases (README, "Flyable plans"):
// for each case and each limit, the thread CPU time of the unconstrained solve (solve())
// and of the constrained one (solve_operational(): the same solve, then the active-set
// method), the penalty and the outcome. After one run of each not counted (it fills the
// per-thread tables), the two run in turn REPEATS times, so that a drift of the machine's
// speed falls on both alike: each time is the median of its runs, and the ratio the
// median of the pairs' ratios. Not a unit test: the figures are quoted in the README
// with the machine they ran on.
//
//   build/roeopt_bench_operations [REPEATS [CASE LIMIT...]]
//
// With CASE (a configs/ name without .yaml) and LIMITs (each a --set assignment, e.g.
// operations.min_coast_s=3900), that case under each limit instead of the 35 pairs.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "io/case_config.hpp"
#include "solve/burn_constraints.hpp"

using namespace roeopt;

namespace {

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <class F>
double timed(F&& run) {
  const double started = thread_cpu_s();
  run();
  return thread_cpu_s() - started;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct paired_times {
  double first_s, second_s, ratio;  // medians: each one's time, and of the pairs' second / first
};

// One run of each not counted, then `repeats` pairs in turn.
template <class F, class G>
paired_times in_turn(int repeats, F&& first, G&& second) {
  first();
  second();
  std::vector<double> a, b, ratios;
  for (int k = 0; k < repeats; ++k) {
    a.push_back(timed(first));
    b.push_back(timed(second));
    ratios.push_back(b.back() / a.back());
  }
  return {median(a), median(b), median(ratios)};
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  std::vector<std::string> cases = {"case-b-planar-12.7",    "case-b-planar-25.4", "case-b-planar-31.8",
                                    "case-c-3d-12.7",        "case-c-3d-25.4",     "case-c-3d-50.9",
                                    "case-a-rephasing-750km"};
  std::vector<std::string> limits = {"operations.min_burn_s=300", "operations.min_coast_s=3300",
                                     "operations.max_burn_s=1000",
                                     "operations.duty_cycle={window_s: 5880, max_on_s: 2400}",
                                     "operations.duty_cycle={window_s: 3000, max_on_s: 600}"};
  if (argc > 3) {
    cases = {argv[2]};
    limits.assign(argv + 3, argv + argc);
  } else if (argc == 3) {
    std::fprintf(stderr, "usage: roeopt_bench_operations [REPEATS [CASE LIMIT...]]\n");
    return 2;
  }
  std::printf("%-24s %-54s %9s %9s %7s %12s %s\n", "case", "limit", "plain_ms", "ops_ms", "ratio", "penalty_mps",
              "status");
  double worst_bound = 0;  // the largest ratio among the plans that converged with a limit binding
  double worst_any = 0;    // and among every outcome (failed and infeasible included)
  for (const std::string& name : cases) {
    const std::string path = std::string(ROEOPT_SOURCE_DIR) + "/configs/" + name + ".yaml";
    const case_config plain_config = load_case_config(path);
    for (const std::string& limit : limits) {
      const case_config c = load_case_config(path, {limit});
      solve_result r;
      const paired_times t = in_turn(
          repeats, [&] { (void)solve(plain_config.problem, plain_config.solver); },
          [&] { r = solve_operational(c.problem, c.solver, std::nullopt, c.operations); });
      const double penalty = r.operations ? r.operations->penalty_mps : NAN;
      const bool binding = r.status == solve_status::converged && r.operations && !r.operations->unconstrained_flyable;
      if (binding) worst_bound = std::max(worst_bound, t.ratio);
      worst_any = std::max(worst_any, t.ratio);
      std::printf("%-24s %-54s %9.3f %9.3f %7.2f %12.3g %s%s\n", name.c_str(), limit.c_str(), 1e3 * t.first_s,
                  1e3 * t.second_s, t.ratio, penalty, to_string(r.status), binding ? " (a limit binds)" : "");
    }
  }
  std::printf("largest ratio where a limit binds and the plan converges: %.2f; over every outcome: %.2f\n", worst_bound,
              worst_any);
  return 0;
}
