// The duty cycle's infeasibility proof from where it lets the thrust act
// (solve/duty_bound.hpp): it proves case C 12.7 under {5880, 2400} infeasible, it does
// not refuse the duty plans that converge (their own burns keep every cell's budget and
// deliver nu^T d within h(nu)), and its proven upper bound of h is above a fine
// quadrature of h, and close to it, for the three planner models.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/constants.hpp"
#include "io/case_config.hpp"
#include "solve/burn_constraints.hpp"
#include "solve/duty_bound.hpp"

using namespace roeopt;

namespace {

case_config load(const std::string& name, const std::vector<std::string>& overrides) {
  return load_case_config(std::string(ROEOPT_SOURCE_DIR) + "/configs/" + name, overrides);
}

const char* const long_windows = "operations.duty_cycle={window_s: 5880, max_on_s: 2400}";
const char* const short_windows = "operations.duty_cycle={window_s: 3000, max_on_s: 600}";

// The lightest mass any plan reaches under the duty cycle alone: m0 less the propellant
// of the whole-transfer bound (floor(tf / W) whole windows at max_on_s plus the rest).
double lightest_mass_kg(const case_config& c) {
  const double tf = c.problem.duration_s, w = c.operations.duty_cycle->window_s;
  const double whole = std::floor(tf / w);
  const double on =
      whole * c.operations.duty_cycle->max_on_s + std::min(c.operations.duty_cycle->max_on_s, tf - whole * w);
  return c.problem.mass_kg - c.problem.thrust_N / c.problem.exhaust_velocity_mps * std::min(on, tf);
}

// The burn time of `burns` inside [a, b].
double burn_inside(const std::vector<std::array<double, 2>>& burns, double a, double b) {
  double on = 0;
  for (const auto& u : burns) on += std::max(0.0, std::min(u[1], b) - std::max(u[0], a));
  return on;
}

// a times the integral of |M(t)^T nu| over the burns (midpoint, 4096 nodes a
// revolution): what the plan's thrust can deliver along nu at most.
double delivered_along(const transfer_problem& p, const std::vector<std::array<double, 2>>& burns, const vec6& nu,
                       double accel) {
  const auto model = p.planner();
  const double step = (2 * M_PI / model->mean_motion()) / 4096;
  double sum = 0;
  for (const auto& u : burns) {
    const int n = std::max(1, static_cast<int>(std::ceil((u[1] - u[0]) / step)));
    const double h = (u[1] - u[0]) / n;
    for (int i = 0; i < n; ++i)
      sum += h * (model->final_influence(u[0] + (i + 0.5) * h, p.duration_s).transpose() * nu).norm();
  }
  return accel * sum;
}

}  // namespace

TEST_CASE("duty cells cover the transfer in pieces no longer than the window", "[operations][duty_bound]") {
  // Two revolutions of case C (11960.6 s) in windows of 5880 s: offsets at the start, a
  // little and far in, and a second short of a whole window. None puts a cut within the
  // sliver (1e-9 tf) of tf, so every cell is at most w, to the cuts' rounding (1e-9 s is
  // ~500 ulps of tf).
  const double tf = 11960.6, w = 5880;
  for (double offset : {0.0, 200.6, 1000.0, 5879.0}) {
    const auto cells = duty_cells(tf, w, offset);
    REQUIRE(!cells.empty());
    CHECK(cells.front()[0] == 0.0);
    CHECK(cells.back()[1] == tf);
    for (std::size_t k = 0; k < cells.size(); ++k) {
      CHECK(cells[k][1] > cells[k][0]);
      CHECK(cells[k][1] - cells[k][0] <= w + 1e-9);
      if (k + 1 < cells.size()) CHECK(cells[k][1] == cells[k + 1][0]);
    }
    if (offset > 0) CHECK(cells[1][0] == offset);
  }
  CHECK(duty_cells(tf, tf + 1, 0.0).size() == 1);
}

