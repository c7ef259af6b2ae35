// Config decoding and every rejection of the config contract.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <tuple>
#include <vector>

#include "core/constants.hpp"
#include "io/case_config.hpp"
#include "io/sweep_config.hpp"
#include "config_rejection.hpp"
#include "run_roeopt.hpp"

using namespace roeopt;

namespace {

const std::string base_yaml =
    "chief:\n"                                   // 1
    "  semi_major_axis_km: 7121\n"               // 2
    "  eccentricity: 0.001\n"                    // 3
    "  inclination_deg: 80\n"                    // 4
    "deputy:\n"                                  // 5
    "  mass_kg: 350\n"                           // 6
    "  isp_s: 762.6568\n"                        // 7
    "  thrust_N: 0.035\n"                        // 8
    "maneuver:\n"                                // 9
    "  revolutions: 2\n"                         // 10
    "  roe_initial_m: [50, -10000, 230, -50]\n"  // 11
    "  roe_final_m: [0, -5000, 150, 0]\n";       // 12

// The base config with the first occurrence of `from` replaced.
std::string edited(const std::string& from, const std::string& to) { return test::replaced_once(base_yaml, from, to); }

case_config parse(const std::string& text) { return test::parsed_config(text, "test.yaml"); }

void require_rejected(const std::string& text, int line, const std::string& key, const std::string& rule_part) {
  test::require_config_rejected(text, "test.yaml", line, key, rule_part);
}

}  // namespace

TEST_CASE("the base config decodes into the problem", "[unit]") {
  const case_config c = parse(base_yaml);
  CHECK(c.problem.chief.semi_major_axis_m == 7121e3);
  CHECK(c.problem.chief.mean_motion_rad_s == Approx(std::sqrt(constants::mu_earth / std::pow(7121e3, 3))));
  CHECK(c.problem.chief.theta0_rad == 0);
  CHECK(c.problem.mass_kg == 350);
  CHECK(c.problem.thrust_N == 0.035);
  CHECK(c.problem.exhaust_velocity_mps == Approx(762.6568 * 9.80665));
  CHECK(c.problem.duration_s == Approx(2 * constants::two_pi / c.problem.chief.mean_motion_rad_s));
  CHECK(c.problem.dimension == 4);
  CHECK(c.problem.roe_initial_m[1] == -10000);
  CHECK(c.problem.roe_initial_m[4] == 0);
  CHECK(c.problem.roe_final_m[2] == 150);
  CHECK(c.chief.eccentricity == 0.001);
  CHECK(c.chief.inclination_deg == 80);
  CHECK(c.output.trajectory_samples == output_options{}.trajectory_samples);
  CHECK_FALSE(c.guess);
  CHECK(c.source_name == "test.yaml");
}

TEST_CASE("alternatives: altitude, thrust acceleration, duration, theta0", "[unit]") {
  std::string text = edited("semi_major_axis_km: 7121", "altitude_km: 750");
  text += "  \n";
  auto c = parse(text);
  CHECK(c.problem.chief.semi_major_axis_m == Approx(6378137.0 + 750e3));
  CHECK(c.chief.semi_major_axis_km == Approx(7128.137));

  c = parse(edited("thrust_N: 0.035", "thrust_accel_mps2: 2.0e-4"));
  CHECK(c.problem.thrust_N == Approx(0.070));

  c = parse(edited("revolutions: 2", "duration_s: 5000"));
  CHECK(c.problem.duration_s == 5000);

  c = parse(
      edited("  inclination_deg: 80\n", "  inclination_deg: 80\n  arg_perigee_deg: 30\n  mean_anomaly_deg: 15\n"));
  CHECK(c.problem.chief.theta0_rad == Approx(45 * constants::deg));
}

TEST_CASE("3D vectors, solver, output and guess sections", "[unit]") {
  std::string text = edited("[50, -10000, 230, -50]", "[50, -10000, 230, -50, 0, 0]");
  text = text.substr(0, text.find("  roe_final_m")) + "  roe_final_m: [0, -5000, 150, 0, 89.986, 1.571]\n";
  text +=
      "solver:\n  step_fraction_k1: 0.5\n  max_iterations: 12\n  jacobian: finite_difference\n"
      "output:\n  trajectory_samples: 11\n"
      "guess:\n  lambda0: [1, 2, 3, 4, 5, 6]\n  lambda_m0: 0.999\n";
  const auto c = parse(text);
  CHECK(c.problem.dimension == 6);
  CHECK(c.problem.roe_final_m[5] == 1.571);
  CHECK(c.solver.step_fraction_k1 == 0.5);
  CHECK(c.solver.max_iterations == 12);
  CHECK(c.solver.jacobian == jacobian_method::finite_difference);
  CHECK(c.solver.error_growth_k2 == solver_options{}.error_growth_k2);
  CHECK(c.output.trajectory_samples == 11);
  REQUIRE(c.guess);
  CHECK(c.guess->lambda0[5] == 6);
  CHECK(c.guess->lambda_m0 == 0.999);
}

