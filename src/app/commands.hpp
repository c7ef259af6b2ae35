#pragma once
// Subcommands of the roeopt executable. Each registers itself on the CLI11 app
// and returns through exit codes (sysexits.h where one fits): 0 converged,
// 2 bad usage, 3 infeasible, 4 not converged (a sweep: table written, some rows failed),
// 65 bad config (a changed sweep or another roeopt on resume, a refused merge),
// 70 internal error (an unexpected exception, caught in main for every subcommand),
// 74 a file could not be written or read (corrupt, hostile, full disk),
// 75 the output is locked by another running roeopt (try again later), 130 interrupted.
#include <CLI/CLI.hpp>
#include <ostream>

#include <string>
#include <vector>

namespace roeopt::app {

inline constexpr int exit_converged = 0;
inline constexpr int exit_usage = 2;
inline constexpr int exit_infeasible = 3;
inline constexpr int exit_not_converged = 4;
inline constexpr int exit_bad_config = 65;
inline constexpr int exit_internal = 70;      // EX_SOFTWARE: an unexpected exception (a bug)
inline constexpr int exit_io_error = 74;      // EX_IOERR: a file could not be written or read
inline constexpr int exit_locked = 75;        // EX_TEMPFAIL: another process holds the output's lock
inline constexpr int exit_interrupted = 130;  // 128 + SIGINT, what shells expect after Ctrl-C

// Each returns a callback run when the subcommand was chosen; it yields the exit code.
using command_runner = std::function<int()>;
command_runner register_solve(CLI::App& app);
command_runner register_sweep(CLI::App& app);  // sweep, merge, inspect
command_runner register_merge(CLI::App& app);
command_runner register_inspect(CLI::App& app);
command_runner register_impulsive(CLI::App& app);
command_runner register_isp_trade(CLI::App& app);
command_runner register_export(CLI::App& app);  // one table point's burn table and CCSDS messages

// `roeopt sweep FILE [--threads T] [--out F] [--resume] [--retry-failed] [--progress P]
// [--truth M] [--refine] [--force]` without its command line (the Python module's roeopt.sweep;
// threads 0 = all cores, out "" = the sweep file's output). `truth`: assignments
// "truth.KEY=VALUE" set in the base config, as --truth and --refine set truth.model and
// truth.refine. The same run, journal, resume and exit codes; its report goes to
// console_out and its messages and progress to console_err.
int run_sweep_command(const std::string& file, int threads, const std::string& out, bool resume, bool retry_failed,
                      const std::string& progress, const std::vector<std::string>& truth, bool force,
                      std::ostream& console_out, std::ostream& console_err);

}  // namespace roeopt::app
