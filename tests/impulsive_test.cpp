// The impulsive optimum and fixed impulse schemes (model.md sec. 6, last paragraph).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include "core/constants.hpp"
#include "dynamics/keplerian_model.hpp"
#include "io/case_config.hpp"
#include "run_roeopt.hpp"
#include "solve/impulsive.hpp"

using namespace roeopt;

namespace {

// Thesis case B (thesis-cases.md): chief a = 7121 km, theta0 = 0, two revolutions.
transfer_problem case_b(int dimension = 4) {
  transfer_problem p;
  p.chief = chief_orbit::from_semi_major_axis(7121e3, 0.0);
  p.mass_kg = 350;
  p.thrust_N = 0.035;
  p.exhaust_velocity_mps = 762.6568 * constants::g0;
  p.duration_s = 2.0 * constants::two_pi / p.chief.mean_motion_rad_s;
  p.dimension = dimension;
  p.roe_initial_m << 50, -10000, 230, -50, 0, 0;
  p.roe_final_m << 0, -5000, 150, 0, 0, 0;
  return p;
}

// Thesis case C: case B plus a_c ddi = 90 m at Psi = 1 deg.
transfer_problem case_c() {
  transfer_problem p = case_b(6);
  p.roe_final_m << 0, -5000, 150, 0, 89.986, 1.571;
  return p;
}

// Thesis Table 4 gives the Schema 1 impulses as the chief's argument of latitude u
// from theta0 = 0: t = u / n.
std::vector<double> schema1_times(const transfer_problem& p) {
  const double n = p.chief.mean_motion_rad_s;
  return {0.0 / n, 8.855 / n, 12.557 / n};
}

// sum_k M(t_k) dv_k - d, with M from the dynamics layer (independent of the solver's
// own scaled closed form).
vec6 end_point_error(const transfer_problem& p, const impulsive_result& r) {
  const keplerian_model model(p.chief);
  vec6 x = -p.required_change();
  for (const auto& imp : r.impulses) x += model.final_influence(imp.time_s, p.duration_s) * imp.dv_rtn_mps;
  return x;
}

double max_primer_on_grid(const transfer_problem& p, const vec6& nu, int samples) {
  double v = 0;
  for (int i = 0; i <= samples; ++i) v = std::max(v, impulsive_primer_norm(p, nu, p.duration_s * i / samples));
  return v;
}

// Every optimality condition of the result, checked against the dynamics layer.
void check_optimality(const transfer_problem& p, const impulsive_result& r) {
  REQUIRE(r.status == impulsive_status::converged);
  // Strong duality of the impulsive problem: primal = dual at the optimum; both are
  // sums of O(0.3) m/s terms computed in double precision.
  CHECK(std::abs(r.delta_v_mps - r.dual_bound_mps) <= 1e-8 * r.delta_v_mps);
  CHECK(r.dual_bound_mps == Approx(p.required_change().dot(r.nu)).epsilon(1e-12));
  // The impulses reach Xf: metres-scale d, machine-precision linear algebra.
  CHECK(end_point_error(p, r).lpNorm<Eigen::Infinity>() <= 1e-8 * p.required_change().norm());
  double sum = 0;
  for (const auto& imp : r.impulses) {
    // Impulses sit where the primer bound is tight (Lawden) ...
    CHECK(impulsive_primer_norm(p, r.nu, imp.time_s) == Approx(1.0).margin(1e-10));
    // ... and point along M^T nu.
    const keplerian_model model(p.chief);
    vec3 primer = model.final_influence(imp.time_s, p.duration_s).transpose() * r.nu;
    if (p.planar()) primer(2) = 0;
    CHECK((imp.dv_rtn_mps - imp.dv_mps * primer).norm() <= 1e-9 * imp.dv_mps);
    CHECK(imp.time_s >= 0.0);
    CHECK(imp.time_s <= p.duration_s);
    sum += imp.dv_mps;
  }
  CHECK(sum == Approx(r.delta_v_mps).epsilon(1e-14));
  // The primer bound on a fine grid, independent of the solver's bracketing.
  CHECK(max_primer_on_grid(p, r.nu, 20000) <= 1.0 + 1e-10);
  CHECK(r.max_primer_norm <= 1.0 + 1e-10);
}

}  // namespace