TEST_CASE("duty bound: a last cell longer than the window by the sliver gets it in its budget",
          "[operations][duty_bound]") {
  // Windows of (tf - delta) / 4, delta = 0.5e-9 tf: the fourth cut falls within the
  // dropped sliver (1e-9 tf) of tf, so the last cell is the window plus delta'. With a
  // budget K0 = 1e-4 s, far below one node's weight (tf / 512 ~ 23 s), each cell's top-K
  // integral is its budget times its largest node value, so h(K0) = a sum_k (K0 + e_k) m_k
  // with e_k = delta' on the last cell alone, and 2 h(K0) - h(2 K0) = a delta' m_last: zero
  // unless the excess is in the budget. To 1e-9 relative: delta' is ~6e-6 s, 1.5 % of the
  // sum, and the sums round at 1e-16 of it.
  const case_config c = load("case-c-3d-12.7.yaml", {});
  const transfer_problem& p = c.problem;
  const double tf = p.duration_s;
  const double delta = 0.5e-9 * tf;
  duty_cycle_limit once{(tf - delta) / 4, 1e-4}, twice{(tf - delta) / 4, 2e-4};
  const auto cells = duty_cells(tf, once.window_s, 0.0);
  REQUIRE(cells.size() == 4);
  const double excess = (cells.back()[1] - cells.back()[0]) - once.window_s;
  CHECK(excess > 0);
  CHECK(excess <= 1e-9 * tf);
  const vec6 nu = (vec6() << 0.3, -1.0, 0.5, 0.2, -0.4, 0.7).finished() * 1e-3;
  const double accel = 1e-4;
  constexpr int nodes_per_rev = 256;
  const double h_once = duty_support_estimate(p, once, 0.0, nu, accel, nodes_per_rev);
  const double h_twice = duty_support_estimate(p, twice, 0.0, nu, accel, nodes_per_rev);
  // m_last: the largest |M^T nu| at the last cell's midpoint nodes (duty_support_estimate's).
  const auto model = p.planner();
  const double rev = constants::two_pi / model->mean_motion();
  const double start = cells.back()[0], length = cells.back()[1] - start;
  const int count = static_cast<int>(std::ceil(length * nodes_per_rev / rev));
  double m_last = 0;
  for (int i = 0; i < count; ++i)
    m_last = std::max(m_last, (model->final_influence(start + (i + 0.5) * length / count, tf).transpose() * nu).norm());
  CHECK(2 * h_once - h_twice == Approx(accel * excess * m_last).epsilon(1e-9));
  // The proven bound uses the same budgets: it rises by the same excess (to the line's
  // difference from the nodes' values, well inside 10 %), and stays a bound.
  const double u_once = duty_support_upper_bound(p, once, 0.0, nu, accel);
  const double u_twice = duty_support_upper_bound(p, twice, 0.0, nu, accel);
  CHECK(u_once >= h_once);
  CHECK(2 * u_once - u_twice == Approx(accel * excess * m_last).epsilon(0.1));
}

TEST_CASE("duty bound: case C 12.7 under {5880, 2400} is proven infeasible", "[operations][duty_bound]") {
  const case_config c = load("case-c-3d-12.7.yaml", {long_windows});
  // The bound over the whole transfer allows it (5000.6 s of burn against the 4883.5 s
  // the dual bound needs), so only the cells' positions can prove it.
  const duty_infeasibility proof = duty_cycle_infeasibility(c.problem, *c.operations.duty_cycle, lightest_mass_kg(c));
  INFO(describe(proof, *c.operations.duty_cycle));
  REQUIRE(proof.proven);
  CHECK(proof.offset_s == 0.0);
  REQUIRE(proof.cells_s.size() == 3);
  // Measured: bound 0.265182 m/s against a target of 0.265280 (ratio 0.99963), no plan
  // within 0.257 m of the target: far above the 1e-3 m a converged plan may miss by.
  CHECK(proof.reach_bound_mps / proof.target_mps < 0.9997);
  CHECK(proof.margin_m > 0.1);
  // The bound above its own estimate, by less than a tenth of the margin (the proof does
  // not rest on the curvature term's slack).
  CHECK(proof.reach_bound_mps >= proof.reach_estimate_mps);
  CHECK(proof.reach_bound_mps - proof.reach_estimate_mps < 0.1 * (proof.target_mps - proof.reach_bound_mps));

  // nu minimises h / nu^T d (convex: the smoothed Newton's answer is the minimum): moving
  // it by 1e-2 of its norm along any coordinate (off d) raises the ratio on the same nodes.
  const auto ratio_at = [&](const vec6& nu) {
    return duty_support_estimate(c.problem, *c.operations.duty_cycle, proof.offset_s, nu, proof.accel_mps2, 256) /
           nu.dot(c.problem.required_change());
  };
  const double best = ratio_at(proof.nu);
  for (int i = 0; i < 6; ++i)
    for (double sign : {-1.0, 1.0}) {
      vec6 moved = proof.nu;
      moved(i) += sign * 1e-2 * proof.nu.norm();
      INFO("coordinate " << i << " moved by " << sign << " 1e-2 |nu|: ratio " << ratio_at(moved) << " against "
                         << best);
      CHECK(ratio_at(moved) > best);
    }

  const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
  INFO(r.message);
  CHECK(r.status == solve_status::infeasible);
  CHECK(r.termination == termination_type::infeasible);
  CHECK(r.message.find("no plan comes within") != std::string::npos);
  REQUIRE(r.operations);
  CHECK(r.operations->duty_reach_bound_mps == proof.reach_bound_mps);
  CHECK(r.operations->duty_target_mps == proof.target_mps);
}

