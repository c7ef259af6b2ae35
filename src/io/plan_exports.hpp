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

// One converged point of a sweep table as a config and a plan: the config rebuilt from the
// sweep and base texts the table stores (the point's axes applied), the plan from the
// row's costates and switch list (which every propagation follows, schedule_prescribed:
// also right for a point solved under operations constraints).
struct table_point {
  case_config config;
  solve_result plan;
};
// Throws sweep_file_error for a table that cannot be read, std::out_of_range for a point
// the table has no row for, point_not_exportable for a row that did not converge,
// config_error for a stored config that no longer resolves.
class point_not_exportable : public std::runtime_error {
 public:
  point_not_exportable(const std::string& what, solve_status status) : std::runtime_error(what), m_status(status) {}
  solve_status status() const { return m_status; }

 private:
  solve_status m_status;
};
table_point read_table_point(const std::string& table_path, std::int64_t point);

// Writes each asked-for file atomically. Throws config_error without an epoch,
// export_error for a result without a converged plan, std::runtime_error when a file
// cannot be written.
void write_plan_exports(const case_config& config, const solve_result& result, const export_paths& paths);

}  // namespace roeopt
