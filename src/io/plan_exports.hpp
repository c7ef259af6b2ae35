#pragma once
// The flight-dynamics exports of a solved plan: the burn table (io/burn_table), the CCSDS
// OPM and OEM (io/ccsds_writer), assembled from the solution's figures (solve/plan_export)
// and the config's epoch. `roeopt solve --burns/--opm/--oem`, `roeopt export` and the
// Python module all write them through here.
#include <stdexcept>
#include <string>

#include "io/case_config.hpp"
#include "solve/solver.hpp"

namespace roeopt {

struct export_paths {
  std::string burns, opm, oem;  // empty: not asked for
  bool any() const { return !burns.empty() || !opm.empty() || !oem.empty(); }
  // "--burns, --opm" (the flags asked for), for messages.
  std::string flags() const;
};

// An export the config cannot give: no epoch (config_error at key 'epoch', exit 65), or a
// plan that is not converged (export_error).
class export_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws config_error (key 'epoch') unless the config has an epoch; what the CLI checks
// before it solves anything.
void require_epoch(const case_config& config, const export_paths& paths);

// The three texts (the files are written whole by write_plan_exports).
std::string burn_table_text(const case_config& config, const solve_result& result);
std::string opm_text_of(const case_config& config, const solve_result& result);
// The ephemeris: the truth flight when config.truth.enabled, else the plan mapped to
// Cartesian (solve/plan_export.hpp), every output.oem_step_s.
std::string oem_text_of(const case_config& config, const solve_result& result);

// Writes each asked-for file atomically. Throws config_error without an epoch,
// export_error for a result without a converged plan, std::runtime_error when a file
// cannot be written.
void write_plan_exports(const case_config& config, const solve_result& result, const export_paths& paths);

}  // namespace roeopt