TEST_CASE("impulsive: options validate and status strings round-trip", "[unit][impulsive]") {
  impulsive_options options;
  CHECK_NOTHROW(options.validate());
  options.primer_tolerance = 0;
  CHECK_THROWS_WITH(options.validate(), Catch::Contains("impulsive.primer_tolerance"));
  for (auto s : {impulsive_status::converged, impulsive_status::infeasible, impulsive_status::failed})
    CHECK(impulsive_status_from_string(to_string(s)) == s);
  CHECK_FALSE(impulsive_status_from_string("bogus").has_value());
  // m0 (1 - exp(-dv / (Isp g0))): 0.3083 m/s at 300 s on 350 kg is the thesis's 0.0367 kg.
  CHECK(impulsive_propellant_kg(350, 0.3083, 300) == Approx(0.0367).margin(5e-5));
}

TEST_CASE("impulsive: the primer is |M(t)^T nu| of the dynamics layer", "[numeric][impulsive]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1e-3);
  for (int dim : {4, 6}) {
    transfer_problem p = case_b(dim);
    p.chief.theta0_rad = 0.7;
    const keplerian_model model(p.chief);
    for (int k = 0; k < 20; ++k) {
      vec6 nu;
      for (int i = 0; i < 6; ++i) nu(i) = normal(rng);
      const double t = p.duration_s * k / 19.0;
      mat63 m = model.final_influence(t, p.duration_s);
      if (dim == 4) {
        m.bottomRows<2>().setZero();
        m.col(2).setZero();
      }
      CHECK(impulsive_primer_norm(p, nu, t) == Approx((m.transpose() * nu).norm()).epsilon(1e-13));
    }
  }
}

TEST_CASE("impulsive: case B optimum satisfies every optimality condition", "[numeric][impulsive]") {
  const transfer_problem p = case_b();
  const impulsive_result r = solve_impulsive(p);
  check_optimality(p, r);
  // Generic planar optimum: at most 4 impulses (Caratheodory on the 4 in-plane ROE).
  CHECK(r.impulses.size() <= 4);
  // Interior impulse times are bracketed roots of d|M^T nu|^2/dt.
  CHECK(r.time_tolerance_s <= 1e-6);
  for (const auto& imp : r.impulses) CHECK(imp.dv_rtn_mps(2) == 0.0);
}

TEST_CASE("impulsive: a planar case embedded in 3D has the planar optimum", "[numeric][impulsive]") {
  const impulsive_result planar = solve_impulsive(case_b(4));
  const transfer_problem p6 = case_b(6);
  const impulsive_result spatial = solve_impulsive(p6);
  check_optimality(p6, spatial);
  // Both are converged optima of the same convex problem: equal to rounding.
  CHECK(spatial.delta_v_mps == Approx(planar.delta_v_mps).epsilon(1e-10));
  REQUIRE(spatial.impulses.size() == planar.impulses.size());
  for (std::size_t k = 0; k < planar.impulses.size(); ++k) {
    CHECK(spatial.impulses[k].time_s == Approx(planar.impulses[k].time_s).margin(1e-6));
    CHECK(std::abs(spatial.impulses[k].dv_rtn_mps(2)) <= 1e-12);
    CHECK((spatial.impulses[k].dv_rtn_mps - planar.impulses[k].dv_rtn_mps).norm() <= 1e-9);
  }
  CHECK(std::abs(spatial.nu(roe_ix)) + std::abs(spatial.nu(roe_iy)) <= 1e-12);
}

