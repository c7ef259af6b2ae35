// Sweeps with the Earth's shadow: the table's delta_v_without_eclipse_mps (README, "The
// HDF5 table"), the same point solved with the whole thrust available where the base
// config has an eclipse, missing (not 0) where it has none; and the points of the shipped
// maps that failed with the shadow on (scripts/eclipse-sweeps-check.py).
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <string>

#include "io/case_config.hpp"
#include "io/sweep_table.hpp"
#include "run_roeopt.hpp"
#include "solve/impulsive.hpp"
#include "solve/solver.hpp"

using namespace roeopt;
using roeopt::test::read_text;
using roeopt::test::run_roeopt;
namespace fs = std::filesystem;

namespace {

// The delta-v of `roeopt solve CONFIG --json --set chief.raan_deg=RAAN` under `key`.
double json_number(const std::string& config, double raan_deg, const std::string& key) {
  const auto r =
      run_roeopt("solve '" + config + "' --json --set chief.raan_deg=" + std::to_string(raan_deg), "eclipse-sweep");
  const auto at = r.out.find("\"" + key + "\":");
  REQUIRE(at != std::string::npos);
  return std::stod(r.out.substr(at + key.size() + 3));
}

}  // namespace

TEST_CASE("eclipse sweep: delta_v_without_eclipse_mps is the eclipse-free solve of each point", "[cli][eclipse]") {
  const fs::path dir = roeopt::test::scratch_dir("eclipse-sweep");
  const std::string base = std::string(ROEOPT_SOURCE_DIR) + "/configs/eclipse-case-b-98deg.yaml";
  // RAAN 0 and 150: shadowed (0.35 and 0.33 of the transfer); 90: no shadow at all.
  {
    std::ofstream(dir / "raan.yaml") << "base: " << base
                                     << "\neclipse_free_reference: true\naxes:\n  - name: chief.raan_deg\n"
                                        "    values: [0, 90, 150]\n";
  }
  auto r = run_roeopt("sweep '" + (dir / "raan.yaml").string() + "' --threads 1 --progress none --force --out '" +
                          (dir / "raan.h5").string() + "'",
                      "eclipse-sweep");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const sweep_table table = read_table((dir / "raan.h5").string());
  REQUIRE(table.rows.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const double raan = std::array<double, 3>{0, 90, 150}[k];
    INFO("raan " << raan);
    const auto& row = table.rows[k];
    REQUIRE(row.delta_v_without_eclipse_mps);
    // The same figure as `roeopt solve --json` (one source: add_eclipse_free_reference),
    // to the solver's convergence (both solve the same problem cold: 1e-9).
    CHECK(*row.delta_v_without_eclipse_mps ==
          Approx(json_number(base, raan, "delta_v_without_eclipse_mps")).epsilon(1e-9));
    // Case B's eclipse-free optimum at 1e-4 m/s^2 (README, "Eclipses"): 0.46629 m/s.
    CHECK(*row.delta_v_without_eclipse_mps == Approx(0.46629).epsilon(1e-4));
    CHECK(*row.delta_v_without_eclipse_mps <= row.delta_v_mps.value() * (1 + 1e-9));
  }
  // No shadow at RAAN 90: the point is its own eclipse-free solve.
  CHECK(*table.rows[1].delta_v_without_eclipse_mps == *table.rows[1].delta_v_mps);
  CHECK(*table.rows[0].delta_v_without_eclipse_mps < *table.rows[0].delta_v_mps);

  // Not asked for, the column is missing (NaN in the file), not 0, and the point is not
  // solved twice.
  { std::ofstream(dir / "unasked.yaml") << "base: " << base << "\naxes:\n  - name: chief.raan_deg\n    values: [0]\n"; }
  r = run_roeopt("sweep '" + (dir / "unasked.yaml").string() + "' --threads 1 --progress none --force --out '" +
                     (dir / "unasked.h5").string() + "'",
                 "eclipse-sweep");
  REQUIRE(r.exit_code == 0);
  const sweep_table unasked = read_table((dir / "unasked.h5").string());
  REQUIRE(unasked.rows.size() == 1);
  // The same point, reached by two Newton paths: warm-started from RAAN 90 in the
  // 3-point sweep (warm_start_from 1), cold alone; they agree to the solver's
  // convergence (1e-9, as above), not necessarily to the bit (3.4e-12 apart measured).
  CHECK(unasked.rows[0].delta_v_mps.value() == Approx(table.rows[0].delta_v_mps.value()).epsilon(1e-9));
  CHECK_FALSE(unasked.rows[0].delta_v_without_eclipse_mps);

  // Asked for on a base config without an eclipse: refused, naming the key and its line.
  {
    std::ofstream(dir / "plain.yaml") << "base: " << ROEOPT_SOURCE_DIR
                                      << "/configs/case-b-planar-12.7.yaml\neclipse_free_reference: true\n"
                                         "axes:\n  - name: deputy.thrust_N\n    values: [0.035]\n";
  }
  r = run_roeopt("sweep '" + (dir / "plain.yaml").string() + "' --threads 1 --progress none --force --out '" +
                     (dir / "plain.h5").string() + "'",
                 "eclipse-sweep");
  INFO(r.out << r.err);
  CHECK(r.exit_code == 65);
  CHECK_THAT(r.out + r.err, Catch::Contains("plain.yaml:2: key 'eclipse_free_reference'"));
}

