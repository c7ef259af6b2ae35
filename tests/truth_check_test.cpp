// Answers flown in real dynamics and the closed loop (model.md sec. 9-10):
// refinement lands the thesis cases, J2 plans pass every optimality check and land
// without refinement, and the config/CLI contracts of `model` and `truth`.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "config_rejection.hpp"
#include "io/case_config.hpp"
#include "solve/truth_check.hpp"

using namespace roeopt;

namespace {

std::string config_path(const std::string& name) { return std::string(ROEOPT_SOURCE_DIR) + "/configs/" + name; }

case_config load(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return load_case_config(config_path(name), overrides);
}

truth_options refine_in(truth_model model) {
  truth_options t;
  t.enabled = true;
  t.model = model;
  t.refine = true;
  t.tolerance_m = 0.01;  // the 1 cm
  return t;
}

}  // namespace

TEST_CASE("refinement lands cases B and C and an e = 0.01 chief below 1 cm in both truths", "[numeric][truth]") {
  struct item {
    const char* config;
    std::vector<std::string> overrides;
  };
  const item items[] = {
      {"case-b-planar-12.7.yaml", {}},
      {"case-c-3d-12.7.yaml", {}},
      {"case-c-3d-12.7.yaml", {"chief.eccentricity=0.01"}},
  };
  for (const auto& it : items) {
    const case_config c = load(it.config, it.overrides);
    for (truth_model model : {truth_model::two_body, truth_model::j2}) {
      const solve_result plain = solve_with_truth(c.problem, c.solver, c.guess, [&] {
        truth_options t = refine_in(model);
        t.refine = false;
        return t;
      }());
      const solve_result r = solve_with_truth(c.problem, c.solver, c.guess, refine_in(model));
      REQUIRE(plain.truth);
      REQUIRE(r.truth);
      INFO(it.config << (it.overrides.empty() ? "" : " " + it.overrides[0]) << " in " << to_string(model)
                     << ": first miss " << plain.truth->terminal_error_m << " m, refined " << r.truth->terminal_error_m
                     << " m in " << r.truth->refine_iterations << " rounds, dv change " << r.truth->delta_v_change_mps
                     << " m/s; " << r.message);
      CHECK(r.status == solve_status::converged);
      CHECK(r.checks.all_ok());
      CHECK(r.truth->flown);
      CHECK(r.truth->terminal_error_m <= 0.01);
      // The unrefined plan misses by more than the tolerance (else the test shows nothing).
      CHECK(plain.truth->terminal_error_m > 0.01);
      CHECK(r.truth->refine_iterations >= 1);
      // The reported delta-v change is the refined plan's minus the first plan's.
      CHECK(r.truth->delta_v_change_mps == Approx(r.delta_v_mps - plain.delta_v_mps).margin(1e-12));
      // The planner's own terminal error is against its shifted target, so tiny.
      CHECK(r.terminal_error_m < 1e-3);
      // The shift applied is about minus the first miss.
      CHECK((r.truth->target_shift_m + plain.truth->terminal_error_vector_m)
                .head(c.problem.dimension)
                .lpNorm<Eigen::Infinity>() < 0.5 * plain.truth->terminal_error_m + 0.01);
    }
  }
}

TEST_CASE("J2 planning: case C passes every PMP check and lands in J2 truth without refinement", "[numeric][truth]") {
  // 2 revolutions at the thesis's "12.7" thrust, and 15 revolutions at a thrust of a few
  // times that transfer's minimum (35 mN would make 15-revolution burns a few seconds long).
  struct span {
    double revolutions;
    const char* thrust;
  };
  for (const span s : {span{2, "deputy.thrust_accel_mps2=1.0e-4"}, span{15, "deputy.thrust_accel_mps2=2.0e-5"}}) {
    const std::string revs = "maneuver.revolutions=" + std::to_string(static_cast<int>(s.revolutions));
    const case_config kep = load("case-c-3d-12.7.yaml", {revs, s.thrust});
    const case_config j2 = load("case-c-3d-12.7.yaml", {revs, s.thrust, "model=j2"});
    REQUIRE(j2.problem.model == planner_model_kind::j2);
    truth_options flight;
    flight.enabled = true;
    flight.model = truth_model::j2;
    const solve_result kr = solve_with_truth(kep.problem, kep.solver, kep.guess, flight);
    const solve_result jr = solve_with_truth(j2.problem, j2.solver, j2.guess, flight);
    INFO(s.revolutions << " rev: Keplerian plan " << kr.delta_v_mps << " m/s misses " << kr.truth->terminal_error_m
                       << " m; J2 plan " << jr.delta_v_mps << " m/s misses " << jr.truth->terminal_error_m << " m; "
                       << jr.message);
    REQUIRE(jr.status == solve_status::converged);
    CHECK(jr.checks.all_ok());  // every PMP check of a Keplerian solution
    CHECK(jr.optimality_gap < 1e-3);
    REQUIRE(kr.truth);
    REQUIRE(jr.truth);
    CHECK(jr.truth->terminal_error_m < 1.0);  // "well under 1 m"
    CHECK(kr.truth->terminal_error_m > 1.0);  // the Keplerian design misses by metres
  }
}