TEST_CASE("impulsive: a pure da change costs n |da| / 2 with tangential impulses", "[numeric][impulsive]") {
  // Lower bound: an impulse dv changes X_a by (2/n) dv_t (model.md sec. 3), so
  // sum |dv_k| >= (n/2) |Delta X_a|, with equality iff every impulse is tangential with
  // the sign of Delta X_a. Attained: dv_t = n da / 4 at t = 0 and at t = T/2 (theta = 0, pi)
  // changes X_a by da and cancels the e-vector change (cos 0 + cos pi = sin 0 + sin pi = 0);
  // through Phi(tf, t) each one adds -(3/2) n (tf - t) (2/n) dv_t to X_l, in total
  // -3 (n da / 4) (2 tf - T/2) = -(21 pi / 4) da for tf = 2T. With X0 = 0 this d is the
  // required change, so the optimum is exactly n da / 2. (The optimal impulse set is not
  // unique here: M^T nu is constant for nu along da, which exercises the degenerate path.)
  transfer_problem p = case_b();
  const double da = 10.0;
  p.roe_initial_m.setZero();
  for (double late : {0.0, 1.0}) {
    // late = 1: the mirror pair ending at tf, Delta X_l = -3 (n da / 2) (T / 4).
    const double period = constants::two_pi / p.chief.mean_motion_rad_s;
    const double mean_time = late > 0 ? p.duration_s - period / 4 : period / 4;
    p.roe_final_m << da, -3.0 * (p.chief.mean_motion_rad_s * da / 2) * (p.duration_s - mean_time), 0, 0, 0, 0;
    const impulsive_result r = solve_impulsive(p);
    check_optimality(p, r);
    CHECK(r.delta_v_mps == Approx(p.chief.mean_motion_rad_s * da / 2).epsilon(1e-9));
    for (const auto& imp : r.impulses) {
      CHECK(std::abs(imp.dv_rtn_mps(0)) <= 1e-9 * imp.dv_mps);
      CHECK(imp.dv_rtn_mps(1) > 0);
    }
  }
  // The same pair, given as a fixed scheme, is optimal for its times.
  p.roe_final_m << da, -21.0 * constants::pi * da / 4, 0, 0, 0, 0;
  const double period = constants::two_pi / p.chief.mean_motion_rad_s;
  const impulsive_result pair = evaluate_fixed_scheme(p, {0.0, period / 2});
  REQUIRE(pair.status == impulsive_status::converged);
  CHECK(pair.delta_v_mps == Approx(p.chief.mean_motion_rad_s * da / 2).epsilon(1e-9));
  CHECK(pair.impulses[0].dv_mps == Approx(p.chief.mean_motion_rad_s * da / 4).epsilon(1e-8));
}

TEST_CASE("impulsive: a pure along-track shift (case A rephasing) converges with a certified gap",
          "[numeric][impulsive]") {
  // Thesis case A (configs/case-a-rephasing-750km.yaml): 750 km circular chief, two
  // revolutions, da = 100 m kept and dlambda changed by 1000 m, so d = Xf - Phi X0 is a
  // pure along-track change. Its optimum has an impulse at each end and one ~0.02 rad
  // inside each end; the finite dual must be centred at every tau to find that set.
  transfer_problem p = case_b();
  p.chief = chief_orbit::from_semi_major_axis(constants::earth_radius_m + 750e3, 0.0);
  p.duration_s = 2.0 * constants::two_pi / p.chief.mean_motion_rad_s;
  p.roe_initial_m << 100, 0, 0, 0, 0, 0;
  p.roe_final_m << 100, 1000, 0, 0, 0, 0;
  const impulsive_result a = solve_impulsive(p);
  check_optimality(p, a);
  // The certified gap itself, as the CLI reports it (gap_tolerance 1e-8).
  CHECK(std::abs(a.relative_gap) <= 1e-8);
  // Every fixed scheme costs at least the optimum: the two ends alone (tangential
  // impulses) and the scheme u = 0, pi, 4 pi both give 0.1605620 m/s > 0.1605055 m/s.
  const double n = p.chief.mean_motion_rad_s;
  for (const std::vector<double>& times :
       {std::vector<double>{0.0, p.duration_s}, std::vector<double>{0.0, 3.14159 / n, 12.56637 / n}}) {
    const impulsive_result scheme = evaluate_fixed_scheme(p, times);
    REQUIRE(scheme.status == impulsive_status::converged);
    CHECK(scheme.delta_v_mps > a.delta_v_mps * (1 + 1e-4));
  }
  REQUIRE(a.impulses.size() == 4);
  CHECK(a.impulses.front().time_s == 0.0);
  CHECK(a.impulses.back().time_s == Approx(p.duration_s).epsilon(1e-12));

  // The same shift from X0 = 0: the cost is positively homogeneous in d, and here d's
  // along-track entry is 1000 m against case A's 1000 + (3/2) n tf da = 1000 + 600 pi m.
  p.roe_initial_m.setZero();
  p.roe_final_m << 0, 1000, 0, 0, 0, 0;
  const impulsive_result shift = solve_impulsive(p);
  check_optimality(p, shift);
  CHECK(shift.delta_v_mps * (1000 + 600 * constants::pi) / 1000 == Approx(a.delta_v_mps).epsilon(1e-9));
}

