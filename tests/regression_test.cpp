// The thesis cases (thesis-cases.md) from the shipped configs, cold start, with
// every verification check. Each tolerance has its reason beside it.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "io/case_config.hpp"
#include "solve/solver.hpp"

using namespace roeopt;

namespace {

std::string config_path(const std::string& name) { return std::string(ROEOPT_SOURCE_DIR) + "/configs/" + name; }

solve_result solve_config(const std::string& name) {
  const case_config config = load_case_config(config_path(name));
  return solve(config.problem, config.solver, config.guess);
}

// The thesis prints 4 significant digits: "reproduced to 4 digits" means our value
// rounds to the printed one.
double round_to(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

struct table_row {
  const char* config;
  double delta_v_mps;    // thesis value
  double propellant_kg;  // thesis value
};

}  // namespace

TEST_CASE("Table 5 and Table 7: delta-v to the thesis's 4 digits", "[regression]") {
  const table_row rows[] = {
      {"case-b-planar-12.7.yaml", 0.4663, 0.0218}, {"case-b-planar-25.4.yaml", 0.3952, 0.0185},
      {"case-b-planar-31.8.yaml", 0.3771, 0.0176}, {"case-c-3d-12.7.yaml", 0.4884, 0.0228},
      {"case-c-3d-25.4.yaml", 0.4162, 0.0195},
  };
  for (const auto& row : rows) {
    const auto r = solve_config(row.config);
    INFO(row.config << ": " << r.message << " dv " << r.delta_v_mps << " mp " << r.propellant_kg);
    REQUIRE(r.status == solve_status::converged);
    CHECK(r.checks.all_ok());
    CHECK(round_to(r.delta_v_mps, 4) == Approx(row.delta_v_mps).margin(1e-12));
    // Propellant: the thesis's last digit looks truncated in places (3D "12.7":
    // 0.02285 kg printed as 0.0228), so one unit of that digit is allowed.
    CHECK(std::abs(r.propellant_kg - row.propellant_kg) <= 1e-4);
    CHECK(r.burn_arcs == 4);  // the thesis's Figs. 38 and 43 show four thrust arcs
  }
}

TEST_CASE("Table 7 \"50.9\": converged, and cheaper than the thesis's non-converged 0.3693 m/s", "[regression]") {
  const auto r = solve_config("case-c-3d-50.9.yaml");
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  CHECK(r.checks.all_ok());
  CHECK(r.delta_v_mps < 0.3693);
  // And above the impulsive limit it tends to (thesis Table 6, best scheme 0.3243 m/s,
  // itself above the true impulsive optimum): the continuous-thrust cost stays higher.
  CHECK(r.delta_v_mps > 0.3243);
}

TEST_CASE("Case A (5.1.1): final mass 349.99 kg", "[regression]") {
  const auto r = solve_config("case-a-rephasing-750km.yaml");
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  CHECK(r.checks.all_ok());
  // The thesis quotes 349.990 kg without stating the thrust; the issue asks for 349.99.
  CHECK(round_to(r.final_mass_kg, 2) == Approx(349.99).margin(1e-9));
  // Rounded to 0.01 kg the check above accepts +-50 % of the 0.0094 kg of propellant.
  // Pinned to what the documented thrust (1.0e-4 m/s^2, 35 mN, configs/case-a-...yaml)
  // gives: 0.009446654 kg and 0.20186715 m/s (README, "The thesis's cases"). 1e-6
  // relative: far above the 1e-10 that integration tolerances and Newton's stopping point
  // move delta-v (method.md, step 4), far below any change of the model or the thrust.
  CHECK(r.propellant_kg == Approx(0.009446654162).epsilon(1e-6));
  CHECK(r.delta_v_mps == Approx(0.2018671518).epsilon(1e-6));
  // Two braking arcs (alpha ~ 180 deg) then two accelerating ones (thesis Fig. 31).
  CHECK(r.burn_arcs == 4);
}

TEST_CASE("literal 12.7 mN cases are infeasible, with their minimum thrust", "[regression]") {
  for (const char* name : {"case-b-planar-literal-12.7mN.yaml", "case-c-3d-literal-12.7mN.yaml"}) {
    const auto r = solve_config(name);
    INFO(name << ": " << r.message);
    CHECK(r.status == solve_status::infeasible);
    CHECK(r.min_thrust_N > 0.0127);
    // The minimum thrust lies between the literal 12.7 mN and the label's 35 mN.
    CHECK(r.min_thrust_N < 0.035);
  }
}

TEST_CASE("every shipped config converges from a cold start or is infeasible by design", "[regression]") {
  for (const char* name :
       {"case-a-rephasing-750km.yaml", "case-b-planar-12.7.yaml", "case-b-planar-25.4.yaml", "case-b-planar-31.8.yaml",
        "case-c-3d-12.7.yaml", "case-c-3d-25.4.yaml", "case-c-3d-50.9.yaml", "rephasing-750km.yaml"}) {
    const case_config config = load_case_config(config_path(name));
    const auto r = solve(config.problem, config.solver);  // no guess: cold start
    INFO(name << ": " << r.message);
    CHECK(r.status == solve_status::converged);
    CHECK(r.checks.all_ok());
    CHECK(!r.warm_started);
  }
}
