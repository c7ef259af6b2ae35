#pragma once
// What the truth check of a solution reports (model.md sec. 9): the manoeuvre flown in
// nonlinear two-body or J2 dynamics and, with refinement, re-planned until the real
// manoeuvre lands on the target (a contract: JSON `truth`, HDF5 `/truth/`).
#include <string>
#include <vector>

#include "core/types.hpp"
#include "dynamics/eclipse.hpp"
#include "dynamics/truth_propagation.hpp"

namespace roeopt {

// Config `truth: {model, refine, tolerance_m, max_rounds}`, CLI --truth / --refine.
struct truth_options {
  bool enabled = false;  // fly the answer at all
  truth_model model = truth_model::two_body;
  bool refine = false;        // close the loop by target shifting
  double tolerance_m = 0.01;  // refined: max |truth miss| component [m], > 0
  int max_rounds = 10;        // refinement re-solves, in [1, 100]
  int samples = 0;            // sampled states for /truth/ (0: none), 0 or >= 2
  // The config's eclipse: the flight takes the thrust in the DEPUTY's own shadow (the
  // planner took it along the chief's orbit), from the Sun at epoch_julian_date + t.
  eclipse_model shadow = eclipse_model::none;
  double epoch_julian_date = 0;
  // eclipse.shadow_of: with deputy, every plan (the first and each refinement's) takes nu
  // along its own planned deputy path (solve/deputy_shadow.hpp).
  shadow_body plan_shadow_of = shadow_body::chief;
};

// How refinement ended (JSON truth.refine_termination, sweep column
// truth_refine_termination): not_refined without --refine (or a plan never flown),
// landed within tolerance, diverged (a round's miss grew instead of shrinking: stopped
// there), max_rounds without landing, a re-planned solve that failed, or a failed flight.
enum class refine_termination { not_refined, landed, diverged, max_rounds, solve_failed, flight_failed };
const char* to_string(refine_termination termination);

struct truth_report {
  truth_model model = truth_model::two_body;
  bool flown = false;  // the flight itself succeeded (false: not flown, or e.g. it reached the Earth)
  // truth_options::tolerance_m: the largest miss component the answer may have [m].
  double tolerance_m = NAN;
  std::string message;                                 // why not, or a summary
  double terminal_error_m = NAN;                       // max over the problem's components of |X_truth(tf) - Xf| [m]
  vec6 terminal_error_vector_m = vec6::Constant(NAN);  // X_truth(tf) - Xf, mean ROE [m]
  double final_mass_kg = NAN;
  double delta_v_mps = NAN;
  // With refinement: re-solves made, delta-v of the reported (refined) plan minus that of
  // the first plan [m/s], and the total target shift applied to the planner [m].
  int refine_iterations = 0;
  double delta_v_change_mps = 0;
  vec6 target_shift_m = vec6::Zero();
  refine_termination refine_end = refine_termination::not_refined;
  // The truth miss (max component, m) of every flight of the refinement: the first
  // plan's, then each re-planned one's, in order; empty without refinement. Refinement
  // stops early, `diverged`, when a round's miss does not shrink.
  std::vector<double> refine_history_m;
  bool diverged = false;
  // The certified lower bound of the requested target: the first plan's dual_bound_mps.
  // After refinement the result's dual_bound_mps and optimality_gap certify the shifted
  // target the last plan was solved for, this the requested one (both in the planner
  // model) [m/s].
  double requested_target_dual_bound_mps = NAN;
  double elapsed_s = 0;  // wall time of the flights and re-solves [s]
  // With an eclipse: planned full-thrust seconds the deputy's own shadow took away
  // (negative: gave), (m_f,flown - m_f,plan) c / T of the last flight; NaN without one.
  double thrust_in_own_shadow_s = NAN;
  std::vector<truth_sample> samples;  // of the last flight, when asked for

  // What the JSON's and /truth's `ok` says: flown, and every miss component within
  // tolerance_m (NaN compares false: a flight without a miss is not ok).
  bool ok() const { return flown && terminal_error_m <= tolerance_m; }
};

}  // namespace roeopt
