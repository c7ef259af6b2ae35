// Power as the deputy's input (thrust T = 2 eta_e P / c, thesis eqs. 85-87), the payload
// bookkeeping, and the power-limited bound of solve/power_bound.hpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/constants.hpp"
#include "dynamics/planner_model.hpp"
#include "io/case_config.hpp"
#include "io/json_report.hpp"
#include "io/sweep_table.hpp"
#include "config_rejection.hpp"
#include "random_problems.hpp"
#include "run_roeopt.hpp"
#include "solve/convex_dual.hpp"
#include "solve/power_bound.hpp"
#include "solve/solver.hpp"
#include "test_problems.hpp"

using namespace roeopt;

namespace {

const std::string configs = std::string(ROEOPT_SOURCE_DIR) + "/configs/";

// Case B (configs/case-b-planar-12.7.yaml) with its thrust from a power supply.
const std::string power_yaml =
    "chief:\n"                                   // 1
    "  semi_major_axis_km: 7121\n"               // 2
    "  inclination_deg: 80\n"                    // 3
    "deputy:\n"                                  // 4
    "  mass_kg: 350\n"                           // 5
    "  isp_s: 1500\n"                            // 6
    "  power_W: 300\n"                           // 7
    "  efficiency: 0.6\n"                        // 8
    "  specific_mass_kg_per_W: 0.01\n"           // 9
    "maneuver:\n"                                // 10
    "  revolutions: 2\n"                         // 11
    "  roe_initial_m: [50, -10000, 230, -50]\n"  // 12
    "  roe_final_m: [0, -5000, 150, 0]\n";       // 13

std::string edited(const std::string& from, const std::string& to) { return test::replaced_once(power_yaml, from, to); }

case_config parse(const std::string& text) { return test::parsed_config(text, "power.yaml"); }

void require_rejected(const std::string& text, int line, const std::string& key, const std::string& rule_part) {
  test::require_config_rejected(text, "power.yaml", line, key, rule_part);
}

bool has_key(const std::string& json, const std::string& key) {
  return json.find("\"" + key + "\":") != std::string::npos;
}

}  // namespace

TEST_CASE("power: the thrust is 2 efficiency power / (g0 isp), to rounding", "[unit][power]") {
  const case_config c = parse(power_yaml);
  REQUIRE(c.problem.power);
  CHECK(c.problem.power->power_W == 300);
  CHECK(c.problem.power->efficiency == 0.6);
  CHECK(c.problem.power->specific_mass_kg_per_W == 0.01);
  CHECK(c.problem.power->generator_mass_kg() == Approx(3.0).epsilon(1e-15));
  // 2 * 0.6 * 300 / (1500 * 9.80665) = 0.0244732197... N; a few ulps of the product order.
  const double expected = 360.0 / (1500 * 9.80665);
  CHECK(c.problem.thrust_N == Approx(expected).epsilon(4e-16));
  CHECK(c.problem.exhaust_velocity_mps == 1500 * constants::g0);
  // The resolved YAML keeps the power as written, the derived thrust as a comment, and
  // resolves to the same problem.
  CHECK_THAT(c.resolved_yaml, Catch::Contains("power_W: 300") && Catch::Contains("efficiency: 0.6"));
  const case_config again = config_document::parse(c.resolved_yaml, "resolved.yaml").resolve();
  CHECK(again.problem.thrust_N == c.problem.thrust_N);
  // alpha defaults to 0
  const case_config no_alpha = parse(edited("  specific_mass_kg_per_W: 0.01\n", ""));
  CHECK(no_alpha.problem.power->specific_mass_kg_per_W == 0);
  // No power block: no power supply.
  CHECK_FALSE(load_case_config(configs + "case-b-planar-12.7.yaml").problem.power);
}

