#include "io/config_writer.hpp"
#include "io/text_util.hpp"

#include <cmath>
#include <sstream>

namespace roeopt {

namespace {

void write_list(std::ostringstream& yaml, const char* name, const vec6& values, std::size_t count) {
  yaml << "  " << name << ": [";
  for (std::size_t i = 0; i < count; ++i)
    yaml << (i ? ", " : "") << format_round_trip(values[static_cast<Eigen::Index>(i)]);
  yaml << "]\n";
}

void write_chief(std::ostringstream& yaml, const chief_record& chief, const config_as_written& written) {
  yaml << "chief:\n";
  if (!written.altitude)
    yaml << "  semi_major_axis_km: " << format_round_trip(written.axis_km) << "\n";
  else
    yaml << "  altitude_km: " << format_round_trip(written.axis_km)
         << "  # a = " << format_round_trip(chief.semi_major_axis_km) << " km\n";
  yaml << "  eccentricity: " << format_round_trip(chief.eccentricity) << "\n"
       << "  inclination_deg: " << format_round_trip(chief.inclination_deg) << "\n"
       << "  raan_deg: " << format_round_trip(chief.raan_deg) << "\n"
       << "  arg_perigee_deg: " << format_round_trip(chief.arg_perigee_deg) << "\n"
       << "  mean_anomaly_deg: " << format_round_trip(chief.mean_anomaly_deg) << "\n";
}

void write_deputy_and_maneuver(std::ostringstream& yaml, const transfer_problem& problem,
                               const config_as_written& written) {
  yaml << "deputy:\n"
       << "  mass_kg: " << format_round_trip(problem.mass_kg) << "\n"
       << "  isp_s: " << format_round_trip(written.isp_s) << "\n";
  if (written.power)
    yaml << "  power_W: " << format_round_trip(problem.power->power_W) << "  # thrust "
         << format_round_trip(problem.thrust_N) << " N = 2 efficiency power_W / (g0 isp_s)\n"
         << "  efficiency: " << format_round_trip(problem.power->efficiency) << "\n"
         << "  specific_mass_kg_per_W: " << format_round_trip(problem.power->specific_mass_kg_per_W) << "\n";
  else if (!written.thrust_accel)
    yaml << "  thrust_N: " << format_round_trip(problem.thrust_N) << "\n";
  else
    yaml << "  thrust_accel_mps2: " << format_round_trip(written.thrust_accel_mps2) << "  # thrust "
         << format_round_trip(problem.thrust_N) << " N\n";
  yaml << "maneuver:\n";
  if (written.revolutions)
    yaml << "  revolutions: " << format_round_trip(written.revolutions_value) << "  # duration "
         << format_round_trip(problem.duration_s) << " s\n";
  else
    yaml << "  duration_s: " << format_round_trip(problem.duration_s) << "\n";
  const auto dimension = static_cast<std::size_t>(problem.dimension);
  write_list(yaml, "roe_initial_m", problem.roe_initial_m, dimension);
  write_list(yaml, "roe_final_m", problem.roe_final_m, dimension);
}

// Every solver option, in the table's order (that of solver_options).
void write_solver(std::ostringstream& yaml, const solver_options& options) {
  yaml << "solver:\n";
  for (const auto& option : solver_option_table()) {
    yaml << "  " << option.name << ": ";
    if (option.number)
      yaml << format_round_trip(options.*option.number);
    else if (option.integer)
      yaml << options.*option.integer;
    else
      yaml << option.word_value(options);
    yaml << "\n";
  }
}

void write_guess(std::ostringstream& yaml, const costate_guess& guess, const config_as_written& written) {
  yaml << "guess:\n";
  write_list(yaml, "lambda0", guess.lambda0, written.lambda0_entries);
  yaml << "  lambda_m0: " << format_round_trip(guess.lambda_m0) << "\n";
  if (written.reach_direction) write_list(yaml, "reach_direction", guess.reach_minimiser, 6);
}

}  // namespace

std::string write_resolved_yaml(const case_config& config, const config_as_written& written) {
  std::ostringstream yaml;
  yaml << "# Resolved roeopt config (every default filled in) from " << config.source_name << "\n";
  write_chief(yaml, config.chief, written);
  write_deputy_and_maneuver(yaml, config.problem, written);
  write_solver(yaml, config.solver);
  yaml << "output:\n  trajectory_samples: " << config.output.trajectory_samples
       << "\n  oem_step_s: " << format_round_trip(config.output.oem_step_s) << "\n";
  if (config.guess) write_guess(yaml, *config.guess, written);
  yaml << "model: " << to_string(config.problem.model) << "\n";
  // As written: the text is the instant (an offset is kept, not converted).
  if (config.epoch) yaml << "epoch: " << written.epoch_text << "\n";
  if (config.eclipse.model != eclipse_model::none)
    yaml << "eclipse:\n  model: " << to_string(config.eclipse.model)
         << "\n  shadow_of: " << to_string(config.eclipse.shadow_of) << "\n";
  if (config.truth.enabled) {
    const truth_options& t = config.truth;
    yaml << "truth:\n  model: " << to_string(t.model) << "\n  refine: " << (t.refine ? "true" : "false")
         << "\n  tolerance_m: " << format_round_trip(t.tolerance_m) << "\n  max_rounds: " << t.max_rounds << "\n";
  }
  if (config.operations.enabled) {
    const operations_options& o = config.operations;
    yaml << "operations:\n  min_burn_s: " << format_round_trip(o.min_burn_s)
         << "\n  min_coast_s: " << format_round_trip(o.min_coast_s) << "\n";
    if (std::isfinite(o.max_burn_s)) yaml << "  max_burn_s: " << format_round_trip(o.max_burn_s) << "\n";
    if (o.duty_cycle)
      yaml << "  duty_cycle: {window_s: " << format_round_trip(o.duty_cycle->window_s)
           << ", max_on_s: " << format_round_trip(o.duty_cycle->max_on_s) << "}\n";
  }
  if (config.safety.min_rn_distance_m)
    yaml << "safety:\n  min_rn_distance_m: " << format_round_trip(*config.safety.min_rn_distance_m) << "\n";
  return yaml.str();
}

}  // namespace roeopt
