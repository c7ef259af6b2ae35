// The cost of `roeopt isp-trade` on case B (configs/power-case-b.yaml: 30 grid solves and
// the golden-section search) and of the power-limited bound's Gramian per solve. Not a
// unit test: the figures are quoted in the README (section "Power and specific impulse")
// with the machine they ran on.
//
//   build/roeopt_bench_isp_trade [REPEATS]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "io/case_config.hpp"
#include "solve/isp_trade.hpp"
#include "solve/power_bound.hpp"

using namespace roeopt;

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 3;
  const case_config c = load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/power-case-b.yaml");
  double best_s = 1e300;
  isp_trade_result r;
  for (int k = 0; k < repeats; ++k) {
    const auto started = std::chrono::steady_clock::now();
    r = isp_trade(c.problem, c.solver);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    best_s = std::min(best_s, s);
    std::printf("isp-trade case B: %d solves in %.3f s (optimum Isp %.2f s, payload %.9f kg)\n", r.solves, s,
                r.optimum.isp_s, r.optimum.payload_kg);
  }
  std::printf("isp-trade case B: best of %d: %.3f s, %.1f ms per solve\n", repeats, best_s, 1e3 * best_s / r.solves);

  // The Gramian and J* as a solve computes them (minimum_energy_transfer of the problem:
  // planner model, required change, quadrature, error bound).
  for (const char* name : {"power-case-b.yaml", "case-c-3d-12.7.yaml"}) {
    const case_config g = load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/" + name);
    const int calls = 20000;
    double sink = 0;
    const auto started = std::chrono::steady_clock::now();
    for (int k = 0; k < calls; ++k) sink += minimum_energy_transfer(g.problem).energy_m2_s3;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const minimum_energy e = minimum_energy_transfer(g.problem);
    std::printf("Gramian + J* (%s, %d panels): %.2f us per solve (J* %.6g m^2/s^3, error bound %.2g; sum %.3g)\n", name,
                e.panels, 1e6 * s / calls, e.energy_m2_s3, e.error_bound_m2_s3, sink);
  }
  return 0;
}
