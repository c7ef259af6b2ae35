// The roeopt executable: exit codes, nothing written on bad input, --set, --json, --out.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "io/case_config.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_report.hpp"
#include "io/result_fields.hpp"
#include "run_roeopt.hpp"

namespace fs = std::filesystem;

namespace {

const std::string configs = std::string(ROEOPT_SOURCE_DIR) + "/configs/";

using roeopt::test::read_text;
using roeopt::test::run_result;

// The scratch directory and runner of these tests (tests/run_roeopt.hpp).
fs::path scratch_dir() { return roeopt::test::scratch_dir("cli-test"); }
run_result run_roeopt_env(const std::string& env, const std::string& args) {
  return roeopt::test::run_roeopt_env(env, args, "cli-test");
}
run_result run_roeopt(const std::string& args) { return run_roeopt_env("", args); }

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path path = scratch_dir() / name;
  std::ofstream(path) << text;
  return path;
}

bool has_key(const std::string& json, const std::string& key) {
  return json.find("\"" + key + "\":") != std::string::npos;
}

}  // namespace

TEST_CASE("cli: a bad config exits 65 and writes nothing", "[cli]") {
  std::string text = read_text(configs + "case-b-planar-12.7.yaml");
  text.replace(text.find("mass_kg: 350"), 12, "mass_kg: -350");
  const fs::path config = write_file("bad.yaml", text);
  const fs::path h5 = scratch_dir() / "bad.h5";
  fs::remove(h5);
  const auto r = run_roeopt("solve '" + config.string() + "' --json --out '" + h5.string() + "'");
  CHECK(r.exit_code == 65);
  CHECK(r.out.empty());
  CHECK_THAT(r.err,
             Catch::Contains("bad.yaml:") && Catch::Contains("deputy.mass_kg") && Catch::Contains("must be positive"));
  CHECK_FALSE(fs::exists(h5));
  for (const auto& entry : fs::directory_iterator(scratch_dir()))
    CHECK(entry.path().filename().string().find("bad.h5") == std::string::npos);
}

TEST_CASE("cli: bad --set and syntax errors exit 65", "[cli]") {
  auto r = run_roeopt("solve '" + configs + "case-b-planar-12.7.yaml' --set deputy.thrust=1");
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.err, Catch::Contains("--set") && Catch::Contains("did you mean 'thrust_N'?"));
  const fs::path broken = write_file("broken.yaml", "chief: [1, 2\n");
  r = run_roeopt("solve '" + broken.string() + "'");
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.err, Catch::Contains("YAML syntax error"));
  r = run_roeopt("solve '" + (scratch_dir() / "missing.yaml").string() + "'");
  CHECK(r.exit_code == 65);
  r = run_roeopt("solve '" + configs + "case-b-planar-12.7.yaml' --guess-from '" + broken.string() + "'");
  CHECK(r.exit_code == 65);
}

TEST_CASE("cli: bad usage exits 2", "[cli]") {
  CHECK(run_roeopt("solve '" + configs + "case-b-planar-12.7.yaml' --no-such-flag").exit_code == 2);
  CHECK(run_roeopt("solve").exit_code == 2);
  CHECK(run_roeopt("").exit_code == 2);
  CHECK(run_roeopt("no-such-command").exit_code == 2);
  CHECK(run_roeopt("solve --help").exit_code == 0);
}

TEST_CASE("cli: --json prints one object with the issue's keys", "[cli]") {
  const auto r = run_roeopt("solve '" + configs + "case-b-planar-12.7.yaml' --json");
  CHECK(r.exit_code == 0);
  REQUIRE(!r.out.empty());
  CHECK(r.out.front() == '{');
  CHECK(r.out.find('\n') == r.out.size() - 1);  // one line
  for (const char* key : {"status", "message", "delta_v_mps", "propellant_kg", "final_mass_kg", "burn_time_s",
                          "burn_arcs", "switch_times_s", "terminal_error_m", "lambda0", "lambda_m0", "min_thrust_N",
                          "dual_bound_mps", "optimality_gap", "iterations", "solve_time_s", "checks"})
    CHECK(has_key(r.out, key));
  CHECK_THAT(r.out, Catch::Contains("\"status\":\"converged\""));
  // It reads back as a guess (lambda0 has 6 entries even for this planar case).
  const fs::path json = write_file("prev.json", r.out);
  const auto guess = roeopt::read_guess_json(json.string());
  CHECK(guess.lambda0[4] == 0);
  CHECK(guess.lambda_m0 > 0.9);
  // ... and warm-starts the next solve.
  const auto warm =
      run_roeopt("solve '" + configs + "case-b-planar-25.4.yaml' --json --guess-from '" + json.string() + "'");
  CHECK(warm.exit_code == 0);
}

