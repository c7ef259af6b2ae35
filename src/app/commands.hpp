#pragma once
// Subcommands of the roeopt executable. Each registers itself on the CLI11 app
// and returns through exit codes (issue 2): 0 converged, 3 infeasible,
// 4 not converged, 65 bad config, 2 bad usage.
#include <CLI/CLI.hpp>

namespace roeopt::app {

inline constexpr int exit_converged = 0;
inline constexpr int exit_usage = 2;
inline constexpr int exit_infeasible = 3;
inline constexpr int exit_not_converged = 4;
inline constexpr int exit_bad_config = 65;
inline constexpr int exit_io_error = 74;  // EX_IOERR: a file could not be written or read

// Each returns a callback run when the subcommand was chosen; it yields the exit code.
using command_runner = std::function<int()>;
command_runner register_solve(CLI::App& app);
command_runner register_sweep(CLI::App& app);      // sweep, merge, inspect (issue 3)
command_runner register_merge(CLI::App& app);
command_runner register_inspect(CLI::App& app);
command_runner register_impulsive(CLI::App& app);  // issue 4

}  // namespace roeopt::app