TEST_CASE("impulsive: the sun-synchronous rephasing with the J2 plant converges with a certified gap",
          "[numeric][impulsive][j2]") {
  // configs/rephasing-750km-sso-j2.yaml (planar, model: j2): near the free drift the
  // impulses sit a few hundredths of a radian inside the ends, where |M^T nu| has two
  // maxima equal to within 1e-9; and the planar J2 plant drifts diy through da (A[iy][a]
  // = 7/2 kappa S), a component the planar problem neither targets nor controls.
  for (const auto& [delta_a, d] : {std::pair{100.0, 1000.0}, {-150.0, -3000.0}, {-10.0, 200.0}}) {
    const case_config config = load_case_config(
        std::string(ROEOPT_SOURCE_DIR) + "/configs/rephasing-750km-sso-j2.yaml",
        {"maneuver.roe_initial_m[0]=" + std::to_string(delta_a), "maneuver.roe_final_m[0]=" + std::to_string(delta_a),
         "maneuver.roe_final_m[1]=" + std::to_string(d)});
    const transfer_problem& p = config.problem;
    REQUIRE(p.planar());
    const impulsive_result r = solve_impulsive(p);
    INFO("da " << delta_a << " m, D " << d << " m: " << r.message);
    REQUIRE(r.status == impulsive_status::converged);
    // Strong duality, as for every optimum (sums of O(0.1) m/s terms in double precision).
    CHECK(std::abs(r.delta_v_mps - r.dual_bound_mps) <= 1e-8 * r.delta_v_mps);
    const auto planner = p.planner();
    const planner_model& model = *planner;
    vec6 produced = vec6::Zero();
    for (const auto& imp : r.impulses) {
      produced += model.final_influence(imp.time_s, p.duration_s) * imp.dv_rtn_mps;
      const vec3 primer = model.final_influence(imp.time_s, p.duration_s).transpose() * r.nu;
      CHECK(primer.head<2>().norm() == Approx(1.0).margin(1e-10));
    }
    // The in-plane components reach Xf to machine precision; diy is the plant's own drift.
    CHECK((produced - p.required_change()).head<4>().lpNorm<Eigen::Infinity>() <= 1e-8 * p.required_change().norm());
    // The primer bound on a fine grid, independent of the solver's bracketing.
    double largest = 0;
    for (int j = 0; j <= 20000; ++j) {
      const double t = p.duration_s * j / 20000;
      largest = std::max(largest, (model.final_influence(t, p.duration_s).transpose() * r.nu).head<2>().norm());
    }
    CHECK(largest <= 1.0 + 1e-10);
  }
}

TEST_CASE("impulsive: a pure inclination change costs n |Delta X_i| at the node", "[numeric][impulsive]") {
  // (X_ix, X_iy) change by (cos theta, sin theta) dv_n / n: sum |dv| >= n |Delta X_i|,
  // attained by one normal impulse at theta = atan2(Delta X_iy, Delta X_ix) (+ k pi).
  transfer_problem p = case_b(6);
  p.roe_initial_m.setZero();
  p.roe_final_m << 0, 0, 0, 0, 89.986, 1.571;
  const impulsive_result r = solve_impulsive(p);
  check_optimality(p, r);
  const double n = p.chief.mean_motion_rad_s;
  CHECK(r.delta_v_mps == Approx(n * std::hypot(89.986, 1.571)).epsilon(1e-9));
  const double psi = std::atan2(1.571, 89.986);
  for (const auto& imp : r.impulses) {
    CHECK(std::abs(std::abs(imp.beta_deg) - 90.0) <= 1e-6);
    // theta_k = psi mod pi
    CHECK(std::abs(std::remainder(imp.arg_latitude_rad - psi, constants::pi)) <= 1e-6);
  }
}

