#pragma once
// Operational burn constraints (config `operations:`) and what the constrained solve
// reports (solve/burn_constraints.hpp; JSON `operations`).
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace roeopt {

// At most max_on_s of burn in any window of window_s.
struct duty_cycle_limit {
  double window_s = 0;  // [s], > 0
  double max_on_s = 0;  // [s], in (0, window_s]
};

// Config `operations: {min_burn_s, min_coast_s, max_burn_s, duty_cycle: {window_s, max_on_s}}`.
struct operations_options {
  bool enabled = false;          // an operations: block was given
  double min_burn_s = 0;         // every burn at least this long [s], >= 0
  double min_coast_s = 0;        // every coast between two burns at least this long [s], >= 0
  double max_burn_s = INFINITY;  // no single burn longer [s], > min_burn_s
  std::optional<duty_cycle_limit> duty_cycle;
};

// A constraint the constrained optimum holds at its limit, with its multiplier: the
// propellant the optimum would save per second the limit were relaxed (d m(tf) / d limit
// from the switches' stationarity, d m(tf)/dt_i = +-T S(t_i)); it must be >= 0.
struct active_constraint {
  std::string kind;  // min_burn, min_coast, max_burn
  int arc = 0;       // the arc's index: 0 is the arc from t = 0, burns and coasts alternate
  double start_s = 0, end_s = 0;
  double limit_s = 0;
  double multiplier_kg_per_s = NAN;
  bool sign_ok = false;  // multiplier >= -(its tolerance)
};

struct operations_report {
  // The unconstrained optimum already met every constraint (then nothing else was solved).
  bool unconstrained_flyable = false;
  bool solved = false;  // a constrained optimum was found (its figures replace the result's)
  double delta_v_unconstrained_mps = NAN;
  double penalty_mps = NAN;  // delta_v - delta_v_unconstrained [m/s], >= 0
  std::vector<active_constraint> active;
  // What was done with each arc the unconstrained optimum had outside the limits, in the
  // chosen plan ("burn 3 (1.2 s): stretched to min_burn_s").
  std::vector<std::string> decisions;
  int candidates = 0;  // structures solved (stretch or remove per short arc)
  // The constrained optimum's conditions: max |c S(t_i)| at its free switches, the
  // largest violation of a limit [s] (<= 1e-6), and the largest burn time in any duty
  // window [s].
  double max_free_switching = NAN;
  double max_limit_violation_s = NAN;
  double max_window_on_s = NAN;
  // Where no plan converges under a duty cycle: the test of solve/duty_bound.hpp, the
  // most the windows let the thrust deliver along its dual direction (a proven upper
  // bound) and what the target needs along it [m/s]; the bound below the target proves
  // the pair infeasible. NaN where the test was not run.
  double duty_reach_bound_mps = NAN;
  double duty_target_mps = NAN;
  std::string message;
  // How the plan's burns are steered: "primer" (the maximum principle's direction on every
  // arc), or "fixed_per_burn" (solve/fixed_steering.hpp: every burn min_burn_s long at full
  // thrust in one fixed RTN direction, alpha and beta per burn, in burn order; the result
  // then has no costates).
  std::string steering = "primer";
  double fixed_burn_s = NAN;  // every fixed-steered burn's length [s]: min_burn_s, or a free length above it
  std::vector<double> fixed_alpha_rad, fixed_beta_rad;
  // The fixed-steered plan's checks, one sentence each with its figure and verdict, and
  // those of the primer law that do not apply to it.
  std::vector<std::string> fixed_steering_checks;
};

}  // namespace roeopt
