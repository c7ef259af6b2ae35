#include "io/config_schema.hpp"
#include "io/text_util.hpp"

#include "solve/solver.hpp"

namespace roeopt {

namespace {

// solver: one key per row of solver_option_table(), with its name and kind.
std::vector<key_spec> solver_keys() {
  std::vector<key_spec> keys;
  for (const auto& option : solver_option_table()) {
    using type = solver_option_spec::value_type;
    keys.push_back({option.name, option.type == type::number    ? value_kind::number
                                 : option.type == type::integer ? value_kind::integer
                                                                : value_kind::word});
  }
  return keys;
}

}  // namespace

const std::vector<section_spec>& schema() {
  static const std::vector<section_spec> sections = {
      {"chief",
       true,
       {{"semi_major_axis_km", value_kind::number},
        {"altitude_km", value_kind::number},
        {"eccentricity", value_kind::number},
        {"inclination_deg", value_kind::number},
        {"raan_deg", value_kind::number},
        {"arg_perigee_deg", value_kind::number},
        {"mean_anomaly_deg", value_kind::number}}},
      {"deputy",
       true,
       {{"mass_kg", value_kind::number},
        {"isp_s", value_kind::number},
        {"thrust_N", value_kind::number},
        {"thrust_accel_mps2", value_kind::number},
        {"power_W", value_kind::number},
        {"efficiency", value_kind::number},
        {"specific_mass_kg_per_W", value_kind::number}}},
      {"maneuver",
       true,
       {{"revolutions", value_kind::number},
        {"duration_s", value_kind::number},
        {"roe_initial_m", value_kind::number_list},
        {"roe_final_m", value_kind::number_list}}},
      {"solver", false, solver_keys()},
      {"output", false, {{"trajectory_samples", value_kind::integer}, {"oem_step_s", value_kind::number}}},
      {"model", false, {}, true},
      // The UTC of t = 0 (ISO 8601): needed by the Sun, the shadow and the exports.
      {"epoch", false, {}, true},
      // The Earth's shadow along the chief's orbit (or, shadow_of deputy, along the planned
      // deputy path): no thrust in the dark (README, "Eclipses").
      {"eclipse", false, {{"model", value_kind::word}, {"shadow_of", value_kind::word}}},
      {"truth",
       false,
       {{"model", value_kind::word},
        {"refine", value_kind::boolean},
        {"tolerance_m", value_kind::number},
        {"max_rounds", value_kind::integer}}},
      {"safety", false, {{"min_rn_distance_m", value_kind::number}}},
      {"operations",
       false,
       {{"min_burn_s", value_kind::number},
        {"min_coast_s", value_kind::number},
        {"max_burn_s", value_kind::number},
        {"duty_cycle", value_kind::map}}},
      {"guess",
       false,
       {{"lambda0", value_kind::number_list},
        {"lambda_m0", value_kind::number},
        {"reach_direction", value_kind::number_list}}},
  };
  return sections;
}

const std::vector<std::pair<std::string, std::string>>& exclusive_pairs() {
  static const std::vector<std::pair<std::string, std::string>> pairs = {
      {"chief.semi_major_axis_km", "chief.altitude_km"},
      {"deputy.thrust_N", "deputy.thrust_accel_mps2"},
      {"deputy.thrust_N", "deputy.power_W"},
      {"deputy.thrust_accel_mps2", "deputy.power_W"},
      {"maneuver.revolutions", "maneuver.duration_s"},
  };
  return pairs;
}

const section_spec* find_section(const std::string& name) {
  for (const auto& section : schema())
    if (name == section.name) return &section;
  return nullptr;
}

const key_spec* find_key(const section_spec& section, const std::string& name) {
  for (const auto& key : section.keys)
    if (name == key.name) return &key;
  return nullptr;
}

std::string section_of_key(const std::string& name) {
  for (const auto& section : schema())
    for (const auto& key : section.keys)
      if (name == key.name) return std::string(section.name) + "." + name;
  return "";
}

std::vector<std::string> section_names() {
  std::vector<std::string> names;
  for (const auto& section : schema()) names.emplace_back(section.name);
  return names;
}

std::vector<std::string> key_names(const section_spec& section) {
  std::vector<std::string> names;
  for (const auto& key : section.keys) names.emplace_back(key.name);
  return names;
}

}  // namespace roeopt