TEST_CASE("model and truth keys: decoded, resolved, and bad values rejected naming the key", "[unit][truth]") {
  const case_config c = load("case-c-3d-12.7.yaml", {"model=j2", "truth.model=j2", "truth.refine=true"});
  CHECK(c.problem.model == planner_model_kind::j2);
  CHECK(c.truth.enabled);
  CHECK(c.truth.model == truth_model::j2);
  CHECK(c.truth.refine);
  CHECK(c.truth.tolerance_m == 0.01);
  CHECK(c.resolved_yaml.find("model: j2") != std::string::npos);
  // The resolved config re-parses to the same case.
  const case_config again = config_document::parse(c.resolved_yaml, "resolved").resolve();
  CHECK(again.problem.model == planner_model_kind::j2);
  CHECK(again.truth.enabled);
  CHECK(again.truth.refine);
  auto rejected = [](const std::vector<std::string>& overrides, const std::string& key, const std::string& rule) {
    test::require_overrides_rejected(config_path("case-c-3d-12.7.yaml"), overrides, key, rule);
  };
  rejected({"model=j3"}, "model", "must be keplerian, j2 or eccentric");
  rejected({"truth.model=n-body"}, "truth.model", "must be two-body or j2");
  rejected({"truth.model=j2", "truth.tolerance_m=-1"}, "truth.tolerance_m", "must be positive");
  rejected({"truth.model=j2", "truth.refine=maybe"}, "truth.refine", "must be true or false");
  rejected({"chief.eccentricity=1.0"}, "chief.eccentricity", "must be in [0, 1)");
  // The equatorial chief: a 3D truth flight is refused with the reason, never NaN.
  rejected({"chief.inclination_deg=0", "truth.model=two-body"}, "truth", "equatorial chief");
  rejected({"chief.inclination_deg=0", "model=j2"}, "chief.inclination_deg", "equatorial chief");
  rejected({"chief.inclination_deg=63.4349488", "model=j2"}, "chief.inclination_deg", "critical inclination");
}

TEST_CASE("an equatorial planar case flies; a truth orbit into the Earth is a failed flight", "[numeric][truth]") {
  // Planar on an equatorial chief: no out-of-plane ROE, nothing singular.
  const case_config planar = load("case-b-planar-12.7.yaml", {"chief.inclination_deg=0", "truth.model=two-body"});
  const solve_result r = solve_with_truth(planar.problem, planar.solver, planar.guess, planar.truth);
  REQUIRE(r.truth);
  CHECK(r.truth->flown);
  CHECK(std::isfinite(r.truth->terminal_error_m));
  // A chief whose perigee grazes the Earth (a(1-e) just above R_E) is accepted by the
  // planner; a deputy 200 km lower on the free drift (no thrust: Xf = Phi(tf) X0, with
  // -1.5 n tf = -6 pi over two revolutions) reaches the surface in truth.
  const case_config low =
      load("case-b-planar-12.7.yaml",
           {"chief.semi_major_axis_km=6600", "chief.eccentricity=0.0335", "maneuver.roe_initial_m=[-200000,0,0,0]",
            "maneuver.roe_final_m=[-200000,3769911.1843077517,0,0]", "truth.model=two-body"});
  const solve_result crash = solve_with_truth(low.problem, low.solver, low.guess, low.truth);
  REQUIRE(crash.truth);
  CHECK_FALSE(crash.truth->flown);
  CHECK(crash.truth->message.find("Earth") != std::string::npos);
  CHECK(crash.status == solve_status::failed);
  CHECK(crash.message.find("the truth flight failed") != std::string::npos);
}