TEST_CASE("cli: --set overrides values, list elements included", "[cli]") {
  const auto r =
      run_roeopt("solve '" + configs +
                 "case-b-planar-12.7.yaml' --json --set deputy.thrust_N=0.07 --set 'maneuver.roe_final_m[1]=-4000'");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("\"thrust_N\":0.070000000000000007"));
  // An override before the positional does not swallow it.
  const auto before = run_roeopt("solve --set deputy.thrust_N=0.07 '" + configs + "case-b-planar-12.7.yaml' --json");
  CHECK(before.exit_code == 0);
  CHECK_THAT(before.out, Catch::Contains("\"thrust_N\":0.070000000000000007"));
}

TEST_CASE("cli: --out writes the solution with units", "[cli]") {
  const fs::path h5 = scratch_dir() / "b.h5";
  const auto r = run_roeopt("solve '" + configs + "case-b-planar-12.7.yaml' --out '" + h5.string() +
                            "' --set output.trajectory_samples=50");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("converged"));
  REQUIRE(fs::exists(h5));
  roeopt::hdf5_reader in(h5.string());
  for (const char* name : {"t_s", "arg_latitude_rad", "roe_m", "mass_kg", "thrust_on", "alpha_rad", "beta_rad",
                           "switching_function", "hill_m"}) {
    const std::string path = std::string("/trajectory/") + name;
    INFO(path);
    CHECK(in.exists(path));
    CHECK(in.string_attribute(path, "units").has_value());
  }
  CHECK(in.shape("/trajectory/roe_m").at(1) == 6);
  CHECK(in.shape("/trajectory/hill_m").at(1) == 3);
  CHECK(in.shape("/trajectory/t_s").at(0) >= 50);
  CHECK(in.read_doubles("/switch_times_s").size() == 6);
  CHECK(in.read_string("/summary/status") == "converged");
  CHECK_THAT(in.read_string("/config"), Catch::Contains("trajectory_samples: 50"));
  CHECK(in.string_attribute("/", "git_commit").has_value());
  CHECK(in.number_attribute("/", "schema_version") == std::optional<double>(1));
  // The angles say their frame, as the positions do.
  CHECK_THAT(in.string_attribute("/trajectory/alpha_rad", "frame").value_or(""), Catch::Contains("RTN"));
  CHECK_THAT(in.string_attribute("/trajectory/beta_rad", "frame").value_or(""), Catch::Contains("RTN"));
}

TEST_CASE("cli: the solution file holds every JSON field, in /summary or where it says", "[cli]") {
  // Case C flown in truth, and a case whose thrust comes from a power supply (its fields
  // exist only then); groups that only exist with their config block (operations) are
  // checked where the config has it.
  for (const std::string name : {"case-c-3d-12.7.yaml", "power-case-b.yaml"}) {
    INFO(name);
    const fs::path h5 = scratch_dir() / ("summary-" + name + ".h5");
    REQUIRE(run_roeopt("solve '" + configs + name + "' --truth two-body --out '" + h5.string() + "'").exit_code == 0);
    const roeopt::case_config config = roeopt::load_case_config(configs + name);
    roeopt::hdf5_reader in(h5.string());
    for (const roeopt::result_field& field : roeopt::result_fields()) {
      INFO(field.name);
      if (!field.shown(config)) continue;  // not in the JSON either
      if (const char* where = roeopt::stored_outside_summary(field.name)) {
        CHECK_FALSE(field.in_summary);
        const std::string place = where;
        const auto space = place.find(' ');  // "/ NAME": a root attribute
        if (std::string(field.name) == "operations" && !config.operations.enabled) continue;  // JSON null
        if (space == std::string::npos)
          CHECK(in.exists(place));
        else
          CHECK(in.string_attribute("/", place.substr(space + 1)).has_value());
      } else {
        CHECK(field.in_file_summary(config));
        CHECK(in.exists(std::string("/summary/") + field.name));
      }
    }
    for (const char* summary : {"path", "termination", "phase_iterations/cold", "warnings", "min_thrust_bracket_N"})
      CHECK(in.exists(std::string("/summary/") + summary));
  }
}