TEST_CASE("impulsive: random instances converge with a zero gap", "[numeric][impulsive]") {
  std::mt19937 rng(20240611);
  std::normal_distribution<double> normal(0.0, 100.0);
  std::uniform_real_distribution<double> revs(0.4, 3.0), phase(0.0, constants::two_pi);
  for (int k = 0; k < 16; ++k) {
    transfer_problem p = case_b(k % 2 ? 6 : 4);
    p.chief.theta0_rad = phase(rng);
    p.duration_s = revs(rng) * constants::two_pi / p.chief.mean_motion_rad_s;
    for (int i = 0; i < 6; ++i) {
      p.roe_initial_m(i) = normal(rng);
      p.roe_final_m(i) = normal(rng);
    }
    if (p.planar()) {
      p.roe_initial_m.tail<2>().setZero();
      p.roe_final_m.tail<2>().setZero();
    }
    INFO("instance " << k);
    check_optimality(p, solve_impulsive(p));
  }
}

TEST_CASE("impulsive: fixed schemes", "[numeric][impulsive]") {
  const transfer_problem p = case_b();
  const impulsive_result optimum = solve_impulsive(p);
  REQUIRE(optimum.status == impulsive_status::converged);

  // The optimum's own times give back the optimum.
  std::vector<double> times;
  for (const auto& imp : optimum.impulses) times.push_back(imp.time_s);
  const impulsive_result same = evaluate_fixed_scheme(p, times);
  REQUIRE(same.status == impulsive_status::converged);
  CHECK(same.delta_v_mps == Approx(optimum.delta_v_mps).epsilon(1e-10));

  // Any other scheme costs at least the optimum; its own dual certifies it.
  const impulsive_result schema = evaluate_fixed_scheme(p, schema1_times(p));
  REQUIRE(schema.status == impulsive_status::converged);
  CHECK(schema.delta_v_mps >= optimum.delta_v_mps);
  CHECK(std::abs(schema.delta_v_mps - schema.dual_bound_mps) <= 1e-8 * schema.delta_v_mps);
  CHECK(end_point_error(p, schema).lpNorm<Eigen::Infinity>() <= 1e-8 * p.required_change().norm());
  REQUIRE(schema.impulses.size() == 3);
  for (const auto& imp : schema.impulses) CHECK(impulsive_primer_norm(p, schema.nu, imp.time_s) <= 1.0 + 1e-10);
  // Not the free-time optimum: its primer exceeds 1 between the given times.
  CHECK(schema.max_primer_norm > 1.0 + 1e-3);

  // An extra, useless time gets a zero impulse.
  std::vector<double> more = times;
  more.push_back(0.3 * p.duration_s);
  const impulsive_result padded = evaluate_fixed_scheme(p, more);
  REQUIRE(padded.status == impulsive_status::converged);
  CHECK(padded.delta_v_mps == Approx(optimum.delta_v_mps).epsilon(1e-9));

  // One impulse cannot produce a generic 4-vector d; a time outside [0, tf] is misuse.
  CHECK(evaluate_fixed_scheme(p, {0.5 * p.duration_s}).status == impulsive_status::infeasible);
  CHECK_THROWS_AS(evaluate_fixed_scheme(p, {-10.0}), std::invalid_argument);
  CHECK_THROWS_AS(evaluate_fixed_scheme(p, {}), std::invalid_argument);
  CHECK_THROWS_WITH(evaluate_fixed_scheme(p, {100.0, 100.0, 500.0}), Catch::Contains("times[1] repeats times[0]"));
}

