#pragma once
// One fuel-optimal solve: feasibility (minimum thrust), convex initial guess,
// exact indirect shooting with damped Newton, and verification of the answer.
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynamics/eclipse.hpp"
#include "ocp/problem.hpp"
#include "ocp/shooting.hpp"
#include "solve/operations_report.hpp"
#include "solve/safety_report.hpp"
#include "solve/truth_report.hpp"

namespace roeopt {

enum class solve_status { converged, infeasible, failed };
const char* to_string(solve_status status);
std::optional<solve_status> solve_status_from_string(const std::string& text);

// The route a result came from (the result summary; JSON `path`, the sweep table's
// solve_path): the guess, one of its fallback starts, its burn structure by the
// multiple-arc Newton, the companion's cold start, the monotone Newton, Levenberg-
// Marquardt, the smoothing homotopy, the continuation in thrust, the burn structure
// seeded from the impulsive optimum (near-impulsive thrust), the schedule of a singular
// transfer (solve/singular_arc.hpp); `none` where nothing was shot (infeasible, or a
// failure before the shooting), free_drift for no thrust.
enum class solve_path {
  none,
  free_drift,
  warm,
  warm_fallback,
  warm_structure,
  cold,
  monotone,
  levenberg_marquardt,
  smoothing,
  thrust_ramp,
  impulsive_seed,
  singular_arc
};
const char* to_string(solve_path path);
std::optional<solve_path> solve_path_from_string(const std::string& text);

// Why a solve stopped (JSON `termination`).
enum class termination_type {
  converged,              // every optimality check passed
  infeasible,             // the thrust is below the minimum thrust
  reach_limit,            // within 1e-9 of the minimum thrust: degenerate, not shot
  minimum_thrust_failed,  // the reach problem did not solve
  no_initial_guess,       // the convex companion gave no start
  not_converged,          // no Newton variant converged
  propagation_failed,     // the answer's own propagation failed
  verification_failed,    // Newton converged, an optimality check failed
};
const char* to_string(termination_type type);
std::optional<termination_type> termination_type_from_string(const std::string& text);

// Newton iterations by phase; they add up to solve_result::iterations.
struct phase_iterations {
  int warm = 0;                 // from the guess and its fallback starts
  int structure = 0;            // the multiple-arc Newton on the guess's burn structure
  int cold = 0;                 // from the companion, at each refinement level
  int monotone = 0;             // the monotone rescue
  int levenberg_marquardt = 0;  // the Levenberg-Marquardt rescue
  int smoothing = 0;            // the smoothing homotopy and its structure solves
  int thrust_ramp = 0;          // the continuation in thrust (every inner solve)
  int impulsive_seed = 0;       // the multiple-arc Newton seeded from the impulsive optimum
  int singular_arc = 0;         // Gauss-Newton on a singular transfer's switch times
  int total() const {
    return warm + structure + cold + monotone + levenberg_marquardt + smoothing + thrust_ramp + impulsive_seed +
           singular_arc;
  }
};

// How the Jacobian of the shooting residual is formed.
enum class jacobian_method { variational, finite_difference };
const char* to_string(jacobian_method method);
std::optional<jacobian_method> jacobian_method_from_string(const std::string& text);

struct solver_options {
  // Damped Newton, thesis eqs. 143-145.
  double step_fraction_k1 = 1.0;  // K1 in (0, 1]: fraction of the Newton step taken (eq. 143)
  double error_growth_k2 = 2.5;   // K2 >= 1: accept if E_max(new) < K2 E_max(old) (eq. 144)
  int max_bisections = 5;         // halvings of the step before giving up (eq. 145), >= 0
  int max_iterations = 40;        // Newton iterations, >= 1
  jacobian_method jacobian = jacobian_method::variational;
  // Convergence: Newton stops when every ROE residual is below position_tolerance_m
  // and |lambda_m(tf) - 1| below mass_costate_tolerance.
  double position_tolerance_m = 1e-5;     // [m], > 0
  double mass_costate_tolerance = 1e-11;  // [-], > 0
  // Integration (Boost.Odeint Dormand-Prince 5(4) with dense output): the defaults and
  // why are integration_settings' (ocp/shooting.hpp), so tests that build a
  // shooting_problem with integration_settings{} run the production setting.
  double integration_rel_tol = integration_settings{}.rel_tol;  // > 0
  double integration_abs_tol = integration_settings{}.abs_tol;  // > 0, on the scaled state
  // max step as a fraction of the chief period, (0, 1]
  double max_step_fraction = integration_settings::default_max_step_fraction;
  // Convex companion (model.md sec. 6).
  int dual_quadrature_nodes_per_rev = 360;  // nodes per revolution of the dual quadrature, >= 64
  double dual_smoothing_start = 0.1;        // initial softplus width eps, > 0
  double dual_smoothing_end = 1e-3;         // final width, > 0 and <= start (the exact solve does the rest)
  // The smoothing homotopy's work budget, in Odeint steps of the variational system (a
  // step without the Jacobian counts 1/8, its share of the state). Its rescues on the
  // shipped sweeps took at most 41 000 (rephasing map; 34 000 on the overnight map);
  // failing random problems spent up to 2.4 million (17 s) before giving up.
  int smoothing_work_limit = 200000;
  // Verification thresholds: `converged` means all of these hold.
  double accept_terminal_error_m = 1e-3;    // max |X(tf) - Xf| component [m]
  double accept_mass_costate_error = 1e-9;  // |lambda_m(tf) - 1|
  double accept_primer_angle_rad = 1e-9;    // max angle between thrust and primer
  double accept_optimality_gap = 1e-3;      // (dv - dual bound) / dv
  // Switching-function samples per revolution, besides 20 inside every arc and the
  // switches themselves. 200 is a sample every 30 s at 750 km; the grid spot-checks the
  // switch search, which brackets every root of S between extrema of |p| (model.md
  // sec. 5). At 1000 the samples were 60 % of a warm solve (measured).
  int verification_grid_per_rev = 200;