TEST_CASE("a planar guess takes 4 entries", "[unit]") {
  const auto c = parse(base_yaml + "guess: {lambda0: [1, 2, 3, 4], lambda_m0: 1.0}\n");
  REQUIRE(c.guess);
  CHECK(c.guess->lambda0[3] == 4);
  CHECK(c.guess->lambda0[4] == 0);
}

TEST_CASE("every shipped config decodes", "[unit]") {
  int count = 0;
  for (const auto& file : std::filesystem::directory_iterator(std::string(ROEOPT_SOURCE_DIR) + "/configs")) {
    if (file.path().extension() != ".yaml") continue;
    INFO(file.path());
    const case_config c = load_case_config(file.path().string());
    CHECK_NOTHROW(c.problem.validate());
    CHECK(c.problem.mass_kg == 350);
    // The thesis's Isp, but for the power case (thesis sec. 3.3.1 trades the Isp).
    if (!c.problem.power) CHECK(c.problem.exhaust_velocity_mps == Approx(762.6568 * constants::g0));
    ++count;
  }
  CHECK(count >= 10);
  // The thrust-label fix (thesis-cases.md): label "12.7" is 1e-4 m/s^2, 35 mN.
  CHECK(load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-12.7.yaml").problem.thrust_N ==
        Approx(0.035));
  CHECK(load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/case-c-3d-50.9.yaml").problem.thrust_N ==
        Approx(0.140));
  CHECK(load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/case-c-3d-literal-12.7mN.yaml").problem.thrust_N ==
        0.0127);
  const auto a = load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/case-a-rephasing-750km.yaml");
  CHECK(a.problem.chief.semi_major_axis_m == Approx(7128137.0));
  CHECK(a.problem.roe_final_m[1] - a.problem.roe_initial_m[1] == 1000);
}

TEST_CASE("YAML syntax errors give the line", "[unit]") {
  require_rejected(edited("[50, -10000, 230, -50]", "[50, -10000, 230, -50"), 12, "", "YAML syntax error");
}

TEST_CASE("empty and non-map configs", "[unit]") {
  require_rejected("", 1, "", "empty");
  require_rejected("- 1\n- 2\n", 1, "", "must be a map");
}

TEST_CASE("missing required keys and sections", "[unit]") {
  require_rejected(edited("  isp_s: 762.6568\n", ""), 5, "deputy.isp_s", "missing required key");
  require_rejected(edited("  mass_kg: 350\n", ""), 5, "deputy.mass_kg", "missing required key");
  require_rejected(edited("  roe_final_m: [0, -5000, 150, 0]\n", ""), 9, "maneuver.roe_final_m",
                   "missing required key");
  const std::string no_maneuver = base_yaml.substr(0, base_yaml.find("maneuver:"));
  require_rejected(no_maneuver, 1, "maneuver", "missing required section");
}

TEST_CASE("keys given twice", "[unit]") {
  require_rejected(edited("  isp_s: 762.6568\n", "  isp_s: 762.6568\n  mass_kg: 351\n"), 8, "deputy.mass_kg",
                   "given twice (first at line 6)");
  require_rejected(base_yaml + "chief:\n  eccentricity: 0\n", 13, "chief", "given twice");
}

TEST_CASE("unknown keys suggest the closest name", "[unit]") {
  require_rejected(edited("thrust_N:", "thrust_n:"), 8, "deputy.thrust_n", "did you mean 'thrust_N'?");
  require_rejected(edited("eccentricity:", "eccentricty:"), 3, "chief.eccentricty", "did you mean 'eccentricity'?");
  require_rejected(base_yaml + "solver:\n  step_fraction_k:1\n", 14, "solver", "must be a map");
  require_rejected(base_yaml + "solver:\n  step_fraction_k: 1\n", 14, "solver.step_fraction_k",
                   "did you mean 'step_fraction_k1'?");
  require_rejected(base_yaml + "outptu: {}\n", 13, "outptu", "did you mean 'output'?");
  // A key in the wrong section points at the right one.
  require_rejected(edited("  inclination_deg: 80\n", "  inclination_deg: 80\n  mass_kg: 350\n"), 5, "chief.mass_kg",
                   "did you mean 'deputy.mass_kg'?");
  require_rejected(base_yaml + "output: {zzzzzzzzzzzz: 1}\n", 13, "output.zzzzzzzzzzzz",
                   "valid keys: trajectory_samples");
}