TEST_CASE("duty bound: converged duty plans keep every cell's budget and are not refused", "[operations][duty_bound]") {
  // Every duty pair of scripts/bench-operations.sh but the three proven infeasible.
  const std::vector<std::pair<const char*, const char*>> pairs = {
      {"case-b-planar-12.7.yaml", long_windows},     {"case-b-planar-25.4.yaml", long_windows},
      {"case-b-planar-25.4.yaml", short_windows},    {"case-b-planar-31.8.yaml", long_windows},
      {"case-b-planar-31.8.yaml", short_windows},    {"case-c-3d-25.4.yaml", long_windows},
      {"case-c-3d-25.4.yaml", short_windows},        {"case-c-3d-50.9.yaml", long_windows},
      {"case-c-3d-50.9.yaml", short_windows},        {"case-a-rephasing-750km.yaml", long_windows},
      {"case-a-rephasing-750km.yaml", short_windows}};
  for (const auto& [name, limit] : pairs) {
    INFO(name << " " << limit);
    const case_config c = load(name, {limit});
    const duty_cycle_limit& duty = *c.operations.duty_cycle;
    const solve_result r = solve_operational(c.problem, c.solver, std::nullopt, c.operations);
    REQUIRE(r.status == solve_status::converged);
    const double tf = c.problem.duration_s;
    const auto burns = burn_intervals_s(r, tf);
    // The plan's own burn in every cell of every partition the proof uses is within the
    // cell's budget (to the 1e-6 s the switches are solved to).
    for (int k = 0; k <= 16; ++k) {
      const double offset = k < 16 ? duty.window_s * k / 16 : std::fmod(tf, duty.window_s);
      for (const auto& cell : duty_cells(tf, duty.window_s, offset))
        CHECK(burn_inside(burns, cell[0], cell[1]) <= std::min(duty.max_on_s, cell[1] - cell[0]) + 1e-6);
    }
    const duty_infeasibility proof = duty_cycle_infeasibility(c.problem, duty, lightest_mass_kg(c));
    INFO(describe(proof, duty));
    // Measured: the bound 1.030 (case B 12.7 under {5880, 2400}) to 4.0 times the target.
    CHECK_FALSE(proof.proven);
    REQUIRE(std::isfinite(proof.reach_bound_mps));
    // Weak duality on the plan itself: what it delivers along nu (its change d, to its
    // terminal error) is at most what its burns can deliver along nu, which is at most
    // the support on the cells, which the proven bound is above.
    const double delivered = delivered_along(c.problem, burns, proof.nu, proof.accel_mps2);
    const double estimate = duty_support_estimate(c.problem, duty, proof.offset_s, proof.nu, proof.accel_mps2, 4096);
    // The terminal error's share of nu^T d: |nu| sqrt(6) 1e-3 m; the midpoint rule's
    // error on 4096 nodes a revolution: (2 pi / 4096)^2 / 24 ~ 1e-7 relative.
    CHECK(proof.target_mps <= delivered + proof.nu.norm() * std::sqrt(6.0) * 1e-3 + 1e-6 * delivered);
    CHECK(delivered <= estimate * (1 + 1e-6));
    CHECK(estimate <= proof.reach_bound_mps);
  }
}

TEST_CASE("duty bound: the proven bound of h is above a fine quadrature and close to it", "[operations][duty_bound]") {
  // Keplerian 3D, planar, J2 and the eccentric plant, each with its own nu.
  // within: how far above the fine value the bound may be. Measured: 1.6e-6 to 4.6e-6
  // on the circular plants (the curvature term P h^2 / 8 and the line between nodes on
  // panels of 1/1024 revolution, two orders below the failing pair's margin of 3.7e-4),
  // 8.2e-5 on the eccentric plant at e = 0.05, whose curvature bound is looser.
  struct setting {
    const char* config;
    std::vector<std::string> overrides;
    double within;
  };
  const std::vector<setting> settings = {
      {"case-c-3d-12.7.yaml", {long_windows}, 1e-5},
      {"case-b-planar-25.4.yaml", {short_windows}, 1e-5},
      {"case-c-3d-25.4.yaml", {short_windows, "model=j2"}, 1e-5},
      {"case-c-3d-25.4.yaml", {short_windows, "model=eccentric", "chief.eccentricity=0.05"}, 2e-4},
  };
  for (const auto& s : settings) {
    INFO(s.config << " " << s.overrides.back());
    const case_config c = load(s.config, s.overrides);
    const duty_cycle_limit& duty = *c.operations.duty_cycle;
    const duty_infeasibility proof = duty_cycle_infeasibility(c.problem, duty, lightest_mass_kg(c));
    REQUIRE(std::isfinite(proof.reach_bound_mps));
    for (double offset : {proof.offset_s, 0.3 * duty.window_s}) {
      // 65536 nodes a revolution: the midpoint rule's error ~(2 pi / 65536)^2 / 24, 4e-10
      // relative, and the top-K's cut at one node ~1e-5 s of the budget.
      const double fine = duty_support_estimate(c.problem, duty, offset, proof.nu, proof.accel_mps2, 65536);
      const double bound = duty_support_upper_bound(c.problem, duty, offset, proof.nu, proof.accel_mps2);
      CHECK(bound >= fine);
      CHECK(bound <= fine * (1 + s.within));
      // On coarse panels (1/32 revolution) the curvature term dominates (1.5e-3 to 7.9e-2
      // above): still a bound.
      const double coarse = duty_support_upper_bound(c.problem, duty, offset, proof.nu, proof.accel_mps2, 32);
      CHECK(coarse >= fine);
    }
  }
}