TEST_CASE("power: bad input is refused at its key and line", "[unit][power]") {
  // Two given: refused at the later key of the list (thrust_N, thrust_accel_mps2, power_W).
  require_rejected(edited("  power_W: 300\n", "  power_W: 300\n  thrust_N: 0.02\n"), 7, "deputy.power_W",
                   "give exactly one of deputy.thrust_N, deputy.thrust_accel_mps2 and deputy.power_W "
                   "(deputy.thrust_N and deputy.power_W both given)");
  require_rejected(edited("  power_W: 300\n", "  power_W: 300\n  thrust_accel_mps2: 1e-4\n"), 7, "deputy.power_W",
                   "both given");
  require_rejected(edited("efficiency: 0.6", "efficiency: 1.5"), 8, "deputy.efficiency", "must be in (0, 1] (got 1.5)");
  require_rejected(edited("efficiency: 0.6", "efficiency: 0"), 8, "deputy.efficiency", "must be in (0, 1]");
  require_rejected(edited("power_W: 300", "power_W: -300"), 7, "deputy.power_W", "must be positive (got -300)");
  require_rejected(edited("power_W: 300", "power_W: .inf"), 7, "deputy.power_W", "must be finite");
  require_rejected(edited("isp_s: 1500", "isp_s: 0"), 6, "deputy.isp_s", "must be positive");
  require_rejected(edited("  efficiency: 0.6\n", ""), 4, "deputy.efficiency", "missing required key");
  require_rejected(edited("specific_mass_kg_per_W: 0.01", "specific_mass_kg_per_W: -1"), 9,
                   "deputy.specific_mass_kg_per_W", "must be non-negative");
  require_rejected(edited("  power_W: 300\n", "  thrust_N: 0.02\n"), 8, "deputy.efficiency",
                   "only with deputy.power_W");
  require_rejected(edited("  power_W: 300\n", ""), 4, "deputy.thrust_N",
                   "missing: give exactly one of deputy.thrust_N, deputy.thrust_accel_mps2 and deputy.power_W");
  // --set deputy.power_W replaces a given thrust (an exclusive pair), as thrust_N replaces
  // thrust_accel_mps2.
  config_document doc = config_document::load_file(configs + "case-b-planar-12.7.yaml");
  doc.apply_override("deputy.power_W=300");
  doc.apply_override("deputy.efficiency=0.6");
  const case_config c = doc.resolve();
  CHECK(c.problem.thrust_N == Approx(360.0 / (762.6568 * 9.80665)).epsilon(4e-16));
}

TEST_CASE("power: the CLI refuses both a power and a thrust with exit 65", "[cli][power]") {
  const auto dir = test::scratch_dir("power-test");
  const auto config = dir / "both.yaml";
  std::ofstream(config) << edited("  power_W: 300\n", "  power_W: 300\n  thrust_N: 0.02\n");
  const auto r = test::run_roeopt("solve '" + config.string() + "' --json", "power-test");
  CHECK(r.exit_code == 65);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, Catch::Contains("both.yaml:7: key 'deputy.power_W'") && Catch::Contains("both given"));
}