TEST_CASE("wrong types", "[unit]") {
  require_rejected(edited("mass_kg: 350", "mass_kg: heavy"), 6, "deputy.mass_kg", "must be a number (got heavy)");
  require_rejected(edited("mass_kg: 350", "mass_kg: '350'"), 6, "deputy.mass_kg", "must be a number (got the string");
  require_rejected(edited("mass_kg: 350", "mass_kg: [350]"), 6, "deputy.mass_kg", "must be a number (got a list)");
  require_rejected(edited("mass_kg: 350", "mass_kg:"), 6, "deputy.mass_kg", "must be a number (got nothing)");
  require_rejected(edited("[50, -10000, 230, -50]", "{a: 1}"), 11, "maneuver.roe_initial_m",
                   "must be a list of numbers (got a map)");
  require_rejected(edited("[50, -10000, 230, -50]", "[50, x, 230, -50]"), 11, "maneuver.roe_initial_m[1]",
                   "must be a number (got x)");
  require_rejected(base_yaml + "solver:\n  max_iterations: 2.5\n", 14, "solver.max_iterations",
                   "must be an integer (got 2.5)");
  require_rejected(base_yaml + "output:\n  trajectory_samples: many\n", 14, "output.trajectory_samples",
                   "must be an integer");
  require_rejected(base_yaml + "solver:\n  jacobian: newton\n", 14, "solver.jacobian",
                   "must be variational or finite_difference");
  require_rejected(
      base_yaml.substr(0, base_yaml.find("deputy:")) + "deputy: 5\n" + base_yaml.substr(base_yaml.find("maneuver:")), 5,
      "deputy", "must be a map of keys (got 5)");
}

TEST_CASE("NaN and Inf are rejected", "[unit]") {
  require_rejected(edited("thrust_N: 0.035", "thrust_N: .nan"), 8, "deputy.thrust_N", "must be finite (got .nan)");
  require_rejected(edited("isp_s: 762.6568", "isp_s: .inf"), 7, "deputy.isp_s", "must be finite");
  require_rejected(edited("[0, -5000, 150, 0]", "[0, -.inf, 150, 0]"), 12, "maneuver.roe_final_m[1]", "must be finite");
}

TEST_CASE("non-positive physical values", "[unit]") {
  require_rejected(edited("mass_kg: 350", "mass_kg: 0"), 6, "deputy.mass_kg", "must be positive (got 0)");
  require_rejected(edited("isp_s: 762.6568", "isp_s: -1"), 7, "deputy.isp_s", "must be positive (got -1)");
  require_rejected(edited("thrust_N: 0.035", "thrust_N: -0.01"), 8, "deputy.thrust_N", "must be positive (got -0.01)");
  require_rejected(edited("thrust_N: 0.035", "thrust_accel_mps2: 0"), 8, "deputy.thrust_accel_mps2",
                   "must be positive");
  require_rejected(edited("revolutions: 2", "revolutions: 0"), 10, "maneuver.revolutions", "must be positive");
  require_rejected(edited("revolutions: 2", "duration_s: -5"), 10, "maneuver.duration_s", "must be positive");
  require_rejected(edited("semi_major_axis_km: 7121", "semi_major_axis_km: -7121"), 2, "chief.semi_major_axis_km",
                   "must be positive");
}

TEST_CASE("exclusive pairs: both or neither", "[unit]") {
  require_rejected(edited("  eccentricity", "  altitude_km: 700\n  eccentricity"), 3, "chief.altitude_km",
                   "exactly one of chief.semi_major_axis_km and chief.altitude_km (both given)");
  require_rejected(edited("  semi_major_axis_km: 7121\n", ""), 1, "chief.semi_major_axis_km",
                   "missing: give exactly one of chief.semi_major_axis_km and chief.altitude_km");
  require_rejected(edited("  thrust_N: 0.035\n", "  thrust_N: 0.035\n  thrust_accel_mps2: 1e-4\n"), 9,
                   "deputy.thrust_accel_mps2", "both given");
  require_rejected(edited("  thrust_N: 0.035\n", ""), 5, "deputy.thrust_N", "missing: give exactly one");
  require_rejected(edited("  revolutions: 2\n", "  revolutions: 2\n  duration_s: 100\n"), 11, "maneuver.duration_s",
                   "both given");
  require_rejected(edited("  revolutions: 2\n", ""), 9, "maneuver.revolutions", "missing: give exactly one");
}

