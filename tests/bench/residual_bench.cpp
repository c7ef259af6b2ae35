// Micro-benchmark: the time of one evaluation of the shooting map (residual, and
// residual with Jacobian) at the converged costates of each thesis case, for the
// semi-analytic core (evaluate) and for the Odeint propagation it is checked against
// (evaluate_integrated). Usage: roeopt_bench_residual CONFIG.yaml... (scripts/bench-solve.sh
// runs it pinned to one core). Not a unit test: the figures are quoted in scripts/README.md.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "io/case_config.hpp"
#include "ocp/shooting.hpp"
#include "solve/solver.hpp"

#include "bench_util.hpp"

using namespace roeopt;

namespace {

// Median over 15 batches of the time per call of f, a batch lasting about 20 ms.
template <class F>
double microseconds_per_call(const F& f) {
  int per_batch = 1;
  for (;;) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < per_batch; ++i) f();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > 0.02) break;
    per_batch *= 2;
  }
  std::vector<double> batches;
  for (int b = 0; b < 15; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < per_batch; ++i) f();
    batches.push_back(1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / per_batch);
  }
  return bench::median(batches);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CONFIG.yaml...\n", argv[0]);
    return 2;
  }
  std::printf("%-32s %6s %5s %12s %12s %12s %12s\n", "case", "revs", "sw", "residual_us", "with_jac_us", "odeint_us",
              "odeint_jac_us");
  for (int a = 1; a < argc; ++a) {
    const case_config config = load_case_config(argv[a]);
    const solve_result r = solve(config.problem, config.solver);
    integration_settings settings;
    settings.rel_tol = config.solver.integration_rel_tol;
    settings.abs_tol = config.solver.integration_abs_tol;
    settings.max_step_rad = constants::two_pi * config.solver.max_step_fraction;
    const shooting_problem shooting(config.problem, settings);
    const vecx u = shooting.unknowns_from_costates({r.lambda0, r.lambda_m0});
    double sink = 0;  // keeps the calls from being optimised away
    const double residual = microseconds_per_call([&] { sink += shooting.evaluate(u, false).residual(0); });
    const double jacobian = microseconds_per_call([&] { sink += shooting.evaluate(u, true).jacobian(0, 0); });
    const double odeint = microseconds_per_call([&] { sink += shooting.evaluate_integrated(u, false).residual(0); });
    const double odeint_jacobian =
        microseconds_per_call([&] { sink += shooting.evaluate_integrated(u, true).jacobian(0, 0); });
    std::string name = argv[a];
    name = name.substr(name.find_last_of('/') + 1);
    const double revolutions = config.problem.duration_s * config.problem.chief.mean_motion_rad_s / constants::two_pi;
    std::printf("%-32s %6.2f %5zu %12.1f %12.1f %12.1f %12.1f%s\n", name.c_str(), revolutions, r.switch_times_s.size(),
                residual, jacobian, odeint, odeint_jacobian, sink == 12345.678 ? " " : "");
  }
  std::printf("(median of 15 batches of ~20 ms; at the converged costates of each case)\n");
  return 0;
}
