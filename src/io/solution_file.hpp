#pragma once
// The HDF5 file of one solve (`roeopt solve --out FILE.h5`), schema_version 1:
//   /trajectory/{t_s, arg_latitude_rad, roe_m (N x 6), mass_kg, thrust_on (int8), alpha_rad,
//                beta_rad, switching_function, hill_m (N x 3: radial out, along-track, cross-track)}
//   /switch_times_s                 exact on/off switching instants [s]
//   /summary/*                      every solve_result field (1-element datasets; status and
//                                   message as strings; /summary/checks/* the verification report)
//   /problem/*                      the decoded problem in SI units
//   /config                         the resolved YAML config (string)
//   root attributes roeopt_version, git_commit, created_utc, schema_version, status
// Every dataset has a "units" attribute ("1" for dimensionless).
#include <optional>
#include <string>

#include "io/case_config.hpp"
#include "solve/solver.hpp"

namespace roeopt {

inline constexpr int solution_schema_version = 1;

// Writes atomically (hdf5_writer); throws hdf5_error on failure. Without a trajectory
// (an infeasible case) only /summary, /problem, /switch_times_s and /config are written.
void write_solution_file(const std::string& path, const case_config& config, const solve_result& result,
                         const std::optional<trajectory_samples>& trajectory);

}  // namespace roeopt