TEST_CASE("ROE vector lengths", "[unit]") {
  require_rejected(edited("[50, -10000, 230, -50]", "[50, -10000, 230, -50, 0]"), 11, "maneuver.roe_initial_m",
                   "must have 4 (planar) or 6 (3D) entries (got 5)");
  require_rejected(edited("[0, -5000, 150, 0]", "[0, -5000, 150]"), 12, "maneuver.roe_final_m", "(got 3)");
  require_rejected(edited("[0, -5000, 150, 0]", "[0, -5000, 150, 0, 90, 1]"), 12, "maneuver.roe_final_m",
                   "as many entries as maneuver.roe_initial_m");
  require_rejected(base_yaml + "guess: {lambda0: [1, 2, 3]}\n", 13, "guess.lambda0", "4 or 6 entries");
}

TEST_CASE("orbits below the Earth's surface and bad angles", "[unit]") {
  require_rejected(edited("semi_major_axis_km: 7121", "semi_major_axis_km: 6000"), 2, "chief.semi_major_axis_km",
                   "below the Earth's surface");
  require_rejected(edited("semi_major_axis_km: 7121", "altitude_km: -10"), 2, "chief.altitude_km",
                   "below the Earth's surface");
  require_rejected(edited("eccentricity: 0.001", "eccentricity: 0.2"), 3, "chief.eccentricity",
                   "perigee radius a(1-e)");
  require_rejected(edited("eccentricity: 0.001", "eccentricity: 1.0"), 3, "chief.eccentricity", "must be in [0, 1)");
  require_rejected(edited("eccentricity: 0.001", "eccentricity: -0.1"), 3, "chief.eccentricity", "must be in [0, 1)");
  require_rejected(edited("inclination_deg: 80", "inclination_deg: 181"), 4, "chief.inclination_deg",
                   "must be in [0, 180]");
}

TEST_CASE("solver options are validated by solver_options::validate", "[unit]") {
  require_rejected(base_yaml + "solver:\n  step_fraction_k1: 1.5\n", 14, "solver.step_fraction_k1", "(0, 1]");
  require_rejected(base_yaml + "solver:\n  max_bisections: -1\n", 14, "solver.max_bisections", "must be");
  require_rejected(base_yaml + "output:\n  trajectory_samples: 1\n", 14, "output.trajectory_samples",
                   "must be between 2");
}

TEST_CASE("overrides by key path, list elements included", "[unit]") {
  auto doc = config_document::parse(base_yaml, "test.yaml");
  doc.apply_override("deputy.thrust_N=0.07");
  doc.apply_override("maneuver.roe_final_m[1]=-4000");
  doc.set("solver.max_iterations", "7");
  doc.apply_override("output.trajectory_samples = 3");
  doc.apply_override("guess.lambda0=[1, 2, 3, 4]");
  auto c = doc.resolve();
  CHECK(c.problem.thrust_N == 0.07);
  CHECK(c.problem.roe_final_m[1] == -4000);
  CHECK(c.problem.roe_final_m[0] == 0);
  CHECK(c.solver.max_iterations == 7);
  CHECK(c.output.trajectory_samples == 3);
  REQUIRE(c.guess);
  CHECK(c.guess->lambda0[2] == 3);

  // Setting one key of an exclusive pair replaces the other.
  doc.apply_override("deputy.thrust_accel_mps2=2e-4");
  doc.apply_override("chief.altitude_km=700");
  doc.apply_override("maneuver.duration_s=4000");
  c = doc.resolve();
  CHECK(c.problem.thrust_N == Approx(0.07));
  CHECK(c.problem.chief.semi_major_axis_m == Approx(6378137.0 + 700e3));
  CHECK(c.problem.duration_s == 4000);

  // A whole vector can change length.
  doc.apply_override("maneuver.roe_initial_m=[50, -10000, 230, -50, 0, 0]");
  doc.apply_override("maneuver.roe_final_m=[0, -5000, 150, 0, 90, 1.5]");
  doc.apply_override("guess.lambda0=[1, 2, 3, 4, 5, 6]");
  CHECK(doc.resolve().problem.dimension == 6);
}

TEST_CASE("overrides leave copies of the document untouched", "[unit]") {
  const auto original = config_document::parse(base_yaml, "test.yaml");
  auto copy = original;
  copy.apply_override("deputy.mass_kg=400");
  CHECK(copy.resolve().problem.mass_kg == 400);
  CHECK(original.resolve().problem.mass_kg == 350);
}

