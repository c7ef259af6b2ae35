// `roeopt export TABLE --point N [--burns F.csv] [--opm F.opm] [--oem F.oem] [--epoch UTC] [--truth MODEL]`:
// the flight-dynamics exports of one converged point of a sweep table, its config rebuilt
// from the sweep and base texts the table stores.
#include <iostream>
#include <memory>

#include "app/commands.hpp"
#include "core/utc_time.hpp"
#include "dynamics/truth_propagation.hpp"
#include "io/plan_exports.hpp"
#include "io/sweep_file_error.hpp"

namespace roeopt::app {

namespace {

struct export_arguments {
  std::string table;
  long long point = -1;
  export_paths paths;
  std::string epoch;        // overrides the base config's epoch
  std::string truth_model;  // --truth: the OEM from the truth flight
};

int run_export(const export_arguments& args) {
  if (!args.paths.any()) {
    std::cerr << "roeopt export: nothing to export: give --burns, --opm or --oem\n";
    return exit_usage;
  }
  table_point point;
  try {
    point = read_table_point(args.table, args.point);
  } catch (const sweep_file_error& e) {
    std::cerr << "roeopt export: " << e.what() << "\n";
    return exit_io_error;
  } catch (const std::out_of_range& e) {
    std::cerr << "roeopt export: " << e.what() << "\n";
    return exit_usage;
  } catch (const point_not_exportable& e) {
    std::cerr << "roeopt export: " << e.what() << "\n";
    return e.status() == solve_status::infeasible ? exit_infeasible : exit_not_converged;
  } catch (const config_error& e) {
    std::cerr << "roeopt export: bad config: " << e.what() << "\n";
    return exit_bad_config;
  }
  case_config& config = point.config;
  try {
    if (!args.epoch.empty()) {
      try {
        config.epoch = parse_utc_time(args.epoch);
      } catch (const std::invalid_argument& e) {
        throw config_error("--epoch", 0, "epoch", e.what());
      }
    }
    if (!args.truth_model.empty()) {
      const auto model = truth_model_from_string(args.truth_model);
      if (!model) throw config_error("--truth", 0, "truth.model", "must be two-body or j2");
      config.truth.enabled = true;
      config.truth.model = *model;
    }
    require_epoch(config, args.paths);
  } catch (const config_error& e) {
    std::cerr << "roeopt export: bad config: " << e.what() << "\n";
    return exit_bad_config;
  }
  try {
    write_plan_exports(config, point.plan, args.paths);
  } catch (const std::exception& e) {
    std::cerr << "roeopt export: cannot write the exports: " << e.what() << "\n";
    return exit_io_error;
  }
  return exit_converged;
}

}  // namespace

command_runner register_export(CLI::App& app) {
  auto args = std::make_shared<export_arguments>();
  CLI::App* sub = app.add_subcommand("export", "Write the burn table and CCSDS messages of one sweep table point");
  sub->add_option("table", args->table, "sweep result table (HDF5)")->required();
  sub->add_option("--point", args->point, "the point id (the table's point_id column)")
      ->required()
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--burns", args->paths.burns, "write the burn table (CSV)");
  sub->add_option("--opm", args->paths.opm, "write a CCSDS Orbit Parameter Message (KVN)");
  sub->add_option("--oem", args->paths.oem, "write a CCSDS Orbit Ephemeris Message (KVN)");
  sub->add_option("--epoch", args->epoch, "the UTC of t = 0 (ISO 8601), where the base config has no epoch");
  sub->add_option("--truth", args->truth_model, "the OEM from the truth flight: two-body or j2");
  return [args] { return run_export(*args); };
}

}  // namespace roeopt::app
