#pragma once
// `roeopt impulsive` without its command line: the run (optimum, or a fixed scheme and
// the optimum to compare with) and its `--json` object. One source for the CLI and the
// Python module (roeopt.impulsive).
#include <optional>
#include <string>
#include <vector>

#include "dynamics/eclipse.hpp"
#include "ocp/problem.hpp"
#include "solve/impulsive.hpp"

namespace roeopt {

struct impulsive_run {
  impulsive_result result;                  // the optimum, or the fixed scheme
  std::optional<impulsive_result> optimum;  // set for a fixed scheme: the free-time optimum
  // Set where the thrust is restricted (an eclipse): the free-time optimum with thrust
  // available throughout, the price of the dark.
  std::optional<impulsive_result> unrestricted;
  bool fixed() const { return optimum.has_value(); }
};

// The free-time optimum, or, when `times_s` or `arg_latitudes_rad` is non-empty, the
// optimal vectors of that fixed scheme (times t = (u - theta0) / n for the latitudes u,
// thesis Table 4) and the optimum; where the problem's thrust is restricted, also the
// unrestricted optimum (one more free-time solve). Throws std::invalid_argument as the
// solvers do.
impulsive_run run_impulsive(const transfer_problem& problem, const std::vector<double>& times_s,
                            const std::vector<double>& arg_latitudes_rad, const impulsive_options& options = {});

// One JSON object on one line (README "Impulsive optimum"); NaN and Inf become null.
// The propellant is at `isp_s` for the deputy's initial mass `mass_kg`; `eclipse` is the
// config's shadow (its `eclipse` object, as `roeopt solve --json` writes it).
std::string to_json(const impulsive_run& run, double isp_s, double mass_kg, const eclipse_timeline& eclipse);

}  // namespace roeopt
