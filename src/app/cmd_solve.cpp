// `roeopt solve CASE.yaml [--json] [--out FILE.h5] [--set key.path=value]... [--guess-from PREV.json] [--burns F.csv] [--opm F.opm] [--oem F.oem]`
#include <iostream>
#include <memory>
#include <optional>

#include "app/commands.hpp"
#include "io/case_config.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_report.hpp"
#include "io/plan_exports.hpp"
#include "io/solution_file.hpp"
#include "solve/solver.hpp"

namespace roeopt::app {

namespace {

// EX_SOFTWARE: an exception the solver contract does not foresee (a bug, not bad input).
constexpr int exit_internal_error = 70;

struct solve_arguments {
  std::string case_path;
  std::vector<std::string> overrides;
  std::string out_path;
  std::string guess_path;
  std::string truth_model;  // --truth two-body|j2 (overrides the config's truth.model)
  bool refine = false;      // --refine
  bool json = false;
  export_paths exports;  // --burns, --opm, --oem
};

int exit_code(solve_status status) {
  switch (status) {
    case solve_status::converged: return exit_converged;
    case solve_status::infeasible: return exit_infeasible;
    case solve_status::failed: return exit_not_converged;
  }
  return exit_not_converged;
}

int run_solve(const solve_arguments& args) {
  // Everything the user can get wrong is checked before anything is solved or written.
  case_config config;
  try {
    // --truth and --refine are the config's truth.model and truth.refine, set after the
    // --set overrides: the decoder validates them, and its errors name the flag and key.
    std::vector<flag_assignment> flags;
    if (!args.truth_model.empty()) flags.push_back({"--truth", "truth.model=" + args.truth_model});
    if (args.refine && args.truth_model.empty() && !load_case_config(args.case_path, args.overrides).truth.enabled) {
      std::cerr
          << "roeopt solve: bad config: --refine needs --truth (or a truth: block with its model in the config)\n";
      return exit_bad_config;
    }
    if (args.refine) flags.push_back({"--refine", "truth.refine=true"});
    config = load_case_config(args.case_path, args.overrides, flags);
    if (!args.guess_path.empty()) config.guess = read_guess_json(args.guess_path);
    if (!args.out_path.empty()) config.truth.samples = config.output.trajectory_samples;
    require_epoch(config, args.exports);
  } catch (const config_error& error) {
    std::cerr << "roeopt solve: bad config: " << error.what() << "\n";
    return exit_bad_config;
  }

  solve_result result;
  try {
    result = solve_case(config);
  } catch (const std::invalid_argument& error) {
    // The config decoder should have caught this; report it as a config problem all the same.
    std::cerr << "roeopt solve: bad config: " << config.source_name << ": " << error.what() << "\n";
    return exit_bad_config;
  } catch (const std::exception& error) {
    std::cerr << "roeopt solve: internal error: " << error.what() << "\n";
    return exit_internal_error;
  }

  for (const auto& warning : result.warnings) std::cerr << "roeopt solve: warning: " << warning << "\n";
  int code = exit_code(result.status);
  if (!args.out_path.empty()) {
    try {
      // Converged and failed results get the trajectory (the latter for diagnosis); an
      // infeasible case has no trajectory, only its summary and config.
      std::optional<trajectory_samples> trajectory;
      if (result.status != solve_status::infeasible)
        trajectory = sample_trajectory(config.problem, config.solver, result, config.output.trajectory_samples);
      write_solution_file(args.out_path, config, result, trajectory);
    } catch (const hdf5_error& error) {
      std::cerr << "roeopt solve: cannot write the output: " << error.what() << "\n";
      code = exit_io_error;
    } catch (const std::exception& error) {
      std::cerr << "roeopt solve: cannot write " << args.out_path << ": " << error.what() << "\n";
      code = exit_io_error;
    }
  }

  if (args.exports.any()) {
    if (result.status != solve_status::converged) {
      std::cerr << "roeopt solve: " << args.exports.flags() << ": nothing written: the solve is "
                << to_string(result.status) << "\n";
    } else {
      try {
        write_plan_exports(config, result, args.exports);
      } catch (const std::exception& error) {
        std::cerr << "roeopt solve: cannot write the exports: " << error.what() << "\n";
        code = exit_io_error;
      }
    }
  }

  if (args.json)
    std::cout << to_json(config, result) << std::endl;
  else
    std::cout << to_human_report(config, result) << std::flush;
  return code;
}

}  // namespace

command_runner register_solve(CLI::App& app) {
  auto args = std::make_shared<solve_arguments>();
  CLI::App* sub = app.add_subcommand("solve", "Solve one fuel-optimal transfer from a YAML case");
  sub->add_option("case", args->case_path, "case config (YAML)")->required();
  sub->add_flag("--json", args->json, "print one JSON object on stdout instead of the human report");
  sub->add_option("--out", args->out_path, "write the solution (trajectory, switch times, config) to this HDF5 file");
  // One value per --set, so that `--set a=1 case.yaml` does not swallow the case file.
  sub->add_option("--set", args->overrides, "override a config value: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_size(1);
  sub->add_option("--guess-from", args->guess_path, "start from the costates of a previous --json output");
  sub->add_option("--truth", args->truth_model,
                  "fly the answer in nonlinear dynamics: two-body or j2 (model.md sec. 9); adds `truth` to the output");
  sub->add_option("--burns", args->exports.burns,
                  "write the burn table (CSV, one row per burn; needs `epoch` in the config)");
  sub->add_option(
      "--opm", args->exports.opm,
      "write a CCSDS Orbit Parameter Message (KVN) of the deputy with one maneuver per burn (needs `epoch`)");
  sub->add_option(
      "--oem", args->exports.oem,
      "write a CCSDS Orbit Ephemeris Message (KVN): the truth flight with --truth, else the plan (needs `epoch`)");
  sub->add_flag("--refine", args->refine,
                "re-plan with a shifted target until the truth miss is within truth.tolerance_m (needs --truth)");
  return [args] { return run_solve(*args); };
}

}  // namespace roeopt::app
