// solve_case (io/case_config.hpp): what `roeopt solve` and roeopt.solve run on a config.
// Its own unit, so that the parsers' light library (CMakeLists.txt) can hold
// case_config.cpp without the solver.
#include "io/case_config.hpp"
#include "solve/passive_safety.hpp"
#include "solve/truth_check.hpp"

namespace roeopt {

solve_result solve_case(const case_config& config) {
  solve_result result = solve_with_truth(config.problem, config.solver, config.guess, config.truth, config.operations);
  add_passive_safety(config.problem, config.solver, config.safety, result);
  add_eclipse_free_reference(config, false, result);
  return result;
}

void add_eclipse_free_reference(const case_config& config, bool at_solved_isp, solve_result& result) {
  if (config.eclipse.model == eclipse_model::none) return;
  if (!config.problem.thrust_restricted()) {
    if (result.status == solve_status::converged) result.delta_v_unrestricted_mps = result.delta_v_mps;
    return;
  }
  transfer_problem same = config.problem;
  if (at_solved_isp) {
    if (!(result.exhaust_velocity_mps > 0) || !(result.thrust_N > 0)) return;
    same.exhaust_velocity_mps = result.exhaust_velocity_mps;
    same.thrust_N = result.thrust_N;
  }
  solve_unrestricted_reference(same, config.solver, result);
}

}  // namespace roeopt