TEST_CASE("a second override edits its own clone in place, never a copy's", "[unit]") {
  // The first set() clones the shared tree; a later one edits that private clone in
  // place unless a copy shares it by then, which keeps the values it had.
  const auto original = config_document::parse(base_yaml, "test.yaml");
  auto doc = original;
  doc.apply_override("deputy.mass_kg=400");
  doc.apply_override("deputy.isp_s=1000");  // in place: no other document holds the clone
  const auto between = doc;
  doc.apply_override("deputy.mass_kg=500");  // shared with `between` now: cloned again
  CHECK(original.resolve().problem.mass_kg == 350);
  CHECK(between.resolve().problem.mass_kg == 400);
  CHECK(doc.resolve().problem.mass_kg == 500);
  CHECK(doc.resolve().problem.exhaust_velocity_mps == Approx(1000 * constants::g0));
  CHECK(between.resolve().problem.exhaust_velocity_mps == Approx(1000 * constants::g0));
  // A rejected override on a private tree leaves its values as they were.
  CHECK_THROWS_AS(doc.apply_override("maneuver.roe_final_m[9]=1"), config_error);
  CHECK(doc.resolve().problem.mass_kg == 500);
}

TEST_CASE("resolve without the config's text decodes the same config", "[unit]") {
  auto doc = config_document::parse(base_yaml, "test.yaml");
  doc.apply_override("deputy.thrust_N=0.07");
  const case_config written = doc.resolve(), skipped = doc.resolve(config_text::skipped);
  CHECK_FALSE(written.resolved_yaml.empty());
  CHECK(skipped.resolved_yaml.empty());
  CHECK(skipped.problem.thrust_N == written.problem.thrust_N);
  CHECK(skipped.problem.mass_kg == written.problem.mass_kg);
  CHECK(skipped.problem.duration_s == written.problem.duration_s);
  CHECK(skipped.problem.roe_final_m == written.problem.roe_final_m);
}

TEST_CASE("bad overrides", "[unit]") {
  auto doc = config_document::parse(base_yaml, "test.yaml");
  auto rejected = [&](const std::string& assignment, const std::string& key, const std::string& rule_part) {
    try {
      auto copy = doc;
      copy.apply_override(assignment);
      copy.resolve();
      FAIL("accepted " << assignment);
    } catch (const config_error& error) {
      INFO(error.what());
      CHECK(error.file() == "--set");
      CHECK(error.line() == 0);
      CHECK(error.key() == key);
      CHECK_THAT(error.rule(), Catch::Contains(rule_part));
    }
  };
  rejected("deputy.thrust=0.1", "deputy.thrust", "did you mean 'thrust_N'?");
  rejected("deputi.mass_kg=1", "deputi.mass_kg", "did you mean 'deputy'?");
  rejected("deputy.mass_kg", "deputy.mass_kg", "expected key.path=value");
  rejected("maneuver.roe_final_m[9]=1", "maneuver.roe_final_m[9]", "index out of range (the list has 4 entries)");
  rejected("maneuver.roe_final_m[x]=1", "maneuver.roe_final_m[x]", "malformed index");
  rejected("deputy.mass_kg[0]=1", "deputy.mass_kg[0]", "not a list");
  rejected("deputy.mass_kg=[1, 2", "deputy.mass_kg", "malformed value");
  rejected("deputy.mass_kg=-5", "deputy.mass_kg", "must be positive (got -5)");
  rejected("maneuver.roe_final_m[2]=.nan", "maneuver.roe_final_m[2]", "must be finite");
  rejected("deputy.mass_kg=", "deputy.mass_kg", "empty value");
}