TEST_CASE("eclipse: near the free drift with the umbra over both ends, the impulsive seed's lit arcs converge",
          "[regression][eclipse]") {
  // The rephasing map's points next to the free drift on a sun-synchronous chief at RAAN
  // 150 (scripts/eclipse-sweeps-check.py --raan-deg 150): the umbra covers [0, 910] s and
  // [10925 s, tf], so the masked impulsive optimum has its end impulses on the umbra's
  // edges, where nu = 0. Every start failed there (6 points of the rephasing and
  // overnight maps) until the seed's arcs were placed on the lit side of those edges,
  // with the thrust on from t = 0 (solve/singular_arc.cpp, arcs_from_impulses).
  for (const auto& [da, dlambda] : {std::pair{-180.0, 3400.0}, std::pair{76.0, -1440.0}}) {
    const std::string text =
        "chief:\n  altitude_km: 750\n  eccentricity: 0\n  inclination_deg: 98.3937\n  raan_deg: 150\n"
        "deputy:\n  mass_kg: 350\n  isp_s: 762.6568\n  thrust_accel_mps2: 1.0e-4\n"
        "maneuver:\n  revolutions: 2\n  roe_initial_m: [" +
        std::to_string(da) + ", 0, 0, 0]\n  roe_final_m: [" + std::to_string(da) + ", " + std::to_string(dlambda) +
        ", 0, 0]\nepoch: 2027-03-20T12:00:00Z\neclipse:\n  model: conical\n";
    const case_config c = config_document::parse(text, "near-free-drift-raan150.yaml").resolve();
    INFO("da " << da << " D " << dlambda);
    REQUIRE(c.eclipse.umbra_s.size() >= 2);
    REQUIRE(c.eclipse.umbra_s.front()[0] == 0.0);
    const solve_result r = solve(c.problem, solver_options{});
    REQUIRE(r.status == solve_status::converged);
    CHECK(r.checks.all_ok());
    // The masked impulsive optimum is a lower bound (impulses anywhere nu > 0).
    const impulsive_result impulses = solve_impulsive(c.problem);
    REQUIRE(impulses.status == impulsive_status::converged);
    CHECK(r.delta_v_mps >= impulses.delta_v_mps);
    CHECK(r.dual_bound_mps <= r.delta_v_mps);
    for (const auto& burn : burn_intervals_s(r, c.problem.duration_s, c.problem.availability.get()))
      for (const auto& u : c.eclipse.umbra_s) CHECK(std::min(burn[1], u[1]) - std::max(burn[0], u[0]) <= 0.0);
  }
}

TEST_CASE("eclipse: a shadow the impulsive optimum avoids leaves its answer, and the solve's rescue, as without it",
          "[regression][eclipse]") {
  // The SSO J2 map's point da = -10 m, D = 200 m at RAAN 0 (scripts/eclipse-sweeps-check.py):
  // its impulses sit at the ends, in sunlight, so the masked optimum is the unrestricted
  // one; the masked dual's own (equal, degenerate) answer had started the rescue where it
  // failed.
  std::string text = read_text(fs::path(ROEOPT_SOURCE_DIR) / "configs/rephasing-750km-sso-j2.yaml");
  text += "epoch: 2027-03-20T12:00:00Z\neclipse:\n  model: conical\n";
  auto doc = config_document::parse(text, "sso-j2-eclipse.yaml");
  doc.set("chief.inclination_deg", "98.3937");
  doc.set("chief.raan_deg", "0");
  doc.set("maneuver.roe_initial_m", "[-10, 0, 0, 0]");
  doc.set("maneuver.roe_final_m", "[-10, 200, 0, 0]");
  const case_config c = doc.resolve();
  REQUIRE(c.problem.thrust_restricted());
  transfer_problem full = c.problem;
  full.availability.reset();
  const impulsive_result masked = solve_impulsive(c.problem), free = solve_impulsive(full);
  CHECK(masked.dual_bound_mps == free.dual_bound_mps);
  const solve_result r = solve(c.problem, solver_options{});
  REQUIRE(r.status == solve_status::converged);
  CHECK(r.checks.all_ok());
}

TEST_CASE("eclipse: the RAAN sweep's warm starts past the shadow's onsets (the order's backtest)",
          "[cli][eclipse][sweep]") {
  // sweeps/eclipse-raan.yaml: where the shadow starts clipping a burn (RAAN ~60 and ~115
  // deg) the solution has a kink, and the cubic through the parent and its ancestors
  // overshoots for three points. With the order backtested on the parent (sweep_runner:
  // warm_start_for) the sweep takes 154 Newton iterations in all, against 192 with the
  // cubic throughout (measured at the commit before it); more than 165 means the
  // backtest no longer lowers the order there. Iterations are deterministic (any thread
  // count), so the count is exact, not timed.
  const fs::path dir = roeopt::test::scratch_dir("eclipse-sweep");
  const auto r = run_roeopt("sweep '" + std::string(ROEOPT_SOURCE_DIR) +
                                "/sweeps/eclipse-raan.yaml' --threads 2 --progress none --force --out '" +
                                (dir / "eclipse-raan.h5").string() + "'",
                            "eclipse-sweep");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const sweep_table table = read_table((dir / "eclipse-raan.h5").string());
  REQUIRE(table.rows.size() == 74);
  int iterations = 0, fallbacks = 0;
  for (const auto& row : table.rows) {
    REQUIRE(row.status == sweep::point_status::converged);
    iterations += row.iterations;
    if (row.solve_path == solve_path::warm_fallback) ++fallbacks;
  }
  CHECK(iterations <= 165);
  // The parent fallback, needed at 6 points with the cubic throughout, is needed at none
  // (the root is cold, its neighbour across the thrust axis warm_structure, as before).
  CHECK(fallbacks == 0);
}