  // Throws solver_option_error naming the bad field (e.g. "solver.step_fraction_k1"):
  // each option against its bounds in solver_option_table(), then the rules between
  // options.
  void validate() const;
  // The sizes a transfer of `revolutions` makes of the per-revolution options, checked
  // before anything is allocated: the companion's nodes (x revolutions) at most 2e6
  // (288 MB of influence matrices, before refinement), the verification samples at
  // most 1e7 (a few seconds). Throws like validate().
  void validate_sizes(double revolutions) const;
};

// One row per option of solver_options, in the struct's order: the one description of
// an option that validation, the config schema, the decoder, the resolved YAML and the
// README's table (a test compares them) are all made from. The default is the struct's
// own initialiser (solver_options{}), so it too lives in one place; the rule a value
// breaks is worded from the bounds (or the names) themselves.
struct solver_option_spec {
  enum class value_type { number, integer, word };
  const char* name;
  value_type type;
  double solver_options::*number = nullptr;  // value_type::number
  int solver_options::*integer = nullptr;    // value_type::integer
  // value_type::word: the one word option is a jacobian_method, whose names table gives
  // its valid values; a word option of another enum would add its own member here.
  jacobian_method solver_options::*method = nullptr;
  // Bounds (value_type number and integer): lower < v (or <=), v < upper (or <=).
  double lower = 0, upper = INFINITY;
  bool lower_included = false, upper_included = false;
  const char* unit = "";  // "1" for a pure number
  const char* doc = "";   // the README's one line
  // The default, from solver_options{} (number and integer options).
  double default_value() const;
  // The value held by `options` (number and integer options).
  double value(const solver_options& options) const;
  bool within_bounds(double v) const;
  // What a valid value is: "in (0, 1]", ">= 1", "a positive number", "variational or
  // finite_difference"; the rule is "must be " + that.
  std::string valid_values() const;
  std::string rule() const { return "must be " + valid_values(); }
  // Word options: the name held by `options`, and setting it from a name (false for a
  // name that is not one of the valid values).
  const char* word_value(const solver_options& options) const;
  bool set_word(solver_options& options, const std::string& text) const;
};
const std::vector<solver_option_spec>& solver_option_table();

// A solver option that breaks its rule, with the field as data (the config reader
// points at that key without parsing the message). what() is "solver.<field>: <rule>".
class solver_option_error : public std::invalid_argument {
 public:
  solver_option_error(const std::string& field, const std::string& rule)
      : std::invalid_argument("solver." + field + ": " + rule), m_field(field), m_rule(rule) {}
  const std::string& field() const { return m_field; }
  const std::string& rule() const { return m_rule; }