TEST_CASE("power: a solve equals the solve at the derived thrust; the payload adds up", "[numeric][power]") {
  const case_config c = parse(power_yaml);
  const solve_result with_power = solve(c.problem, c.solver);
  transfer_problem plain = c.problem;
  plain.power.reset();
  const solve_result with_thrust = solve(plain, c.solver);
  REQUIRE(with_power.status == solve_status::converged);
  REQUIRE(with_thrust.status == solve_status::converged);
  // The same problem to the solver: the same numbers, bit for bit (no tolerance needed).
  CHECK(with_power.delta_v_mps == with_thrust.delta_v_mps);
  CHECK(with_power.propellant_kg == with_thrust.propellant_kg);
  CHECK(with_power.switch_times_s == with_thrust.switch_times_s);
  CHECK(with_power.dual_bound_mps == with_thrust.dual_bound_mps);
  CHECK(with_power.optimality_gap == with_thrust.optimality_gap);
  CHECK(with_power.checks.all_ok() == with_thrust.checks.all_ok());
  CHECK(with_power.lambda0 == with_thrust.lambda0);
  // The bookkeeping: alpha P = 0.01 * 300 = 3 kg; payload m0 - m_p - alpha P.
  CHECK(with_power.generator_mass_kg == Approx(3.0).epsilon(1e-15));
  CHECK(with_power.payload_kg == Approx(350 - with_power.propellant_kg - 3.0).epsilon(1e-15));
  CHECK(std::isnan(with_thrust.payload_kg));
  CHECK(std::isnan(with_thrust.power_limited_bound_kg));
  // The measured bound of next-wave.md sec. 1 on case B (J* 2.709e-5 m^2/s^3, 9.22 g at
  // 1500 s and 300 W, against ~12.2 g): to the figures quoted.
  CHECK(with_power.min_energy_m2_s3 == Approx(2.709e-5).epsilon(5e-4));
  CHECK(with_power.power_limited_bound_kg == Approx(9.22e-3).epsilon(1e-3));
  CHECK(with_power.propellant_kg > with_power.power_limited_bound_kg);
  CHECK(with_power.propellant_kg == Approx(12.2e-3).epsilon(5e-3));

  // JSON: the power fields only where a power is given.
  const std::string json = to_json(c, with_power);
  for (const char* key : {"thrust_N", "power_W", "efficiency", "generator_mass_kg", "payload_kg",
                          "power_limited_bound_kg", "min_energy_m2_s3"})
    CHECK(has_key(json, key));
  case_config thrust_config = c;
  thrust_config.problem = plain;
  const std::string plain_json = to_json(thrust_config, with_thrust);
  CHECK(has_key(plain_json, "thrust_N"));
  for (const char* key : {"power_W", "efficiency", "generator_mass_kg", "payload_kg", "power_limited_bound_kg"})
    CHECK_FALSE(has_key(plain_json, key));
}

TEST_CASE("power bound: a di change alone over whole revolutions, in closed form", "[unit][power]") {
  // G restricted to di is (T_f / 2) (n a)^-2 I, so J* = 2 (n a)^2 |d di|^2 / T_f, and the
  // minimum-energy control a*(t) = M^T nu has a_N = (2 n a |d| / T_f) cos(theta - phi):
  // its L1 delta-v is (4/pi) n a |d| against the impulsive n a |d| (next-wave.md sec. 1).
  for (double revolutions : {1.0, 3.0}) {
    transfer_problem p = test::thesis_rendezvous(1e-4, true);
    p.duration_s = revolutions * constants::two_pi / p.chief.mean_motion_rad_s;
    p.roe_initial_m.setZero();
    p.roe_final_m << 0, 0, 0, 0, 120, -70;
    // The ROE are a_c times the element differences: |d di| a = change [m], so
    // n a |d di| = n change.
    const double n = p.chief.mean_motion_rad_s;
    const double change = std::hypot(120.0, 70.0);
    const minimum_energy e = minimum_energy_transfer(p);
    REQUIRE(e.ok);
    const double closed = 2 * n * n * change * change / p.duration_s;
    INFO("revolutions " << revolutions << ": J* " << e.energy_m2_s3 << " vs " << closed << ", error bound "
                        << e.error_bound_m2_s3);
    // The quadrature is exact to rounding for this trigonometric integrand; its proven
    // bound is at most 1e-10 J (the refinement's target). 1e-12: a few hundred ulps.
    CHECK(e.energy_m2_s3 == Approx(closed).epsilon(1e-12));
    CHECK(e.error_bound_m2_s3 <= 1e-10 * closed);
    CHECK(e.energy_m2_s3 <= closed * (1 + 1e-14));  // a lower bound
    // The L1 delta-v of a*(t) = M(t)^T nu, by a fine midpoint rule (smooth |cos|: its kinks
    // cost O(h^2); 20000 points a revolution give ~1e-9).
    const auto model = p.planner();
    const int steps = static_cast<int>(20000 * revolutions);
    double l1 = 0;
    for (int k = 0; k < steps; ++k) {
      const double t = (k + 0.5) * p.duration_s / steps;
      l1 += (model->final_influence(t, p.duration_s).transpose() * e.multiplier).norm() * p.duration_s / steps;
    }
    CHECK(l1 == Approx(4 / constants::pi * n * change).epsilon(1e-8));
  }
}

