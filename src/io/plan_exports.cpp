#include "io/plan_exports.hpp"

#include <filesystem>

#include "io/burn_table.hpp"
#include "io/ccsds_writer.hpp"
#include "io/sweep_config.hpp"
#include "io/sweep_table.hpp"
#include "io/text_util.hpp"
#include "solve/plan_export.hpp"
#include "solve/truth_check.hpp"

namespace roeopt {

namespace {

// CCSDS ASCII time code A to the microsecond (the switch times are solved to ~1e-6 s).
constexpr int time_decimals = 6;

std::string utc_at(const case_config& config, double t_s) {
  return config.epoch->plus_seconds(t_s).ccsds(time_decimals);
}

void require_plan(const solve_result& result) {
  if (result.status != solve_status::converged)
    throw export_error(std::string("no plan to export: the solve is ") + to_string(result.status) +
                       (result.message.empty() ? "" : " (" + result.message + ")"));
}

odm_identity identity_of(const case_config& config) {
  odm_identity id;
  id.creation_date = utc_timestamp();
  id.creation_date.pop_back();  // CCSDS ASCII time code A has no zone letter (UTC is TIME_SYSTEM's)
  id.object_name = "DEPUTY";
  id.object_id = "UNKNOWN";  // no international designator: a planned vehicle
  id.comments = {
      "roeopt plan of " + std::filesystem::path(config.source_name).filename().string(),
      std::string("planner model ") + to_string(config.problem.model) + ", epoch t = 0 at " + utc_at(config, 0.0)};
  return id;
}

// The map of the deputy's state at t = 0: the truth flight's when one is configured,
// else the one matching the planner (two-body for keplerian, J2 mean -> osculating for j2).
truth_model state_map(const case_config& config) {
  if (config.truth.enabled) return config.truth.model;
  return config.problem.model == planner_model_kind::j2 ? truth_model::j2 : truth_model::two_body;
}

std::vector<burn_record> burns_of(const case_config& config, const solve_result& result) {
  // The arcs clipped to where thrust is available: a shadow edge ends or starts a burn.
  return burn_records(
      config.problem, config.solver, result,
      burn_intervals_s(result, config.problem.duration_s, as_planned(config.problem, result).availability.get()));
}

}  // namespace

std::string export_paths::flags() const {
  std::vector<std::string> f;
  if (!burns.empty()) f.emplace_back("--burns");
  if (!opm.empty()) f.emplace_back("--opm");
  if (!oem.empty()) f.emplace_back("--oem");
  return join(f);
}

namespace {
// How many of the exports are asked for (the rule's verb agrees with it).
int exports_asked(const export_paths& paths) {
  return static_cast<int>(!paths.burns.empty()) + static_cast<int>(!paths.opm.empty()) +
         static_cast<int>(!paths.oem.empty());
}
}  // namespace

void require_epoch(const case_config& config, const export_paths& paths) {
  if (paths.any() && !config.epoch)
    throw config_error(config.source_name, 0, "epoch",
                       paths.flags() + (exports_asked(paths) == 1 ? " needs" : " need") +
                           " an epoch, the UTC of t = 0 (e.g. epoch: 2027-03-20T12:00:00Z)");
}

std::string burn_table_text(const case_config& config, const solve_result& result) {
  require_epoch(config, {"-", "", ""});
  require_plan(result);
  const auto burns = burns_of(config, result);
  std::vector<std::string> start, end;
  for (const auto& b : burns) {
    start.push_back(utc_at(config, b.start_s) + "Z");
    end.push_back(utc_at(config, b.end_s) + "Z");
  }
  return burn_table_csv(burns, start, end);
}

std::string opm_text_of(const case_config& config, const solve_result& result) {
  require_epoch(config, {"", "-", ""});
  require_plan(result);
  opm_message m;
  m.identity = identity_of(config);
  m.epoch = utc_at(config, 0.0);
  m.state =
      deputy_cartesian_state(chief_elements(config.problem.chief), config.problem.roe_initial_m, state_map(config));
  m.mass_kg = config.problem.mass_kg;
  for (const auto& b : burns_of(config, result))
    m.maneuvers.push_back({utc_at(config, b.start_s), b.duration_s, b.mass_after_kg - b.mass_before_kg, b.dv_rtn_mps});
  return opm_text(m);
}

std::string oem_text_of(const case_config& config, const solve_result& result) {
  require_epoch(config, {"", "", "-"});
  require_plan(result);
  oem_message m;
  m.identity = identity_of(config);
  const double step = config.output.oem_step_s;
  const auto points = config.truth.enabled ? truth_ephemeris(config.problem, result, config.truth.model, step)
                                           : plan_ephemeris(config.problem, config.solver, result, step);
  m.identity.comments.push_back(config.truth.enabled
                                    ? std::string("the truth flight (") + to_string(config.truth.model) +
                                          " dynamics) of the plan, model.md sec. 9"
                                    : "the plan's mean ROE mapped to Cartesian states (no truth flight)");
  for (const auto& p : points) m.lines.push_back({utc_at(config, p.t_s), p.deputy});
  return oem_text(m);
}

table_point read_table_point(const std::string& table_path, std::int64_t point) {
  const sweep_table table = read_table(table_path);
  const sweep::point_row* row = nullptr;
  for (const auto& r : table.rows)
    if (r.point_id == point) row = &r;
  if (!row) throw std::out_of_range(table_path + " has no row for point " + std::to_string(point));
  if (row->status != sweep::point_status::converged || !row->lambda0 || !row->lambda_m0)
    throw point_not_exportable(
        "point " + std::to_string(point) + " is " + sweep::to_string(row->status) + ": no plan to export (" +
            row->message + ")",
        row->status == sweep::point_status::infeasible ? solve_status::infeasible : solve_status::failed);
  const sweep_definition sweep = parse_stored_sweep(table.header.sweep_yaml, table.header.base_yaml, table_path);
  const sweep_expander expander(sweep);
  table_point out;
  out.config = expander.point_config(point);
  solve_result& r = out.plan;
  r.status = solve_status::converged;
  r.message = row->message;
  for (int i = 0; i < 6; ++i) r.lambda0[i] = row->lambda0.value()[static_cast<std::size_t>(i)];
  r.lambda_m0 = row->lambda_m0.value();
  r.switch_times_s = row->switch_times_s;
  r.thrust_on_at_start = row->thrust_on_at_start.value_or(false);
  r.burn_arcs = row->burn_arcs.value_or(0);
  r.delta_v_mps = row->delta_v_mps.value_or(NAN);
  r.propellant_kg = row->propellant_kg.value_or(NAN);
  r.final_mass_kg = row->final_mass_kg.value_or(NAN);
  r.burn_time_s = row->burn_time_s.value_or(NAN);
  r.schedule_prescribed = true;
  return out;
}

void write_plan_exports(const case_config& config, const solve_result& result, const export_paths& paths) {
  require_epoch(config, paths);
  if (!paths.any()) return;
  require_plan(result);
  // Every text first, so that a failure writes no file.
  const std::string burns = paths.burns.empty() ? "" : burn_table_text(config, result);
  const std::string opm = paths.opm.empty() ? "" : opm_text_of(config, result);
  const std::string oem = paths.oem.empty() ? "" : oem_text_of(config, result);
  if (!paths.burns.empty()) write_text_file(paths.burns, burns);
  if (!paths.opm.empty()) write_text_file(paths.opm, opm);
  if (!paths.oem.empty()) write_text_file(paths.oem, oem);
}

}  // namespace roeopt