 private:
  std::string m_field, m_rule;
};

// Costates at t = 0 in the normalisation of model.md sec. 4: lambda conjugate to X [m],
// time in s, S = |B^T lambda| / m - lambda_m / c, lambda_m(tf) = 1.
struct costate_guess {
  vec6 lambda0 = vec6::Zero();  // out-of-plane entries ignored for planar problems
  double lambda_m0 = 1.0;
  // Optional: a neighbour's minimiser of the reach problem (model.md sec. 6), which
  // makes the minimum-thrust computation of a warm-started solve cheaper. Zero = none.
  vec6 reach_minimiser = vec6::Zero();
  // Further starts (lambda0, lambda_m0), tried in order when Newton fails from this one
  // and before the cold path: a sweep's plain parent behind its extrapolation.
  std::vector<std::pair<vec6, double>> fallback_starts;
  // Optional: the guess's burn structure (thrust at the start and the switch times of a
  // neighbour's solution). Where Newton fails from every start (an arc about to vanish
  // or appear: a tiny basin), the multiple-arc Newton from this structure is tried
  // before the cold path. Empty = none.
  bool thrust_on_at_start = false;
  std::vector<double> switch_times_s;
};

// Each optimality check of a solution (every answer is verified).
struct verification_report {
  double terminal_error_m = 0;        // max_i |X_i(tf) - Xf_i| [m]
  double mass_costate_error = 0;      // |lambda_m(tf) - 1|
  double min_switching_on_burn = 0;   // min of S / scale over burn arcs (must be > 0)
  double max_switching_on_coast = 0;  // max of S / scale over coast arcs (must be < 0)
  double switching_scale = 0;         // lambda_m0 / c: S is reported divided by this
  double max_primer_angle_rad = 0;    // max angle between thrust direction and primer
  double max_switch_residual_s = 0;   // max |S(ts)| / |dS/dt(ts)| over switches [s]
  // Allowed max_switch_residual_s: 1e-6 s, or at a switch where S is nearly flat the time
  // that S's own resolution allows, 1e-14 (lambda_m/c) / |dS/dt| (see verify()).
  double switch_residual_limit_s = 1e-6;
  // The verification's own flight (solve/verification.cpp): from lambda(0) and
  // lambda_m(0) alone, with the model's A and B, its costates, state, mass and lambda_m
  // integrated by Odeint and its own switches. Its terminal error, lambda_m(tf) error and
  // switches are measured there; the primer angle is the solve's thrust direction
  // against the flight's primer. The ok flags below need both propagations.
  double independent_terminal_error_m = NAN;  // max_i |X_i(tf) - Xf_i| [m]
  // What S's rounding at the flight's switches allows X(tf) to move by (largest
  // component) [m]: added to accept_terminal_error_m for the flight's terminal error.
  double independent_terminal_allowance_m = NAN;
  double independent_mass_costate_error = NAN;  // |lambda_m(tf) - 1|
  int independent_switch_count = -1;            // its own switches (-1: the flight failed)
  double independent_switch_shift_s = NAN;      // max |own - reported| switch time [s]; NaN if the lists differ
  double independent_primer_angle_rad = NAN;    // max angle, solve's thrust direction to the flight's primer
  bool terminal_ok = false, mass_costate_ok = false, switching_ok = false, primer_ok = false, gap_ok = false;
  bool all_ok() const { return terminal_ok && mass_costate_ok && switching_ok && primer_ok && gap_ok; }
};

struct solve_result {
  solve_status status = solve_status::failed;
  std::string message;
  double delta_v_mps = NAN;  // c ln(m0 / mf) [m/s]
  // The same transfer with the whole thrust available (nu = 1): what the shadow costs.
  // Set by solve_unrestricted_reference() for a problem whose thrust is restricted; NaN else.
  double delta_v_unrestricted_mps = NAN;
  double propellant_kg = NAN;          // m0 - mf [kg]
  double final_mass_kg = NAN;          // mf [kg]
  double burn_time_s = NAN;            // total thrusting time [s]
  int burn_arcs = 0;                   // number of thrust arcs
  std::vector<double> switch_times_s;  // every on/off switch in (0, tf) [s]
  bool thrust_on_at_start = false;     // thrust state on [0, first switch)
  // A singular transfer (solve/singular_arc.hpp): S = 0 throughout, so the costates do
  // not determine the thrust; the switch list above is part of the answer, and every
  // propagation of this result (verification, samples) follows it.
  bool singular_arc = false;
  // A plan under operations constraints (solve/burn_constraints.hpp): its switches are
  // S = 0 or held at a limit, so the switch list too is part of the answer and every
  // propagation of this result follows it.
  bool schedule_prescribed = false;
  double terminal_error_m = NAN;  // max |X(tf) - Xf| [m]
  vec6 terminal_error_vector_m = vec6::Constant(NAN);
  vec6 lambda0 = vec6::Constant(NAN);
  double lambda_m0 = NAN;
  double min_thrust_N = NAN;  // exact reach limit for this transfer (model.md sec. 6) [N]
  // [lo, hi] proven to hold the reach limit of the reach quadrature's problem: every
  // thrust below lo is infeasible (a dual), every thrust above hi feasible (a control
  // built to reach the target) [N]; NaN where not found.
  std::array<double, 2> min_thrust_bracket_N{NAN, NAN};
  double dual_bound_mps = NAN;        // certified lower bound on delta-v [m/s]
  double dual_bound_error_mps = NAN;  // the proven quadrature error bound subtracted from it [m/s]
  double optimality_gap = NAN;        // (delta_v - dual_bound) / delta_v
  int iterations = 0;                 // Newton iterations of the exact solve
  double solve_time_s = NAN;          // wall time of this solve [s]
  bool warm_started = false;          // whether a given guess was used
  // Which start the answer came from: 0 the guess, k its k-th fallback start, one past
  // the last fallback the guess's burn structure (multiple-arc Newton), -1 the cold path
  // (or no guess).
  int warm_start_index = -1;
  // The result summary: the route that produced it, the iterations of each phase tried,
  // and why the solve stopped.
  solve_path path = solve_path::none;
  phase_iterations phases;
  termination_type termination = termination_type::not_converged;
  verification_report checks;
  // The minimiser behind min_thrust_N (for warm starts); named reach_direction in the
  // JSON, the guess YAML and the HDF5 table (interface names, kept).
  vec6 reach_minimiser = vec6::Zero();
  // The thrust this result was solved at [N] (the problem's, given or derived from power),
  // and the exhaust velocity [m/s].
  double thrust_N = NAN;
  double exhaust_velocity_mps = NAN;
  // With the thrust from a power supply (transfer_problem::power), else NaN: the
  // generator's mass alpha P [kg]; the payload m0 - m_p - alpha P (thesis eq. 87) [kg],
  // where the transfer is solved; J*, the planner's minimum energy (solve/power_bound.hpp)
  // [m^2/s^3]; and the propellant no engine at this power can undercut [kg], checked
  // against the answer's (a violation fails the solve: termination verification_failed).
  double generator_mass_kg = NAN;
  double payload_kg = NAN;
  double min_energy_m2_s3 = NAN;
  double power_limited_bound_kg = NAN;
  // Inputs outside the planner model's domain (domain_warnings), one sentence each.
  std::vector<std::string> warnings;
  // The truth check, when asked for (solve_with_truth in solve/truth_check.hpp).
  std::optional<truth_report> truth;
  // The passive-safety figures of the plan (add_passive_safety in solve/passive_safety.hpp),
  // when assessed.
  std::optional<safety_report> safety;
  // The operations constraints' report (apply_operations), when an operations: block is given.
  std::optional<operations_report> operations;
  // The shadow this plan was solved in when it is not the problem's own nu (eclipse
  // shadow_of deputy: taken along the planned deputy path, solve/deputy_shadow.hpp);
  // null otherwise. Whatever re-propagates the plan takes its nu from here (as_planned).
  std::shared_ptr<const eclipse_timeline> planned_shadow;

