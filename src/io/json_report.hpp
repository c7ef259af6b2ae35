#pragma once
// Reports of one solve: the `--json` object (whose keys are a contract), a short human report, and
// reading a previous `--json` output back as a warm-start guess (`--guess-from`).
#include <string>

#include "io/case_config.hpp"
#include "solve/solver.hpp"

namespace roeopt {

// One JSON object on one line. Numbers in full precision (%.17g); NaN and Inf become null.
// lambda0 always has 6 entries (zeros out of plane for a planar case).
std::string to_json(const case_config& config, const solve_result& result);

// The `eclipse` object of the JSON (model, intervals_s, umbra_s, shadow_fraction:
// result_fields.hpp's eclipse_fields), also in `roeopt impulsive --json`.
std::string eclipse_json(const eclipse_timeline& eclipse);

// A dozen lines for a terminal: status, cost, burn structure, verification, timing.
std::string to_human_report(const case_config& config, const solve_result& result);

// lambda0 (4 or 6 numbers) and lambda_m0 from a `roeopt solve --json` output file.
// Throws config_error naming the file and key.
costate_guess read_guess_json(const std::string& path);

}  // namespace roeopt