TEST_CASE("power bound: the Gramian's quadrature and its error bound against a fine one, every planner model",
          "[numeric][power]") {
  for (const auto kind : {planner_model_kind::keplerian, planner_model_kind::j2}) {
    for (const bool three_d : {false, true}) {
      transfer_problem p = test::thesis_rendezvous(1e-4, three_d);
      p.model = kind;
      p.chief.inclination_rad = 98 * constants::deg;
      p.chief.eccentricity = 0.001;
      const minimum_energy e = minimum_energy_transfer(p);
      REQUIRE(e.ok);
      // The reference: 2-point Gauss-Legendre composite on 40000 panels, independent of the
      // production's 8-point rule (its error, ~(h^4/4320) max|f''''|, is ~1e-14 relative here).
      const auto model = p.planner();
      const int panels = 40000;
      const double h = p.duration_s / panels;
      mat6 g = mat6::Zero();
      for (int k = 0; k < panels; ++k)
        for (double x : {-1 / std::sqrt(3.0), 1 / std::sqrt(3.0)}) {
          const mat63 m = model->final_influence((k + 0.5 + 0.5 * x) * h, p.duration_s);
          g += 0.5 * h * m * m.transpose();
        }
      const Eigen::Index dim = p.dimension;
      const vec6 d = p.required_change();
      const Eigen::VectorXd nu = g.topLeftCorner(dim, dim).ldlt().solve(d.head(dim));
      const double reference = d.head(dim).dot(nu);
      INFO(to_string(kind) << (three_d ? " 3D" : " planar") << ": J* " << e.energy_m2_s3 << " reference " << reference
                           << " error bound " << e.error_bound_m2_s3);
      // The production value is a lower bound; both agree to the reference's accuracy
      // (1e-9: the reference's truncation plus the solve's rounding, cond(G) ~ 1e5).
      CHECK(e.energy_m2_s3 <= reference * (1 + 1e-9));
      CHECK(e.energy_m2_s3 == Approx(reference).epsilon(1e-9));
      CHECK(e.error_bound_m2_s3 <= 1e-10 * reference);
      CHECK(e.gramian.topLeftCorner(dim, dim).isApprox(g.topLeftCorner(dim, dim), 1e-9));
    }
  }
}

TEST_CASE("power bound: never above the propellant, on the thesis cases and 200 random problems",
          "[crosscheck][power]") {
  // The thesis cases at their thrust, with the power that gives it at a random efficiency.
  std::mt19937 rng(20);
  std::uniform_real_distribution<double> uniform(0, 1);
  for (const char* name :
       {"case-a-rephasing-750km.yaml", "case-b-planar-12.7.yaml", "case-b-planar-25.4.yaml", "case-b-planar-31.8.yaml",
        "case-c-3d-12.7.yaml", "case-c-3d-25.4.yaml", "case-c-3d-50.9.yaml"}) {
    case_config c = load_case_config(configs + name);
    power_supply power;
    power.efficiency = 0.3 + 0.7 * uniform(rng);
    power.power_W = c.problem.thrust_N * c.problem.exhaust_velocity_mps / (2 * power.efficiency);
    c.problem.power = power;
    const solve_result r = solve(c.problem, c.solver);
    INFO(name << ": propellant " << r.propellant_kg << " bound " << r.power_limited_bound_kg);
    REQUIRE(r.status == solve_status::converged);
    CHECK(r.power_limited_bound_kg > 0);
    CHECK(r.power_limited_bound_kg <= r.propellant_kg);
  }
  // Random problems (tests/random_problems.hpp) at a random power: the thrust 1.05 to 30
  // times the minimum, the efficiency 0.3 to 1.
  int converged = 0;
  for (int k = 0; k < 200; ++k) {
    test::random_problem drawn = test::draw_random_problem(rng, 1.45);
    transfer_problem& p = drawn.problem;
    const double min_thrust_N =
        convex_companion(p, solver_options{}.dual_quadrature_nodes_per_rev).minimum_thrust().thrust_N;
    REQUIRE(min_thrust_N > 0);
    power_supply power;
    power.efficiency = 0.3 + 0.7 * uniform(rng);
    power.power_W = drawn.thrust_ratio * min_thrust_N * p.exhaust_velocity_mps / (2 * power.efficiency);
    p.power = power;
    p.thrust_N = power.thrust_N(p.exhaust_velocity_mps);
    const solve_result r = solve(p, solver_options{});
    INFO("problem " << k << ": " << r.message << ", propellant " << r.propellant_kg << " bound "
                    << r.power_limited_bound_kg);
    CHECK(r.status != solve_status::infeasible);
    CHECK(r.power_limited_bound_kg > 0);
    if (r.status != solve_status::converged) continue;
    ++converged;
    CHECK(r.power_limited_bound_kg <= r.propellant_kg);
  }
  CHECK(converged >= 198);  // the random bench: 400 of 400 converge (README, Performance)
}