  // A guess that reproduces this solution (for warm starts).
  costate_guess as_guess() const {
    costate_guess g{lambda0, lambda_m0, reach_minimiser, {}, thrust_on_at_start, switch_times_s};
    return g;
  }
};

// The thrust arcs [[start, end], ...] [s] of a converged result over [0, duration_s], from
// its thrust_on_at_start and switch list (every on/off change, whatever caused it: a root
// of S or a fixed edge where the available thrust starts or stops); empty for a result
// that is not converged (no plan to fly). What the burn table, the CCSDS maneuvers and the
// operations constraints read.
// With `availability`, the arcs are clipped to where nu > 0 (the edges of the shadow become
// ends of burns: result.switch_times_s holds the roots of S only).
std::vector<std::array<double, 2>> burn_intervals_s(const solve_result& result, double duration_s,
                                                    const thrust_availability* availability = nullptr);
// The problem as `result` was solved: with the nu of result.planned_shadow when it has
// one (the deputy's own shadow), else the problem itself.
transfer_problem as_planned(const transfer_problem& problem, const solve_result& result);

// For a problem whose thrust is restricted (problem.thrust_restricted()), solves the same
// transfer with the whole thrust available and stores its delta-v in
// result.delta_v_unrestricted_mps (NaN where that solve does not converge); else nothing.
void solve_unrestricted_reference(const transfer_problem& problem, const solver_options& options, solve_result& result);

// Solve one problem. With a guess, Newton starts from it and falls back to the
// convex companion if it fails. Numerical outcomes are statuses; only misuse
// (an invalid problem or options) throws std::invalid_argument.
solve_result solve(const transfer_problem& problem, const solver_options& options,
                   const std::optional<costate_guess>& guess = std::nullopt);

// The verification of a reported solution (its lambda0, lambda_m0, switch list, thrust at
// the start and optimality gap) by an independent propagation: what solve() runs on
// every answer; exposed so that tests can hand it a tampered result.
verification_report verify_solution(const transfer_problem& problem, const solver_options& options,
                                    const solve_result& result);

// A trajectory sampled on a uniform grid plus the switching instants (both sides).
struct trajectory_samples {
  std::vector<double> t_s, arg_latitude_rad, mass_kg, alpha_rad, beta_rad, switching;
  std::vector<int> thrust_on;
  std::vector<vec6> roe_m;
  std::vector<vec3> hill_m;  // (radial out, along-track, cross-track) [m], model.md sec. 7
};
trajectory_samples sample_trajectory(const transfer_problem& problem, const solver_options& options,
                                     const solve_result& result, int samples);

}  // namespace roeopt
