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
  solve_unrestricted_reference(config.problem, config.solver, result);  // delta_v_without_eclipse_mps
  return result;
}

}  // namespace roeopt
