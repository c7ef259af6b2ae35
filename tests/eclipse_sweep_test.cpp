// The sweep table's delta_v_without_eclipse_mps (README, "The HDF5 table"): the same
// point solved with the whole thrust available where the base config has an eclipse,
// missing (not 0) where it has none.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <string>

#include "io/sweep_table.hpp"
#include "run_roeopt.hpp"

using namespace roeopt;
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
                                     << "\naxes:\n  - name: chief.raan_deg\n    values: [0, 90, 150]\n";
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

  // Without an eclipse the column is missing (NaN in the file), not 0.
  {
    std::ofstream(dir / "plain.yaml") << "base: " << ROEOPT_SOURCE_DIR
                                      << "/configs/case-b-planar-12.7.yaml\naxes:\n  - name: deputy.thrust_N\n"
                                         "    values: [0.035]\n";
  }
  r = run_roeopt("sweep '" + (dir / "plain.yaml").string() + "' --threads 1 --progress none --force --out '" +
                     (dir / "plain.h5").string() + "'",
                 "eclipse-sweep");
  REQUIRE(r.exit_code == 0);
  const sweep_table plain = read_table((dir / "plain.h5").string());
  REQUIRE(plain.rows.size() == 1);
  CHECK(plain.rows[0].delta_v_mps);
  CHECK_FALSE(plain.rows[0].delta_v_without_eclipse_mps);
}