TEST_CASE("power bound: a propellant below the bound fails the solve", "[numeric][power]") {
  const case_config c = parse(power_yaml);
  solve_result r = solve(c.problem, c.solver);
  REQUIRE(r.status == solve_status::converged);
  // The answer as solved passes the check again (apply_power_supply is what solve() ran).
  solve_result again = r;
  apply_power_supply(c.problem, again);
  CHECK(again.status == solve_status::converged);
  // A tampered answer: its propellant just below the bound.
  solve_result tampered = r;
  tampered.propellant_kg = 0.999 * r.power_limited_bound_kg;
  apply_power_supply(c.problem, tampered);
  CHECK(tampered.status == solve_status::failed);
  CHECK(tampered.termination == termination_type::verification_failed);
  CHECK_THAT(tampered.message, Catch::Contains("below the power-limited bound"));
  REQUIRE_FALSE(tampered.warnings.empty());
  CHECK_THAT(tampered.warnings.back(), Catch::Contains("a defect"));
  // Just above it (by more than the allowances): accepted.
  solve_result above = r;
  above.propellant_kg = 1.001 * r.power_limited_bound_kg;
  apply_power_supply(c.problem, above);
  CHECK(above.status == solve_status::converged);
}

TEST_CASE("power: power, Isp and efficiency sweep as axes, the thrust derived per point", "[cli][power]") {
  const auto dir = test::scratch_dir("power-test");
  std::ofstream(dir / "axes.yaml") << "base: " << configs << "power-case-b.yaml\naxes:\n"
                                   << "  - name: deputy.efficiency\n    values: [0.5, 1.0]\n"
                                   << "  - name: deputy.power_W\n    values: [200, 400]\n"
                                   << "  - name: deputy.isp_s\n    values: [1000, 2000]\n";
  const auto table_path = dir / "axes.h5";
  const auto run = test::run_roeopt(
      "sweep '" + (dir / "axes.yaml").string() + "' --out '" + table_path.string() + "' --progress none --threads 1",
      "power-test");
  REQUIRE(run.exit_code == 0);
  const sweep_table table = read_table(table_path.string());
  REQUIRE(table.rows.size() == 8);
  for (const auto& row : table.rows) {
    const auto i = static_cast<std::size_t>(row.point_id);
    const double efficiency = i / 4 == 0 ? 0.5 : 1.0, power = (i / 2) % 2 == 0 ? 200 : 400,
                 isp = i % 2 == 0 ? 1000 : 2000;
    INFO("point " << i << ": " << efficiency << ", " << power << " W, " << isp << " s");
    REQUIRE(row.thrust_N);
    CHECK(*row.thrust_N == Approx(2 * efficiency * power / (isp * constants::g0)).epsilon(1e-15));
    REQUIRE(row.isp_s);
    CHECK(*row.isp_s == Approx(isp).epsilon(1e-15));
    if (row.status != sweep::point_status::converged) continue;
    REQUIRE(row.payload_kg);
    CHECK(*row.payload_kg == Approx(350 - *row.propellant_kg - 0.01 * power).epsilon(1e-15));
  }
}