TEST_CASE("cli: an infeasible case exits 3 and stores no trajectory", "[cli]") {
  const fs::path h5 = scratch_dir() / "literal.h5";
  const auto r =
      run_roeopt("solve '" + configs + "case-b-planar-literal-12.7mN.yaml' --json --out '" + h5.string() + "'");
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.out, Catch::Contains("\"status\":\"infeasible\""));
  REQUIRE(fs::exists(h5));
  roeopt::hdf5_reader in(h5.string());
  CHECK_FALSE(in.exists("/trajectory"));
  CHECK(in.read_string("/summary/status") == "infeasible");
  CHECK(in.read_doubles("/summary/min_thrust_N").at(0) > 0.0127);
}

TEST_CASE("cli: an unexpected exception in any subcommand is a message and exit 70", "[cli]") {
  const std::string sweep = std::string(ROEOPT_SOURCE_DIR) + "/sweeps/smoke.yaml";
  const fs::path table = scratch_dir() / "never.h5";
  for (const std::string fault : {"exception", "unknown-exception"}) {
    for (const std::string& command :
         {"solve '" + configs + "case-b-planar-12.7.yaml'", "impulsive '" + configs + "case-b-planar-25.4.yaml'",
          "sweep '" + sweep + "' --out '" + table.string() + "'", "merge '" + table.string() + "' '" + sweep + "'",
          "inspect '" + table.string() + "'"}) {
      INFO(fault << ": " << command);
      const auto r = run_roeopt_env("ROEOPT_INJECT_FAULT=" + fault, command);
      INFO(r.err);
      CHECK(r.exit_code == 70);
      CHECK_THAT(r.err, Catch::Contains("internal error") && Catch::Contains("this is a bug in roeopt"));
      CHECK_FALSE(fs::exists(table));
    }
  }
}

// The two script tests must report "skipped" (exit 77, ctest's SKIP_RETURN_CODE), not
// "passed", where they cannot run; and say why.
TEST_CASE("cli: the plot test exits 77, not 0, without its Python modules", "[cli]") {
  const std::string script = std::string(ROEOPT_SOURCE_DIR) + "/tests/plot_scripts_test.sh";
  const fs::path log = scratch_dir() / "plot-skip.log";
  const int status = std::system(("ROEOPT_TEST_PYTHON=/bin/false '" + script + "' '" +
                                  fs::path(ROEOPT_BINARY).parent_path().string() + "' > '" + log.string() + "' 2>&1")
                                     .c_str());
  const auto text = read_text(log);
  INFO(text);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 77);
  CHECK_THAT(text, Catch::Contains("SKIP plot test") && Catch::Contains("cannot import"));
}

TEST_CASE("cli: the SLURM test skips within a minute, with the daemons' log lines, where slurmd cannot start",
          "[cli]") {
  const std::string script = std::string(ROEOPT_SOURCE_DIR) + "/tests/slurm_test.sh";
  const fs::path log = scratch_dir() / "slurm-skip.log";
  const auto started = std::chrono::steady_clock::now();
  // No such host: slurmctld is not its controller and slurmd finds no NodeName, as on a
  // machine whose hostname does not resolve. (Without SLURM or root it skips at once.)
  const int status = std::system(("ROEOPT_SLURM_TEST_HOST=roeopt-no-such-host.invalid timeout 300 '" + script + "' '" +
                                  ROEOPT_BINARY + "' > '" + log.string() + "' 2>&1")
                                     .c_str());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const auto text = read_text(log);
  INFO(text);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 77);
  CHECK(seconds < 60);
  CHECK_THAT(text, Catch::Contains("SKIP slurm test"));
  const bool can_start = std::system("command -v slurmd > /dev/null && command -v munged > /dev/null") == 0 &&
                         ::geteuid() == 0 && text.find("munged did not start") == std::string::npos;
  if (can_start) CHECK_THAT(text, Catch::Contains("--- slurmd log") && Catch::Contains("exited"));
}