TEST_CASE("resolved_yaml re-parses to an identical config", "[unit]") {
  auto check_round_trip = [](const case_config& c) {
    INFO(c.resolved_yaml);
    const case_config again = config_document::parse(c.resolved_yaml, c.source_name).resolve();
    CHECK(again.resolved_yaml == c.resolved_yaml);
    CHECK(again.problem.chief.semi_major_axis_m == c.problem.chief.semi_major_axis_m);
    CHECK(again.problem.chief.mean_motion_rad_s == c.problem.chief.mean_motion_rad_s);
    CHECK(again.problem.chief.theta0_rad == c.problem.chief.theta0_rad);
    CHECK(again.problem.mass_kg == c.problem.mass_kg);
    CHECK(again.problem.thrust_N == c.problem.thrust_N);
    CHECK(again.problem.exhaust_velocity_mps == c.problem.exhaust_velocity_mps);
    CHECK(again.problem.duration_s == c.problem.duration_s);
    CHECK(again.problem.dimension == c.problem.dimension);
    CHECK(again.problem.roe_initial_m == c.problem.roe_initial_m);
    CHECK(again.problem.roe_final_m == c.problem.roe_final_m);
    CHECK(again.solver.step_fraction_k1 == c.solver.step_fraction_k1);
    CHECK(again.solver.max_step_fraction == c.solver.max_step_fraction);
    CHECK(again.solver.max_iterations == c.solver.max_iterations);
    CHECK(again.solver.jacobian == c.solver.jacobian);
    CHECK(again.output.trajectory_samples == c.output.trajectory_samples);
    CHECK(again.chief.eccentricity == c.chief.eccentricity);
    CHECK(again.guess.has_value() == c.guess.has_value());
    if (c.guess) CHECK(again.guess->lambda0 == c.guess->lambda0);
  };
  for (const auto& file : std::filesystem::directory_iterator(std::string(ROEOPT_SOURCE_DIR) + "/configs"))
    if (file.path().extension() == ".yaml") check_round_trip(load_case_config(file.path().string()));
  auto doc = config_document::parse(base_yaml, "test.yaml");
  doc.apply_override("solver.max_step_fraction=0.1");
  doc.apply_override("solver.jacobian=finite_difference");
  doc.apply_override("guess.lambda0=[0.1, 0.2, 0.30000000000000004, 1e-300]");
  check_round_trip(doc.resolve());
  // Every solver field is written out, with its default.
  const auto c = doc.resolve();
  CHECK_THAT(c.resolved_yaml, Catch::Contains("verification_grid_per_rev: " +
                                              std::to_string(solver_options{}.verification_grid_per_rev)));
  CHECK_THAT(c.resolved_yaml,
             Catch::Contains("trajectory_samples: " + std::to_string(output_options{}.trajectory_samples)));
  CHECK_THAT(c.resolved_yaml, Catch::Contains("0.30000000000000004"));
}

TEST_CASE("a missing file is a config error", "[unit]") {
  CHECK_THROWS_AS(load_case_config("/nonexistent/x.yaml"), config_error);
  CHECK_THROWS_WITH(load_case_config("/nonexistent/x.yaml"),
                    Catch::Equals("/nonexistent/x.yaml: cannot read the file"));
}

// ---------------------------------------------------------------- hostile inputs
//
// Each is refused (config_error, exit 65) by the guards of case_config.hpp before yaml-cpp
// or the decoder sees it: a file over max_yaml_bytes by its size, nesting over
// max_yaml_depth and aliases by a scan of the text. The [cli] test runs the binary with
// its address space capped at 1 GiB and 30 s of CPU.

namespace {

namespace fs = std::filesystem;

fs::path hostile_dir() {
  const auto dir = fs::temp_directory_path() / ("roeopt-hostile-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// Billion laughs: nine levels of ten aliases each, 10^9 strings once expanded.
std::string alias_bomb(const std::string& tail) {
  std::string text = "lol0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int level = 1; level <= 9; ++level) {
    const std::string previous = "*l" + std::to_string(level - 1);
    text += "lol" + std::to_string(level) + ": &l" + std::to_string(level) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", " : "") + previous;
    text += "]\n";
  }
  return text + tail;
}

std::string deep_flow(std::size_t depth) {
  return "maneuver:\n  roe_initial_m: " + std::string(depth, '[') + "0" + std::string(depth, ']') + "\n";
}

std::string deep_block(std::size_t depth) {
  std::string text = "chief:\n  x:\n";
  for (std::size_t k = 0; k < depth; ++k) text += "- ";
  return text + "0\n";
}

std::string long_list(std::size_t count) {
  std::string text = base_yaml + "guess:\n  lambda0: [";
  text.reserve(text.size() + 2 * count + 4);
  for (std::size_t k = 0; k < count; ++k) text += k ? ",0" : "0";
  return text + "]\n";
}

// Rejected within `seconds`, by the rule given, naming the source.
template <class Load>
void require_refused(Load load, const std::string& source, const std::string& rule_part, double seconds = 2.0) {
  const auto start = std::chrono::steady_clock::now();
  try {
    load();
    FAIL("accepted");
  } catch (const config_error& error) {
    INFO(error.what());
    CHECK(error.file() == source);
    CHECK_THAT(error.what(), Catch::StartsWith(source + ":") && Catch::Contains(rule_part));
  }
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds);
}

}  // namespace

