// Benchmark: wall time of truth flights (model.md sec. 9) on the thesis chief, two-body and
// J2, coasting and thrusting, 2 and 15 revolutions. Usage: roeopt_bench_truth (no arguments).
// Target: a 2-revolution flight in at most ~20 ms in Release.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/constants.hpp"
#include "dynamics/truth_propagation.hpp"

using namespace roeopt;

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main() {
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
  return 0;
}
