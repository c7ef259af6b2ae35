// The truth check through the executable: `solve --truth`, `--refine`, `model:`, their
// JSON keys, the /truth/ group of --out, exit codes and errors (contracts).
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "io/hdf5_file.hpp"
#include "run_roeopt.hpp"

using namespace roeopt;
using roeopt::test::run_roeopt;

namespace {

const std::string case_c = "'" + std::string(ROEOPT_SOURCE_DIR) + "/configs/case-c-3d-12.7.yaml'";

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("cli truth: --truth adds the truth object, --out the /truth/ group", "[cli][truth]") {
  const auto h5 = roeopt::test::scratch_dir("truth-cli") / "c.h5";
  const auto r = run_roeopt(
      "solve " + case_c + " --truth j2 --json --out '" + h5.string() + "' --set output.trajectory_samples=50",
      "truth-cli");
  INFO(r.err);
  CHECK(r.exit_code == 0);
  for (const char* key :
       {"\"truth\":{\"model\":\"j2\"", "\"terminal_error_m\":", "\"terminal_error_vector_m\":", "\"final_mass_kg\":",
        "\"delta_v_mps\":", "\"refine_iterations\":0", "\"warnings\":[", "\"model\":\"keplerian\""})
    CHECK(has(r.out, key));
  hdf5_reader in(h5.string());
  CHECK(in.read_string("/truth/model") == "j2");
  CHECK(in.shape("/truth/chief_position_m") == std::vector<std::size_t>{50, 3});
  CHECK(in.shape("/truth/deputy_velocity_mps") == std::vector<std::size_t>{50, 3});
  CHECK(in.shape("/truth/relative_rtn_m") == std::vector<std::size_t>{50, 3});
  CHECK(in.shape("/truth/mean_roe_m") == std::vector<std::size_t>{50, 6});
  // The mean ROE at t = 0 are the configured ones (the mean/osculating map round trip).
  const auto roe = in.read_doubles("/truth/mean_roe_m");
  CHECK(roe.at(1) == Approx(-10000).margin(1e-5));
  // The Keplerian plan misses in J2 truth by metres: reported, not hidden.
  CHECK(in.read_doubles("/truth/terminal_error_m").at(0) > 1.0);
}

TEST_CASE("cli truth: --refine lands within tolerance; an impossible tolerance exits 4 with the miss", "[cli][truth]") {
  const auto r = run_roeopt("solve " + case_c + " --truth two-body --refine --json", "truth-cli");
  INFO(r.err << r.out);
  CHECK(r.exit_code == 0);
  CHECK(has(r.out, "\"status\":\"converged\""));
  CHECK_FALSE(has(r.out, "\"refine_iterations\":0"));
  const auto fail = run_roeopt(
      "solve " + case_c + " --truth j2 --refine --json --set truth.tolerance_m=1e-9 --set truth.max_rounds=1",
      "truth-cli");
  INFO(fail.out);
  CHECK(fail.exit_code == 4);
  CHECK(has(fail.out, "\"status\":\"failed\""));
  CHECK(has(fail.out, "refinement did not land: truth miss"));
}

TEST_CASE("cli truth: bad model names and flags exit 65 naming the key", "[cli][truth]") {
  auto r = run_roeopt("solve " + case_c + " --truth n-body", "truth-cli");
  CHECK(r.exit_code == 65);
  CHECK(has(r.err, "truth.model"));
  r = run_roeopt("solve " + case_c + " --refine", "truth-cli");
  CHECK(r.exit_code == 65);
  CHECK(has(r.err, "--refine needs --truth"));
  r = run_roeopt("solve " + case_c + " --set model=j3", "truth-cli");
  CHECK(r.exit_code == 65);
  CHECK(has(r.err, "key 'model'"));
  r = run_roeopt("solve " + case_c + " --set chief.eccentricity=1.2", "truth-cli");
  CHECK(r.exit_code == 65);
  CHECK(has(r.err, "chief.eccentricity"));
}

TEST_CASE("cli truth: a sweep whose base flies its answers fills the truth columns", "[cli][truth]") {
  const auto dir = roeopt::test::scratch_dir("truth-sweep");
  std::string base = roeopt::test::read_text(std::string(ROEOPT_SOURCE_DIR) + "/configs/rephasing-750km.yaml");
  base += "truth:\n  model: two-body\n  refine: true\n";
  std::ofstream(dir / "base.yaml") << base;
  std::ofstream(dir / "sweep.yaml") << "base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [0, 100]\n"
                                       "  - name: delta_dlambda_m\n    values: [1000, 30000]\noutput: table.h5\n";
  const auto r = run_roeopt("sweep '" + (dir / "sweep.yaml").string() + "' --threads 1 --progress none", "truth-sweep");
  INFO(r.err);
  CHECK(r.exit_code == 0);
  hdf5_reader in((dir / "table.h5").string());
  const auto status = in.read_integers("/points/status");
  const auto miss = in.read_doubles("/points/truth_terminal_error_m");
  const auto rounds = in.read_integers("/points/truth_refine_iterations");
  const auto change = in.read_doubles("/points/truth_delta_v_change_mps");
  REQUIRE(status.size() == 4);
  for (std::size_t i = 0; i < status.size(); ++i) {
    INFO("row " << i);
    if (status[i] == 0) {  // converged: flown and refined to 1 cm
      CHECK(miss[i] <= 0.01);
      CHECK(rounds[i] >= 0);
      CHECK(std::isfinite(change[i]));
    } else {  // infeasible (D = 30 km): nothing flown
      CHECK(std::isnan(miss[i]));
      CHECK(rounds[i] == -1);
    }
  }
}

TEST_CASE("cli truth: sweep --truth and --refine set the base's truth block and change the hash", "[cli][truth]") {
  const auto dir = roeopt::test::scratch_dir("truth-sweep-flag");
  std::ofstream(dir / "sweep.yaml") << "base: " << ROEOPT_SOURCE_DIR
                                    << "/configs/rephasing-750km.yaml\naxes:\n  - name: delta_dlambda_m\n"
                                       "    values: [500, 1000]\noutput: table.h5\n";
  const std::string sweep = "'" + (dir / "sweep.yaml").string() + "'";
  const auto plain = run_roeopt("sweep " + sweep + " --dry-run", "truth-sweep-flag");
  const auto flown = run_roeopt("sweep " + sweep + " --dry-run --truth two-body --refine", "truth-sweep-flag");
  CHECK(plain.exit_code == 0);
  CHECK(flown.exit_code == 0);
  CHECK(plain.out.find("hash") != std::string::npos);
  CHECK(plain.out != flown.out);  // another sweep: another hash
  const auto r =
      run_roeopt("sweep " + sweep + " --threads 1 --progress none --truth two-body --refine", "truth-sweep-flag");
  INFO(r.err);
  CHECK(r.exit_code == 0);
  hdf5_reader in((dir / "table.h5").string());
  for (double miss : in.read_doubles("/points/truth_terminal_error_m")) CHECK(miss <= 0.01);
  for (auto rounds : in.read_integers("/points/truth_refine_iterations")) CHECK(rounds >= 0);
  const auto bad = run_roeopt("sweep " + sweep + " --dry-run --truth n-body", "truth-sweep-flag");
  CHECK(bad.exit_code == 65);
  CHECK(bad.err.find("truth.model") != std::string::npos);
}

TEST_CASE("cli truth: ok means the miss is within truth.tolerance_m, which the JSON states", "[cli][truth]") {
  // An eccentric chief the near-circular planner neglects: the plan converges, and the
  // real manoeuvre misses by kilometres, which `ok` must not call ok.
  const std::string case_b = "'" + std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-25.4.yaml'";
  const auto miss = run_roeopt(
      "solve " + case_b + " --set chief.eccentricity=0.5 --set chief.altitude_km=20000 --truth j2 --json", "truth-cli");
  INFO(miss.out);
  CHECK(miss.exit_code == 0);  // the planner's answer stands; the truth check reports on it
  CHECK(has(miss.out, "\"ok\":false,"));
  CHECK(has(miss.out, "\"tolerance_m\":0.01,"));
  CHECK(has(miss.out, "exceeds truth.tolerance_m = 0.01 m"));
  // The same flight with a tolerance above its miss (a few km) is ok.
  const auto loose = run_roeopt("solve " + case_b +
                                    " --set chief.eccentricity=0.5 --set chief.altitude_km=20000 --truth j2 --json"
                                    " --set truth.tolerance_m=1e5",
                                "truth-cli");
  CHECK(has(loose.out, "\"ok\":true,\"tolerance_m\":100000,"));
  // Refined to land: ok, in the human report too.
  const auto refined = run_roeopt("solve " + case_c + " --truth two-body --refine", "truth-cli");
  INFO(refined.out);
  CHECK(refined.exit_code == 0);
  CHECK(has(refined.out, "(within truth.tolerance_m = 0.01 m)"));
}
