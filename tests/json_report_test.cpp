// The --json object and the human report.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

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

TEST_CASE("guess file: read as configs are, bad entries named by key and line", "[unit]") {
  const auto dir = std::filesystem::temp_directory_path() / ("roeopt-guess-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file_of = [&](const std::string& name, const std::string& text) {
    const auto path = (dir / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  };
  const std::string costates = "\"lambda0\":[1,2,3,4,5,6],\"lambda_m0\":1.5";
  // A `solve --json` object: other keys are not read; a minimiser with nulls (not
  // finite when written) is none, a complete one is kept.
  auto guess = read_guess_json(
      file_of("ok.json", "{\"status\":\"converged\"," + costates + ",\"reach_direction\":[1,null,0,0,0,0]}\n"));
  CHECK(guess.lambda0[5] == 6);
  CHECK(guess.lambda_m0 == 1.5);
  CHECK(guess.reach_minimiser.isZero());
  guess = read_guess_json(file_of("reach.json", "{" + costates + ",\"reach_direction\":[1,2,3,4,5,6]}\n"));
  CHECK(guess.reach_minimiser[2] == 3);
  // Each refusal: a config_error naming the file, the line and the key.
  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {"[1, 2]\n", "expected the JSON object"},
           {"{\"lambda_m0\": 1}\n", "key 'lambda0': missing"},
           {"{\"lambda0\": [1, 2, 3]}\n", "key 'lambda0': must be a list of 4 or 6 numbers"},
           {"{\"lambda0\": [1, 2, 3, \"4\"], \"lambda_m0\": 1}\n", "key 'lambda0[3]': must be a number"},
           {"{\"lambda0\": [1, 2, 3, 4]}\n", "key 'lambda_m0': missing"},
           {"{\"lambda0\": [1, 2, 3, 4],\n \"lambda_m0\": .inf}\n", ":2: key 'lambda_m0': must be finite"},
           {"{" + costates + ", \"reach_direction\": {\"a\": 1}}\n", "key 'reach_direction': must be a list of 6"},
           {"{" + costates + ", \"reach_direction\": [1, 2, x, 4, 5, 6]}\n",
            "key 'reach_direction[2]': must be a number"},
           {"{\"lambda0\": [1, 2\n", "YAML syntax error"},
           {std::string(200, '[') + "1" + std::string(200, ']') + "\n", "nested deeper than"}}) {
    INFO(text.substr(0, 60));
    const auto path = file_of("bad.json", text);
    REQUIRE_THROWS_AS(read_guess_json(path), config_error);
    REQUIRE_THROWS_WITH(read_guess_json(path), Catch::Contains(path) && Catch::Contains(expected));
  }
  REQUIRE_THROWS_WITH(read_guess_json((dir / "missing.json").string()), Catch::Contains("cannot read"));
  std::filesystem::remove_all(dir);
}
