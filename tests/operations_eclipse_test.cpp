// Burn constraints together with the chief's shadow (solve/burn_constraints.hpp): the
// limits apply to the burns as the shadow cuts them; an unconstrained optimum that meets
// them so is kept; a plan whose shadow lies in coasts is solved by the active set as
// without it; a limit binding on a burn the shadow cuts is a failed solve saying so; and
// the deputy's own shadow is refused with the config.
#include <catch2/catch.hpp>

#include <cmath>

#include "io/case_config.hpp"
#include "solve/burn_constraints.hpp"

using namespace roeopt;

namespace {

case_config load(const std::string& name, const std::vector<std::string>& overrides) {
  return load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/" + name, overrides);
}

double longest(const std::vector<std::array<double, 2>>& burns) {
  double out = 0;
  for (const auto& b : burns) out = std::max(out, b[1] - b[0]);
  return out;
}

}  // namespace

TEST_CASE("operations with an eclipse: the limits apply to the burns the shadow cuts", "[operations][eclipse]") {
  // Case B 12.7 at i = 98 deg, RAAN 0, the March equinox: 35 % of the transfer in the
  // shadow. Its optimum's third burn (a positive S over [7099, 10269] s) is cut by the
  // umbra into 815 s and 249 s; the longest burn flown is 1478.5 s.
  const case_config plain = load("eclipse-case-b-98deg.yaml", {});
  const solve_result unconstrained = solve(plain.problem, plain.solver);
  REQUIRE(unconstrained.status == solve_status::converged);
  const double tf = plain.problem.duration_s;
  const auto flown = burn_intervals_s(unconstrained, tf, plain.problem.availability.get());
  REQUIRE(longest(flown) < 1500);
  REQUIRE(longest(burn_intervals_s(unconstrained, tf)) > 3000);  // the arcs of S > 0, uncut

  SECTION("max_burn_s 1500: met by the burns flown, so the optimum is kept") {
    const case_config c = load("eclipse-case-b-98deg.yaml", {"operations.max_burn_s=1500"});
    const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    INFO(r.message);
    REQUIRE(r.status == solve_status::converged);
    REQUIRE(r.operations);
    CHECK(r.operations->unconstrained_flyable);
    CHECK(r.operations->penalty_mps == 0);
    CHECK(r.delta_v_mps == unconstrained.delta_v_mps);
    CHECK(longest(burn_intervals_s(r, tf, c.problem.availability.get())) <= 1500);
  }
  SECTION("min_burn_s 300: the 249-s burn after the umbra binds, which is not solved") {
    const case_config c = load("eclipse-case-b-98deg.yaml", {"operations.min_burn_s=300"});
    const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    CHECK(r.status == solve_status::failed);
    CHECK_THAT(r.message, Catch::Contains("as the shadow cuts them"));
    REQUIRE(r.operations);
    CHECK_FALSE(r.operations->solved);
  }
}

TEST_CASE("operations with an eclipse in coasts: solved as without it", "[operations][eclipse]") {
  // At RAAN 64 the shadow is a penumbra of 163 s and 210 s ([3172, 3335] and [9129, 9339]
  // s), both in coasts of case B 12.7's plan under 2400 s in any 5880 s: the plan, its
  // held window and its penalty are those of the shadow-free case (0.012427 m/s).
  const char* duty = "operations.duty_cycle={window_s: 5880, max_on_s: 2400}";
  const case_config c = load("eclipse-case-b-98deg.yaml", {"chief.raan_deg=64", duty});
  REQUIRE(c.problem.thrust_restricted());
  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  INFO(r.message);
  REQUIRE(r.status == solve_status::converged);
  REQUIRE(r.operations);
  CHECK(r.operations->solved);
  const case_config free = load("case-b-planar-12.7.yaml", {duty});
  const solve_result f = solve_operational(free.problem, free.solver, std::nullopt, free.operations);
  REQUIRE(f.status == solve_status::converged);
  // The same plan (i = 98 deg against the thesis's 80: a planar problem's B does not see
  // the inclination), to the solves' agreement of 1e-9 in delta-v.
  CHECK(r.operations->penalty_mps == Approx(f.operations->penalty_mps).margin(1e-9));
  CHECK(r.delta_v_mps == Approx(f.delta_v_mps).margin(1e-9));
  // Every burn in full thrust: what the active set assumes.
  const auto burns = burn_intervals_s(r, c.problem.duration_s, c.problem.availability.get());
  for (const auto& b : burns) CHECK(c.problem.availability->integral(b[0], b[1]) == Approx(b[1] - b[0]).epsilon(1e-12));
  CHECK(max_window_on_time_s(burns, 5880, c.problem.duration_s) <= 2400 + 1e-6);
}

TEST_CASE("operations with the deputy's own shadow are refused", "[operations][eclipse]") {
  try {
    load("eclipse-case-b-98deg.yaml", {"eclipse.shadow_of=deputy", "operations.min_burn_s=60"});
    FAIL("accepted");
  } catch (const config_error& e) {
    CHECK(e.key() == "operations");
    CHECK_THAT(e.rule(), Catch::Contains("deputy's own shadow"));
  }
}
