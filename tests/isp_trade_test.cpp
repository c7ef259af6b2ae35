// The optimal specific impulse (thesis sec. 3.3.1): eq. 91 against an independent root
// find and the tabulated values of next-wave.md sec. 1, and `isp-trade` on case B.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "core/constants.hpp"
#include "io/case_config.hpp"
#include "run_roeopt.hpp"
#include "solve/isp_trade.hpp"

using namespace roeopt;

namespace {

// d(m_u/m0)/dx for eq. 91 at x = c/dV, written out by hand (not from the library):
// f = e^(-1/x) - K x^2 (1 - e^(-1/x)),
// f' = e^(-1/x) / x^2 - 2 K x (1 - e^(-1/x)) + K e^(-1/x).
double eq91_slope(double x, double k) {
  const double e = std::exp(-1 / x);
  return e / (x * x) - 2 * k * x * (1 - e) + k * e;
}

// The root of the slope between lo (slope > 0) and hi (slope < 0), by plain bisection.
double bisect_slope(double k, double lo, double hi) {
  REQUIRE(eq91_slope(lo, k) > 0);
  REQUIRE(eq91_slope(hi, k) < 0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (eq91_slope(mid, k) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Case B (configs/case-b-planar-12.7.yaml's transfer) with a 300 W, 60 % thruster and a
// 0.01 kg/W generator (100 W/kg, a solar array's order).
const std::string case_b_power = std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-12.7.yaml";
const std::vector<std::string> power_block = {"deputy.power_W=300", "deputy.efficiency=0.6",
                                              "deputy.specific_mass_kg_per_W=0.01"};

}  // namespace

TEST_CASE("eq. 91: the optimum against an independent root find and the tabulated values", "[unit][power]") {
  // K = 0.01: the slope's root by bisection (the slope is positive at x = 1, negative at 100).
  const double root = bisect_slope(0.01, 1.0, 100.0);
  // Golden section to 1e-14 in log x, against bisection to rounding: the fraction is flat
  // at its peak, so its maximiser is known to ~sqrt(eps) of the fraction's rounding.
  CHECK(eq91_optimal_c_over_dv(0.01) == Approx(root).epsilon(1e-7));
  CHECK(eq91_payload_fraction(eq91_optimal_c_over_dv(0.01), 0.01) >= eq91_payload_fraction(root, 0.01) - 1e-15);
  // next-wave.md sec. 1 [check]: with x = c / v_ch, y = dV / v_ch (so K = y^2 and
  // c/dV = x / y), the optimum satisfies e^(y/x) = 1 + y (1 + x^2) / (2 x^3), tabulated
  // y -> x*, m_u/m0 to 4 digits.
  struct row {
    double y, x, payload;
  };
  for (const row& r : {row{0.05, 0.9749, 0.9025}, row{0.1, 0.9495, 0.8099}, row{0.2, 0.8979, 0.6393},
                       row{0.5, 0.7312, 0.2399}, row{0.7, 0.5974, 0.0635}}) {
    const double k = r.y * r.y;
    const double x = eq91_optimal_c_over_dv(k) * r.y;
    INFO("y = " << r.y << ": x* " << x << ", m_u/m0 " << eq91_payload_fraction(x / r.y, k));
    CHECK(x == Approx(r.x).margin(5e-5));  // the table's last digit
    CHECK(eq91_payload_fraction(x / r.y, k) == Approx(r.payload).margin(5e-5));
    // The [check] condition is the slope's root in these variables (e^(1/X) = 1 + (1/X^2 +
    // K) / (2 K X) with X = x/y, K = y^2): at the bisected root to rounding, and at the
    // library's golden-section maximiser to its location accuracy (~1e-8: the peak is flat).
    const double bisected = bisect_slope(k, 0.5 / r.y, 100 / r.y) * r.y;
    CHECK(std::exp(r.y / bisected) ==
          Approx(1 + r.y * (1 + bisected * bisected) / (2 * std::pow(bisected, 3))).epsilon(1e-13));
    CHECK(x == Approx(bisected).epsilon(1e-7));
  }
  // The payload vanishes at y = 0.8047.
  CHECK(std::sqrt(eq91_vanishing_k()) == Approx(0.8047).margin(5e-5));
  CHECK(std::isnan(eq91_optimal_c_over_dv(0)));
}

TEST_CASE("isp-trade on case B: the optimum beats the grid and its +-1 % neighbours", "[numeric][power]") {
  const case_config c = load_case_config(case_b_power, power_block);
  REQUIRE(c.problem.power);
  const isp_trade_result r = isp_trade(c.problem, c.solver);
  REQUIRE(r.ok);
  INFO("optimum Isp " << r.optimum.isp_s << " s, payload " << r.optimum.payload_kg << " kg, edge "
                      << r.feasibility_edge_isp_s << " s, " << r.solves << " solves");
  CHECK(r.generator_mass_kg == Approx(3.0).epsilon(1e-15));
  CHECK(r.optimum.status == solve_status::converged);
  int grid = 0;
  for (const isp_trade_point& point : r.curve) {
    if (point.from_search) continue;
    ++grid;
    if (point.status == solve_status::converged) CHECK(point.payload_kg <= r.optimum.payload_kg);
    // Above the edge's bracket no Isp is reachable, below it every one is.
    if (point.isp_s > r.feasibility_edge_bracket_isp_s[1]) CHECK(point.status == solve_status::infeasible);
    if (point.isp_s < r.feasibility_edge_bracket_isp_s[0]) CHECK(point.status != solve_status::infeasible);
  }
  CHECK(grid == 30);
  CHECK(r.optimum.isp_s <= r.feasibility_edge_bracket_isp_s[1]);
  // Solves at +-1 % of the optimum's Isp: less payload (or, above the edge, no transfer).
  for (double factor : {0.99, 1.01}) {
    transfer_problem p = c.problem;
    p.exhaust_velocity_mps = factor * r.optimum.isp_s * constants::g0;
    p.thrust_N = p.power->thrust_N(p.exhaust_velocity_mps);
    const solve_result s = solve(p, c.solver);
    INFO("Isp " << factor << " x optimum: " << to_string(s.status) << ", payload " << s.payload_kg);
    if (s.status == solve_status::converged)
      CHECK(s.payload_kg < r.optimum.payload_kg);
    else
      CHECK((factor > 1 && s.status == solve_status::infeasible));
  }
  // Eq. 91 at the exact optimum's c, dV and dt is the exact payload: at a fixed power
  // alpha P = alpha m_p c^2 / (2 eta dt) since m_p = T dt / c on bang-bang burns, and
  // m_p = m0 (1 - e^(-dV/c)) by dV's definition. 1e-9: the mass's integration tolerance.
  const isp_trade_closed_form& cf = r.closed_form;
  const double exact_c_over_dv = r.optimum.isp_s * constants::g0 / cf.delta_v_mps;
  CHECK(c.problem.mass_kg * eq91_payload_fraction(exact_c_over_dv, cf.k) == Approx(r.optimum.payload_kg).epsilon(1e-9));
  // The closed form's own optimum is at least as good on its own curve.
  CHECK(cf.payload_kg >= r.optimum.payload_kg * (1 - 1e-12));
  CHECK(cf.min_duration_s > 0);
  CHECK(cf.min_duration_s == Approx(0.01 * cf.delta_v_mps * cf.delta_v_mps / (2 * 0.6 * eq91_vanishing_k())));
}

TEST_CASE("isp-trade CLI: --json names, bad ranges and a case without power", "[cli][power]") {
  const std::string sets = " --set deputy.efficiency=0.6 --set deputy.specific_mass_kg_per_W=0.01";
  const auto r = test::run_roeopt("isp-trade '" + case_b_power + "' --power 300 --json" + sets, "isp-trade-test");
  CHECK(r.exit_code == 0);
  for (const char* key : {"\"optimum\": {\"isp_s\":", "\"thrust_N\":", "\"propellant_kg\":", "\"generator_mass_kg\":",
                          "\"payload_kg\":", "\"feasibility_edge_isp_s\":", "\"curve\": [{\"isp_s\":",
                          "\"status\": \"converged\"", "\"closed_form\": {\"c_over_dv\":"})
    CHECK_THAT(r.out, Catch::Contains(key));
  const auto bad = test::run_roeopt("isp-trade '" + case_b_power + "' --power 300 --isp 900" + sets, "isp-trade-test");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Catch::Contains("--isp must be LO:HI"));
  const auto inverted =
      test::run_roeopt("isp-trade '" + case_b_power + "' --power 300 --isp 900:300" + sets, "isp-trade-test");
  CHECK(inverted.exit_code == 2);
  const auto no_power = test::run_roeopt("isp-trade '" + case_b_power + "'", "isp-trade-test");
  CHECK(no_power.exit_code == 65);
  CHECK_THAT(no_power.err, Catch::Contains("deputy.power_W"));
  const auto no_efficiency = test::run_roeopt("isp-trade '" + case_b_power + "' --power 300", "isp-trade-test");
  CHECK(no_efficiency.exit_code == 65);
  CHECK_THAT(no_efficiency.err, Catch::Contains("deputy.efficiency") && Catch::Contains("missing required key"));
}

TEST_CASE("optimal_isp sweeps: each point at its payload-best Isp; bad input refused", "[numeric][power]") {
  const case_config c = load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/power-case-b.yaml");
  const isp_trade_result trade = isp_trade(c.problem, c.solver);
  REQUIRE(trade.ok);
  const solve_result r = solve_at_optimal_isp(c.problem, c.solver, c.truth);
  REQUIRE(r.status == solve_status::converged);
  CHECK(r.exhaust_velocity_mps == Approx(trade.optimum.isp_s * constants::g0).epsilon(1e-15));
  // The same converged transfer, re-solved from the trade's own solution: the payload to
  // the solves' tolerance (1e-12 of 347 kg is 3.5e-8 of the 10 g of propellant).
  CHECK(r.payload_kg == Approx(trade.optimum.payload_kg).epsilon(1e-12));

  const auto dir = test::scratch_dir("isp-trade-test");
  const std::string base = std::string(ROEOPT_SOURCE_DIR) + "/configs/";
  std::ofstream(dir / "opt.yaml") << "base: " << base << "power-case-b.yaml\noptimal_isp: true\naxes:\n"
                                  << "  - name: deputy.power_W\n    values: [150, 300]\n";
  const auto run = test::run_roeopt("sweep '" + (dir / "opt.yaml").string() + "' --out '" + (dir / "opt.h5").string() +
                                        "' --progress none --threads 1",
                                    "isp-trade-test");
  CHECK(run.exit_code == 0);
  CHECK_THAT(run.out, Catch::Contains("converged 2"));
  // A base without a power supply, and a value that is not a flag: exit 65 at the key.
  std::ofstream(dir / "nopower.yaml") << "base: " << base << "case-b-planar-12.7.yaml\noptimal_isp: true\naxes:\n"
                                      << "  - name: deputy.mass_kg\n    values: [300, 350]\n";
  const auto refused = test::run_roeopt(
      "sweep '" + (dir / "nopower.yaml").string() + "' --out '" + (dir / "nopower.h5").string() + "' --progress none",
      "isp-trade-test");
  CHECK(refused.exit_code == 65);
  CHECK_THAT(refused.err, Catch::Contains("nopower.yaml:2: key 'optimal_isp'") &&
                              Catch::Contains("an optimal Isp needs a power supply"));
  std::ofstream(dir / "word.yaml") << "base: " << base << "power-case-b.yaml\noptimal_isp: maybe\naxes:\n"
                                   << "  - name: deputy.power_W\n    values: [150, 300]\n";
  const auto word = test::run_roeopt(
      "sweep '" + (dir / "word.yaml").string() + "' --out '" + (dir / "word.h5").string() + "' --progress none",
      "isp-trade-test");
  CHECK(word.exit_code == 65);
  CHECK_THAT(word.err, Catch::Contains("optimal_isp") && Catch::Contains("must be true or false"));
}