TEST_CASE("hostile configs are refused by size, depth and aliases before yaml-cpp", "[unit]") {
  const auto parse_text = [](const std::string& text) { return [text] { (void)parse(text); }; };
  // An alias bomb, refused at its first alias (line 2), with or without a --set (which clones the tree).
  require_refused(parse_text(alias_bomb(base_yaml)), "test.yaml", "aliases (*name) are not allowed");
  require_refused([] { (void)config_document::parse(alias_bomb(base_yaml), "test.yaml"); }, "test.yaml",
                  ":2: YAML aliases");
  require_refused(parse_text(base_yaml + "guess: {lambda0: &g [1, 2, 3, 4], lambda_m0: 1}\nsolver: {x: *g}\n"),
                  "test.yaml", "aliases");
  // A --set value is YAML text too.
  {
    auto doc = config_document::parse(base_yaml, "test.yaml");
    require_refused([&] { doc.apply_override("guess.lambda0=" + std::string(100000, '[')); }, "--set",
                    "nested deeper than 32");
    require_refused([&] { doc.apply_override("guess.lambda0=*a"); }, "--set", "aliases");
  }
  // 10^5 levels of flow and of block nesting; 33 levels is already too many, 32 is fine.
  require_refused(parse_text(deep_flow(100000)), "test.yaml", ":2: nested deeper than 32 levels");
  require_refused(parse_text(deep_block(100000)), "test.yaml", ":3: nested deeper than 32 levels");
  require_refused(parse_text(deep_flow(31)), "test.yaml", "nested deeper than 32 levels");
  require_refused(parse_text(deep_flow(30)), "test.yaml", "missing required section");  // past the guard
  // 100 MB in memory and on disk (refused by its size, before it is read); a 10^7-element list.
  require_refused(parse_text(base_yaml + "# " + std::string(100u << 20, 'x') + "\n"), "test.yaml",
                  "over the limit of 1048576 bytes (1 MiB)");
  const fs::path big = hostile_dir() / "big.yaml";
  {
    std::ofstream(big) << base_yaml << "# padding\n";
    fs::resize_file(big, 100u << 20);
  }
  require_refused([&] { (void)load_case_config(big.string()); }, big.string(),
                  "the file is 104857600 bytes, over the limit of 1048576 bytes (1 MiB)");
  require_refused(parse_text(long_list(10'000'000)), "test.yaml", "over the limit of 1048576 bytes");
  // Comments, quotes, block scalars and '*' inside a scalar are not structure.
  CHECK_NOTHROW(
      check_yaml_text("a: \"[[[[ *x\" # [[[[\nb: '[{*'\nc: |\n  [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\n"
                      "d: 2 * 3\ne: x*y\n",
                      "test.yaml"));
  fs::remove_all(hostile_dir());
}

TEST_CASE("hostile sweep files are refused by size, depth, aliases and axis values", "[unit]") {
  const fs::path dir = hostile_dir();
  std::ofstream(dir / "base.yaml") << base_yaml;
  const std::string sweep_path = (dir / "sweep.yaml").string();
  const auto parse_sweep_text = [&](const std::string& text) {
    return [text, sweep_path] { (void)parse_sweep(text, sweep_path); };
  };
  const std::string head = "base: base.yaml\naxes:\n";
  require_refused(parse_sweep_text(alias_bomb(head + "  - {name: deputy.thrust_N, values: *l9}\n")), sweep_path,
                  "aliases");
  require_refused(parse_sweep_text(head + "  - name: deputy.thrust_N\n    values: " + std::string(100000, '[') + "\n"),
                  sweep_path, ":4: nested deeper than 32");
  // 10^7 values from 40 bytes, and as a literal list (over the size limit).
  require_refused(
      parse_sweep_text(head + "  - name: deputy.thrust_N\n    linspace: {start: 0.01, stop: 1, num: 10000000}\n"),
      sweep_path, "key 'axes[0].linspace.num': the axes would hold more than 1000000 values in all");
  require_refused(
      parse_sweep_text(head + "  - name: deputy.thrust_N\n    linspace: {start: 0.01, stop: 1, num: 600000}\n"
                              "  - name: deputy.mass_kg\n    linspace: {start: 100, stop: 200, num: 600000}\n"),
      sweep_path, "key 'axes[1].linspace.num': the axes would hold more than 1000000 values");
  {
    std::ofstream out(sweep_path);
    out << head << "  - name: deputy.thrust_N\n    values: [0.01";
    for (int k = 0; k < 10'000'000; ++k) out << ",1";
    out << "]\n";
  }
  require_refused([&] { (void)load_sweep_file(sweep_path); }, sweep_path, "over the limit of 1048576 bytes (1 MiB)");
  // A base config over the limit is named as such.
  fs::resize_file(dir / "base.yaml", 100u << 20);
  require_refused(parse_sweep_text(head + "  - {name: deputy.thrust_N, values: [0.01]}\n"),
                  (dir / "base.yaml").string(), "the file is 104857600 bytes");
  fs::remove_all(dir);
}

