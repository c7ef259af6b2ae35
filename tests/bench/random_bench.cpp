// Robustness on random problems: solves COUNT random transfers (seed SEED) and prints
// how many converge, with each failure. Not a unit test: the figures are quoted in
// the README (section Performance) with the machine they ran on.
//
//   build/roeopt_bench_random COUNT SEED
//
// A problem: a circular chief at 500-1500 km, deputy 100-500 kg, Isp 300-2300 s, 1-5
// revolutions, planar or 3D (one half each), ROE of up to +-1 km with a change scaled
// by 10^-3..1; the thrust 10^0.02..10^3.02 times the problem's minimum thrust.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "core/constants.hpp"
#include "ocp/problem.hpp"
#include "solve/solver.hpp"

using namespace roeopt;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s COUNT SEED\n", argv[0]);
    return 2;
  }
  const int count = std::atoi(argv[1]);
  std::mt19937 rng(static_cast<unsigned>(std::atoi(argv[2])));
  std::uniform_real_distribution<double> uniform(0, 1);
  int converged = 0, infeasible = 0, failed = 0;
  double total_s = 0, slowest_s = 0;
  for (int k = 0; k < count; ++k) {
    transfer_problem p;
    p.chief = chief_orbit::from_semi_major_axis(constants::earth_radius_m + 500e3 + 1000e3 * uniform(rng),
                                                constants::two_pi * uniform(rng));
    p.mass_kg = 100 + 400 * uniform(rng);
    p.exhaust_velocity_mps = 1000 * constants::g0 * (0.3 + 2 * uniform(rng));
    const double revolutions = 1 + 4 * uniform(rng);
    p.duration_s = revolutions * constants::two_pi / p.chief.mean_motion_rad_s;
    p.dimension = uniform(rng) < 0.5 ? 4 : 6;
    for (int i = 0; i < p.dimension; ++i) {
      p.roe_initial_m(i) = (uniform(rng) - 0.5) * 2000;
      p.roe_final_m(i) = (uniform(rng) - 0.5) * 2000;
    }
    const double scale = std::pow(10.0, -3 * uniform(rng));
    p.roe_final_m = p.roe_initial_m + scale * (p.roe_final_m - p.roe_initial_m);
    p.thrust_N = 1e-3;  // any thrust: the solve reports the minimum thrust either way
    const double min_thrust_N = solve(p, solver_options{}).min_thrust_N;
    const double ratio = std::pow(10.0, 0.02 + 3 * uniform(rng));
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
    slowest_s = std::max(slowest_s, s);
    if (r.status == solve_status::converged) {
      ++converged;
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
  return 0;
}
