#pragma once
// What the truth check of a solution reports (model.md sec. 9): the manoeuvre flown in
// nonlinear two-body or J2 dynamics and, with refinement, re-planned until the real
// manoeuvre lands on the target (issue 9 contract: JSON `truth`, HDF5 `/truth/`).
#include <string>
#include <vector>

#include "core/types.hpp"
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
};

struct truth_report {
  truth_model model = truth_model::two_body;
  bool ok = false;                                     // the flight itself succeeded (false: e.g. it reached the Earth)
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
  // The certified lower bound of the requested target: the first plan's dual_bound_mps.
  // After refinement the result's dual_bound_mps and optimality_gap certify the shifted
  // target the last plan was solved for, this the requested one (both in the planner
  // model) [m/s].
  double requested_target_dual_bound_mps = NAN;
  double elapsed_s = 0;               // wall time of the flights and re-solves [s]
  std::vector<truth_sample> samples;  // of the last flight, when asked for
};

}  // namespace roeopt