TEST_CASE("cli: hostile configs and sweep files exit 65 in bounded time and memory", "[cli]") {
  const fs::path dir = hostile_dir();
  std::ofstream(dir / "base.yaml") << base_yaml;
  std::vector<std::pair<std::string, std::string>> files;  // name, text
  files.emplace_back("bomb.yaml", alias_bomb(base_yaml));
  files.emplace_back("deep.yaml", deep_flow(100000));
  files.emplace_back("deep-block.yaml", deep_block(100000));
  files.emplace_back("list.yaml", long_list(10'000'000));
  for (const auto& [name, text] : files) std::ofstream(dir / name) << text;
  {
    std::ofstream(dir / "big.yaml") << base_yaml;
    fs::resize_file(dir / "big.yaml", 100u << 20);
  }
  std::ofstream(dir / "sweep-bomb.yaml") << alias_bomb(
      "base: base.yaml\naxes:\n  - {name: deputy.thrust_N, values: *l9}\n");
  std::ofstream(dir / "sweep-num.yaml")
      << "base: base.yaml\naxes:\n  - name: deputy.thrust_N\n    linspace: {start: 0.01, stop: 1, num: 10000000}\n";
  const std::vector<std::tuple<std::string, std::string, std::string>> runs = {
      {"solve", "bomb.yaml", "aliases (*name) are not allowed"},
      {"solve", "deep.yaml", "nested deeper than 32 levels"},
      {"solve", "deep-block.yaml", "nested deeper than 32 levels"},
      {"solve", "list.yaml", "over the limit of 1048576 bytes"},
      {"solve", "big.yaml", "over the limit of 1048576 bytes"},
      {"sweep", "sweep-bomb.yaml", "aliases (*name) are not allowed"},
      {"sweep", "sweep-num.yaml", "more than 1000000 values"},
      {"sweep", "big.yaml", "over the limit of 1048576 bytes"},
  };
  for (const auto& [command, name, rule] : runs) {
    const std::string file = (dir / name).string();
    const auto start = std::chrono::steady_clock::now();
    const auto r = roeopt::test::run_roeopt_under("prlimit --as=1073741824 --cpu=30",
                                                  command + " '" + file + "' --out '" + (dir / "out.h5").string() + "'",
                                                  "config-test-hostile");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string& message = r.err;
    INFO(command << " " << name << ": " << message);
    CHECK(r.exit_code != -1);  // exited, not killed by the limits
    CHECK(r.exit_code == 65);
    CHECK_THAT(message, Catch::Contains(file + ":") && Catch::Contains(rule));
    CHECK(seconds < 10);
    CHECK_FALSE(fs::exists(dir / "out.h5"));
  }
  fs::remove_all(dir);
}

TEST_CASE("sizes: revolutions and the per-revolution options times the revolutions are bounded", "[unit]") {
  // max_revolutions (problem.hpp): 200; the companion's nodes x revolutions <= 2e6 and
  // the verification samples <= 1e7 (solver_options::validate_sizes).
  require_rejected(edited("  revolutions: 2\n", "  revolutions: 201\n"), 10, "maneuver.revolutions", "at most 200");
  CHECK_NOTHROW(parse(edited("  revolutions: 2\n", "  revolutions: 200\n")));
  require_rejected(edited("  revolutions: 2\n", "  duration_s: 1e9\n"), 10, "maneuver.duration_s",
                   "at most 200 chief revolutions");
  require_rejected(edited("  revolutions: 2\n", "  revolutions: 3\n") +
                       std::string("solver:\n  dual_quadrature_nodes_per_rev: 1000000\n"),
                   14, "solver.dual_quadrature_nodes_per_rev", "at most 2e6");
  CHECK_NOTHROW(parse(base_yaml + std::string("solver:\n  dual_quadrature_nodes_per_rev: 1000000\n")));
  require_rejected(base_yaml + std::string("solver:\n  verification_grid_per_rev: 10000000\n"), 14,
                   "solver.verification_grid_per_rev", "at most 1e7");
  CHECK_NOTHROW(parse(base_yaml + std::string("solver:\n  verification_grid_per_rev: 5000000\n")));
}
