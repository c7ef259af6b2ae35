// Benchmark: wall time of truth flights (model.md sec. 9) on the thesis chief, two-body and
// J2, coasting and thrusting, 2 and 15 revolutions, then a plain and a refined solve of
// the thesis's case C "12.7" (configs/case-c-3d-12.7.yaml, run from the repository root or
// given as the first argument). Usage: roeopt_bench_truth [CONFIG].
// Target: a 2-revolution flight in at most ~20 ms in Release.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/constants.hpp"
#include "dynamics/truth_propagation.hpp"
#include "io/case_config.hpp"
#include "solve/truth_check.hpp"

#include "bench_util.hpp"

using namespace roeopt;

using roeopt::bench::median;

int main(int argc, char** argv) {
  const keplerian_elements chief{7121e3, 0.001, 80.0 * constants::deg, 0.0, 0.0, 0.0};
  const vec6 roe = (vec6() << 50, -10000, 230, -50, 89.986, 1.571).finished();
  const double n = std::sqrt(constants::mu_earth / std::pow(chief.semi_major_axis_m, 3));
  const double period = 2.0 * constants::pi / n;
  std::printf("%-10s %-9s %5s %8s %10s %12s\n", "model", "thrust", "revs", "steps", "ms", "final_X_l_m");
  for (truth_model model : {truth_model::two_body, truth_model::j2}) {
    for (bool thrusting : {false, true}) {
      for (int revs : {2, 15}) {
        const double tf = revs * period;
        thrust_schedule s;
        if (thrusting) {
          // Bang-bang: a burn of a tenth of a period in every revolution, along a rotating direction.
          for (int k = 0; k < revs; ++k) {
            s.switch_times_s.push_back((k + 0.2) * period);
            s.switch_times_s.push_back((k + 0.3) * period);
          }
          s.thrust_N = 0.01;
          s.exhaust_velocity_mps = 762.6568 * constants::g0;
          s.direction_rtn = [n](double t) {
            const double al = 0.3 * std::sin(n * t);
            return vec3(std::sin(al), std::cos(al), 0.0);
          };
        }
        truth_settings settings;
        settings.model = model;
        std::vector<double> ms;
        truth_result r;
        for (int k = 0; k < 15; ++k) {
          const auto t0 = std::chrono::steady_clock::now();
          r = fly_truth(chief, roe, 350.0, tf, s, settings);
          ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        std::printf("%-10s %-9s %5d %8d %10.3f %12.3f%s\n", to_string(model), thrusting ? "bang-bang" : "coast", revs,
                    r.steps, median(ms), r.final_roe_m(roe_l), r.ok ? "" : "  FAILED");
      }
    }
  }
  // Solves with the truth check: the planner alone, a flight, and refinement (each the
  // median of 7 cold solves; the refined one includes its re-solves and flights).
  const std::string config_path = argc > 1 ? argv[1] : "configs/case-c-3d-12.7.yaml";
  try {
    const case_config config = load_case_config(config_path);
    std::printf("\n%-28s %-9s %10s %8s %12s\n", "solve (case C 12.7)", "truth", "ms", "rounds", "miss_m");
    for (truth_model model : {truth_model::two_body, truth_model::j2}) {
      for (int mode = model == truth_model::j2 ? 1 : 0; mode < 3; ++mode) {
        truth_options t;
        t.enabled = mode > 0;
        t.model = model;
        t.refine = mode == 2;
        std::vector<double> ms;
        solve_result r;
        for (int k = 0; k < 7; ++k) {
          const auto t0 = std::chrono::steady_clock::now();
          r = solve_with_truth(config.problem, config.solver, std::nullopt, t);
          ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        const char* what = mode == 0 ? "planner only" : mode == 1 ? "planner + truth flight" : "refined";
        std::printf("%-28s %-9s %10.3f %8d %12.3g\n", what, mode ? to_string(model) : "-", median(ms),
                    r.truth ? r.truth->refine_iterations : 0, r.truth ? r.truth->terminal_error_m : NAN);
      }
    }
  } catch (const config_error& e) {
    std::fprintf(stderr, "roeopt_bench_truth: %s\n", e.what());
    return 65;
  }
  return 0;
}