TEST_CASE("cli: an unwritable output exits 74", "[cli]") {
  const auto r = run_roeopt("solve '" + configs + "case-b-planar-12.7.yaml' --out /nonexistent-dir/x.h5");
  CHECK(r.exit_code == 74);
  CHECK_THAT(r.err, Catch::Contains("/nonexistent-dir/x.h5"));
  fs::remove_all(scratch_dir());
}

TEST_CASE("cli: a failed solve has no delta-v: null in the JSON, a dash in the report, NaN in the table", "[cli]") {
  // Just above the minimum thrust (0.0178469 N) with one Newton iteration: Newton stops
  // on a singular Jacobian, and its last iterate is no answer.
  const std::string failing =
      "'" + configs + "case-c-3d-12.7.yaml' --set deputy.thrust_N=0.017847 --set solver.max_iterations=1";
  const auto json = run_roeopt("solve " + failing + " --json");
  INFO(json.out);
  CHECK(json.exit_code == 4);
  REQUIRE_THAT(json.out, Catch::Contains("\"status\":\"failed\""));
  for (const char* key : {"delta_v_mps", "propellant_kg", "final_mass_kg", "burn_time_s", "dual_bound_mps",
                          "dual_bound_error_mps", "optimality_gap"})
    CHECK_THAT(json.out, Catch::Contains("\"" + std::string(key) + "\":null"));
  const auto human = run_roeopt("solve " + failing);
  INFO(human.out);
  CHECK_THAT(human.out, Catch::Contains("delta-v          \u2014 m/s   dual bound \u2014 m/s   gap \u2014\n"));
  CHECK_THAT(human.out, Catch::Contains("propellant       \u2014 kg   final mass \u2014 kg\n"));
  CHECK_THAT(human.out, !Catch::Contains("nan") && !Catch::Contains("0 m/s"));
  // The same point as a sweep row: NaN.
  const fs::path sweep = write_file("failed-sweep.yaml", "base: " + configs +
                                                             "case-c-3d-12.7.yaml\n"
                                                             "axes:\n"
                                                             "  - {name: deputy.thrust_N, values: [0.017847]}\n"
                                                             "  - {name: solver.max_iterations, values: [1]}\n");
  const fs::path table = scratch_dir() / "failed-sweep.h5";
  fs::remove(table);
  fs::remove(table.string() + ".journal");
  const auto swept = run_roeopt("sweep '" + sweep.string() + "' --out '" + table.string() + "' --progress none");
  CHECK(swept.exit_code == 4);
  roeopt::hdf5_reader in(table.string());
  CHECK(std::isnan(in.read_doubles("/points/delta_v_mps").at(0)));
}

TEST_CASE("cli: errors name the flag or the sweep axis that set the value, and a missing file is one code", "[cli]") {
  const std::string case_c = "'" + configs + "case-c-3d-12.7.yaml'";
  const std::string smoke = "'" + std::string(ROEOPT_SOURCE_DIR) + "/sweeps/smoke.yaml'";
  auto r = run_roeopt("solve " + case_c + " --truth J2");
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.err, Catch::Contains("--truth: key 'truth.model': must be two-body or j2 (got J2)"));
  r = run_roeopt("sweep " + smoke + " --truth J2 --dry-run");
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.err, Catch::Contains("--truth: key 'truth.model': must be two-body or j2") && !Catch::Contains("--set"));
  r = run_roeopt("solve " + case_c + " --set deputy.thrust=1");
  CHECK_THAT(r.err, Catch::Contains("--set: key 'deputy.thrust'"));
  // --refine alone: said as such (exit 65, the truth block is missing), not as a
  // missing key of the file.
  r = run_roeopt("solve " + case_c + " --refine");
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.err, Catch::Contains("--refine needs --truth") && !Catch::Contains("missing required key"));
  r = run_roeopt("sweep " + smoke + " --refine --dry-run");
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.err, Catch::Contains("--refine needs --truth"));
  // ... and with a truth: block in the config it refines.
  CHECK(run_roeopt("solve " + case_c + " --set truth.model=two-body --refine --json").exit_code == 0);
  // A bad axis value: the sweep file's line of the axis, no --set.
  const fs::path axis = write_file("bad-axis.yaml", "base: " + configs +
                                                        "case-b-planar-25.4.yaml\n"
                                                        "axes:\n"
                                                        "  - name: deputy.thrust_N\n"
                                                        "    values: [0.01, -0.02]\n");
  r = run_roeopt("sweep '" + axis.string() + "' --dry-run --out '" + (scratch_dir() / "bad-axis.h5").string() + "'");
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.err, Catch::Contains("bad-axis.yaml:3: key 'deputy.thrust_N': point 1 (deputy.thrust_N = -0.02): "
                                    "must be positive (got -0.02)") &&
                        !Catch::Contains("--set"));
  // A missing config or sweep file: exit 65 for every command that reads one.
  const std::string missing = "'" + (scratch_dir() / "missing.yaml").string() + "'";
  for (const std::string command : {"solve ", "sweep ", "impulsive "}) {
    r = run_roeopt(command + missing);
    INFO(command << r.err);
    CHECK(r.exit_code == 65);
    CHECK_THAT(r.err, Catch::Contains("missing.yaml"));
  }
  // A missing table: exit 74 for inspect and merge alike.
  const std::string table = "'" + (scratch_dir() / "missing.h5").string() + "'";
  CHECK(run_roeopt("inspect " + table).exit_code == 74);
  CHECK(run_roeopt("merge '" + (scratch_dir() / "merged.h5").string() + "' " + table).exit_code == 74);
}