TEST_CASE("impulsive: case B optimum against the thesis's Schema 1", "[regression][impulsive]") {
  const transfer_problem p = case_b();
  const impulsive_result r = solve_impulsive(p);
  REQUIRE(r.status == impulsive_status::converged);
  // Required: within 0.2% of Table 4's 0.3083 m/s and not above it. The
  // thesis's Schema 1 is a scheme from the paper, so the true optimum may be lower.
  CHECK(r.delta_v_mps <= 0.3083);
  CHECK(r.delta_v_mps >= 0.3083 * (1.0 - 0.002));
  // Stored ground truth of this model (measured 0.30795392 m/s, 3 impulses at
  // t = 0, 8998.2 s, tf); 1e-7 relative is far above the solver's 1e-12 reproducibility.
  CHECK(r.delta_v_mps == Approx(0.30795392).epsilon(1e-7));
  REQUIRE(r.impulses.size() == 3);
  CHECK(r.impulses[0].time_s == 0.0);
  CHECK(r.impulses[2].time_s == Approx(p.duration_s).epsilon(1e-12));
  // Propellant at the chemical Isp (Table 5 uses 300 s): 0.0367 kg for 0.3084 m/s; ours
  // is 0.1% cheaper, inside the table's rounding to 0.1 g.
  CHECK(impulsive_propellant_kg(p.mass_kg, r.delta_v_mps, 300) == Approx(0.0367).margin(1e-4));
}

TEST_CASE("impulsive: Schema 1 times reproduce thesis Table 4", "[regression][impulsive]") {
  const transfer_problem p = case_b();
  const impulsive_result r = evaluate_fixed_scheme(p, schema1_times(p));
  REQUIRE(r.status == impulsive_status::converged);
  REQUIRE(r.impulses.size() == 3);
  // Required: magnitudes to 2%. The thesis rounds them to 1e-4 m/s (0.6% of
  // the smallest, 0.0085) and its times to 1e-3 rad; its model keeps e = 0.001 (ours is
  // near-circular, model.md sec. 3), worth ~0.2% on the total.
  const double thesis_dv[3] = {0.1675, 0.0085, 0.1324};
  // Alpha to 0.5 deg: the same rounding of the times moves the small middle impulse most.
  const double thesis_alpha[3] = {-170.93, -8.13, -8.86};
  for (int k = 0; k < 3; ++k) {
    CHECK(r.impulses[k].dv_mps == Approx(thesis_dv[k]).epsilon(0.02));
    CHECK(r.impulses[k].alpha_deg == Approx(thesis_alpha[k]).margin(0.5));
  }
  // Total: Table 4 prints 0.3083 (Table 5 0.3084); same reasons, 0.5%.
  CHECK(r.delta_v_mps == Approx(0.3083).epsilon(0.005));
}

TEST_CASE("impulsive: case C optimum against the thesis's Schemas 2-4", "[regression][impulsive]") {
  const transfer_problem p = case_c();
  const impulsive_result r = solve_impulsive(p);
  check_optimality(p, r);
  // Stored ground truth of this model (measured 0.32254422 m/s); 1e-7 as for case B.
  CHECK(r.delta_v_mps == Approx(0.32254422).epsilon(1e-7));
  // The thesis's Table 6 schemes (0.4029, 0.3246, 0.3243 m/s) are feasible impulse sets
  // of the same transfer, so none can beat the optimum.
  CHECK(r.delta_v_mps < 0.3243);

  // Schema 3 = Schema 1's times with RTN impulses: the optimal vectors at those times.
  // Thesis 0.3246; 0.5% for the reasons given for Schema 1.
  const impulsive_result schema3 = evaluate_fixed_scheme(p, schema1_times(p));
  REQUIRE(schema3.status == impulsive_status::converged);
  CHECK(schema3.delta_v_mps == Approx(0.3246).epsilon(0.005));
  CHECK(schema3.delta_v_mps >= r.delta_v_mps);

  // Schema 2 = Schema 1 in the plane plus a separate normal impulse at the node
  // theta = atan2(X_iy, X_ix) of n |Delta X_i| (sec. 8, Edelbaum): a sum, not an optimum.
  const impulsive_result schema1 = evaluate_fixed_scheme(case_b(), schema1_times(p));
  const double schema2 = schema1.delta_v_mps + p.chief.mean_motion_rad_s * std::hypot(89.986, 1.571);
  CHECK(schema2 == Approx(0.4029).epsilon(0.005));
}

