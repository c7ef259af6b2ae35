// `roeopt export TABLE --point N [--burns F.csv] [--opm F.opm] [--oem F.oem] [--epoch UTC] [--truth MODEL]`:
// the flight-dynamics exports of one converged point of a sweep table, its config rebuilt
// from the sweep and base texts the table stores.
#include <iostream>
#include <memory>

#include "app/commands.hpp"
#include "core/utc_time.hpp"
#include "dynamics/truth_propagation.hpp"
#include "io/plan_exports.hpp"
#include "io/sweep_config.hpp"
#include "io/sweep_table.hpp"

namespace roeopt::app {

namespace {

struct export_arguments {
  std::string table;
  long long point = -1;
  export_paths paths;
  std::string epoch;        // overrides the base config's epoch
  std::string truth_model;  // --truth: the OEM from the truth flight
};

// The point's plan as a result: its costates and its switch list, which every
// propagation follows (schedule_prescribed: the table's switches are the answer's, also
// for a point solved under operations constraints).
solve_result plan_of(const sweep::point_row& row) {
  solve_result r;
  r.status = solve_status::converged;
  r.message = row.message;
  for (int i = 0; i < 6; ++i) r.lambda0[i] = row.lambda0.value()[static_cast<std::size_t>(i)];
  r.lambda_m0 = row.lambda_m0.value();
  r.switch_times_s = row.switch_times_s;
  r.thrust_on_at_start = row.thrust_on_at_start.value_or(false);
  r.burn_arcs = row.burn_arcs.value_or(0);
  r.delta_v_mps = row.delta_v_mps.value_or(NAN);
  r.propellant_kg = row.propellant_kg.value_or(NAN);
  r.final_mass_kg = row.final_mass_kg.value_or(NAN);
  r.burn_time_s = row.burn_time_s.value_or(NAN);
  r.schedule_prescribed = true;
  return r;
}

int run_export(const export_arguments& args) {
  if (!args.paths.any()) {
    std::cerr << "roeopt export: nothing to export: give --burns, --opm or --oem\n";
    return exit_usage;
  }
  sweep_table table;
  try {
    table = read_table(args.table);
  } catch (const sweep_file_error& e) {
    std::cerr << "roeopt export: " << e.what() << "\n";
    return exit_io_error;
  }
  const sweep::point_row* row = nullptr;
  for (const auto& r : table.rows)
    if (r.point_id == args.point) row = &r;
  if (!row) {
    std::cerr << "roeopt export: " << args.table << " has no row for point " << args.point << "\n";
    return exit_usage;
  }
  if (row->status != sweep::point_status::converged || !row->lambda0 || !row->lambda_m0) {
    std::cerr << "roeopt export: point " << args.point << " is " << sweep::to_string(row->status)
              << ": no plan to export (" << row->message << ")\n";
    return row->status == sweep::point_status::infeasible ? exit_infeasible : exit_not_converged;
  }
  case_config config;
  try {
    const sweep_definition sweep = parse_stored_sweep(table.header.sweep_yaml, table.header.base_yaml, args.table);
    const sweep_expander expander(sweep);
    config = expander.point_config(args.point);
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
    write_plan_exports(config, plan_of(*row), args.paths);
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