TEST_CASE("cli: a resume refused for other flags names them; a finished table is refused without --force", "[cli]") {
  // The smoke sweep (6 points, 0.1 s) with --truth two-body --refine, into a table.
  const std::string smoke = "'" + std::string(ROEOPT_SOURCE_DIR) + "/sweeps/smoke.yaml'";
  const fs::path table = scratch_dir() / "flags.h5";
  fs::remove(table);
  fs::remove(table.string() + ".journal");
  const std::string out = " --progress none --out '" + table.string() + "'";
  auto r = run_roeopt("sweep " + smoke + out + " --truth two-body --refine");
  REQUIRE(r.exit_code == 0);
  const auto written = fs::last_write_time(table);
  // Rerun as it was: refused (exit 2), the table untouched, the way out named.
  r = run_roeopt("sweep " + smoke + out + " --truth two-body --refine");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err,
             Catch::Contains("exists (a finished run)") && Catch::Contains("--resume") && Catch::Contains("--force"));
  CHECK(fs::last_write_time(table) == written);
  // Resumed without the flags: the reason is the flags, and they are named.
  r = run_roeopt("sweep " + smoke + out + " --resume");
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.err, Catch::Contains("that run had --truth two-body --refine, this one no --truth or --refine") &&
                        Catch::Contains("Repeat that run's flags with --resume"));
  // With them: complete, nothing to do.
  r = run_roeopt("sweep " + smoke + out + " --resume --truth two-body --refine");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.err, Catch::Contains("is complete; nothing to do"));
  // --force solves it again (another sweep, even) and replaces the table.
  r = run_roeopt("sweep " + smoke + out + " --force");
  CHECK(r.exit_code == 0);
  CHECK(run_roeopt("sweep " + smoke + out + " --force --resume").exit_code == 2);  // exclusive
}

TEST_CASE("cli: sweep progress reads unambiguously; inspect summarises the truth columns", "[cli]") {
  const std::string smoke = "'" + std::string(ROEOPT_SOURCE_DIR) + "/sweeps/smoke.yaml'";
  const fs::path table = scratch_dir() / "progress.h5";
  const auto r =
      run_roeopt("sweep " + smoke + " --force --progress log --truth two-body --out '" + table.string() + "'");
  REQUIRE(r.exit_code == 0);
  INFO(r.err);
  // Every line: a rate written out (no exponent) and ETA/elapsed as h:mm:ss.
  const std::regex line(R"(sweep: \d+/\d+ points .*  (\d+|\d+\.\d+|0\.\d+) points/s  (ETA|elapsed) \d+:\d\d:\d\d)");
  std::istringstream lines(r.err);
  int progress_lines = 0;
  for (std::string text; std::getline(lines, text);)
    if (text.rfind("sweep: ", 0) == 0) {
      ++progress_lines;
      CHECK(std::regex_match(text, line));
      CHECK(text.find("e+") == std::string::npos);
    }
  CHECK(progress_lines >= 2);
  const auto inspect = run_roeopt("inspect '" + table.string() + "'");
  INFO(inspect.out);
  CHECK_THAT(inspect.out, Catch::Contains("truth_terminal_error_m (4 flown rows): median "));
}