using roeopt::test::run_roeopt;

TEST_CASE("impulsive: the CLI prints the optimum and fixed schemes as JSON", "[cli][impulsive]") {
  const std::string config = std::string(ROEOPT_SOURCE_DIR) + "/configs/case-b-planar-12.7.yaml";
  auto r = run_roeopt("impulsive '" + config + "' --json", "impulsive-test");
  REQUIRE(r.exit_code == 0);
  for (const char* key :
       {"status", "delta_v_mps", "propellant_kg", "dual_bound_mps", "impulses", "time_s", "arg_latitude_rad",
        "dv_rtn_mps", "dv_mps", "alpha_deg", "beta_deg", "isp_s", "message", "time_tolerance_s"})
    CHECK(r.out.find(std::string("\"") + key + "\":") != std::string::npos);
  CHECK(r.out.find("\"delta_v_mps\": 0.30795") != std::string::npos);

  r = run_roeopt("impulsive '" + config + "' --json --arg-latitudes-rad 0,8.855,12.557", "impulsive-test");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("\"mode\": \"fixed_scheme\"") != std::string::npos);
  CHECK(r.out.find("\"optimum_delta_v_mps\":") != std::string::npos);

  // Human table, and a bad --set is a config error (exit 65, message on stderr).
  r = run_roeopt("impulsive '" + config + "'", "impulsive-test");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("impulsive optimum") != std::string::npos);
  r = run_roeopt("impulsive '" + config + "' --set deputy.mass_kg=-1", "impulsive-test");
  CHECK(r.exit_code == 65);
  CHECK_FALSE(r.err.empty());
  CHECK(run_roeopt("impulsive '" + config + "' --times -5", "impulsive-test").exit_code == 2);
}

TEST_CASE("impulsive: a failed optimum is no reference: no excess, no time tolerance", "[cli][impulsive]") {
  // Case A, a pure rephasing: its optimum has an impulse at each end and one a few tens
  // of seconds inside each, nearly coincident with it, and the KKT polish does not
  // converge there (status failed). Whatever the solve gives, the rule is checked on
  // the status it reports.
  const std::string config = std::string(ROEOPT_SOURCE_DIR) + "/configs/case-a-rephasing-750km.yaml";
  auto r = run_roeopt("impulsive '" + config + "' --json", "impulsive-test");
  const bool failed = r.out.find("\"status\": \"failed\"") != std::string::npos;
  if (failed) {
    CHECK(r.exit_code == 4);
    CHECK(r.out.find("\"time_tolerance_s\": null") != std::string::npos);
    // No delta-v for a failed solve (its primal missed the target by 35 m), as for `solve`;
    // the dual bound, certified whatever the status, stays.
    CHECK(r.out.find("\"delta_v_mps\": null") != std::string::npos);
    CHECK(r.out.find("\"propellant_kg\": null") != std::string::npos);
    CHECK(r.out.find("\"dual_bound_mps\": 0.159") != std::string::npos);
  }
  r = run_roeopt("impulsive '" + config + "' --json --arg-latitudes-rad 0,3.14159,12.56637", "impulsive-test");
  INFO(r.out);
  CHECK(r.exit_code == 0);
  if (r.out.find("\"optimum_status\": \"failed\"") != std::string::npos)
    CHECK(r.out.find("\"excess_over_optimum\": null") != std::string::npos);
  else
    CHECK(r.out.find("\"optimum_status\": \"converged\"") != std::string::npos);
  r = run_roeopt("impulsive '" + config + "' --arg-latitudes-rad 0,3.14159,12.56637", "impulsive-test");
  INFO(r.out);
  if (failed) {
    CHECK(r.out.find("% above") == std::string::npos);
    CHECK(r.out.find("no comparison") != std::string::npos);
  }
  r = run_roeopt("impulsive '" + config + "'", "impulsive-test");
  if (failed) CHECK(r.out.find("time tolerance \u2014") != std::string::npos);
  CHECK(r.out.find("time tolerance 0.0e+00") == std::string::npos);
}
