// The --json object and the human report.
#include <catch2/catch.hpp>

#include "io/case_config.hpp"
#include "io/json_report.hpp"

using namespace roeopt;

namespace {

case_config planar_config() {
  return config_document::parse(
             "chief: {semi_major_axis_km: 7121}\n"
             "deputy: {mass_kg: 350, isp_s: 762.6568, thrust_N: 0.035}\n"
             "maneuver: {revolutions: 2, roe_initial_m: [50, -10000, 230, -50], roe_final_m: [0, -5000, 150, 0]}\n",
             "t.yaml")
      .resolve();
}

}  // namespace

TEST_CASE("json: NaN becomes null, lambda0 has 6 entries, strings are escaped", "[unit]") {
  solve_result r;  // every figure NaN
  r.status = solve_status::infeasible;
  r.message = "thrust \"too low\"\n";
  r.lambda0 << 1, 2, 3, 4, 99, 99;  // out-of-plane entries of a planar case are reported as 0
  r.min_thrust_N = 0.0174620301462537;
  const std::string json = to_json(planar_config(), r);
  CHECK_THAT(json, Catch::StartsWith("{\"status\":\"infeasible\""));
  CHECK_THAT(json, Catch::Contains("\"message\":\"thrust \\\"too low\\\"\\n\""));
  CHECK_THAT(json, Catch::Contains("\"delta_v_mps\":null"));
  CHECK_THAT(json, Catch::Contains("\"lambda0\":[1,2,3,4,0,0]"));
  CHECK_THAT(json, Catch::Contains("\"min_thrust_N\":0.0174620301462537"));
  CHECK_THAT(json, Catch::Contains("\"switch_times_s\":[]"));
  CHECK_THAT(json, Catch::Contains("\"checks\":{"));
  CHECK_THAT(json, Catch::EndsWith("}"));
  CHECK(json.find("nan") == std::string::npos);
}

TEST_CASE("human report names status, cost and checks", "[unit]") {
  solve_result r;
  r.status = solve_status::converged;
  r.delta_v_mps = 0.4663;
  r.switch_times_s = {1, 2};
  r.lambda0.setZero();
  const std::string text = to_human_report(planar_config(), r);
  CHECK_THAT(text, Catch::Contains("converged") && Catch::Contains("delta-v") && Catch::Contains("0.4663") &&
                       Catch::Contains("checks") && Catch::Contains("switch times"));
}
