#pragma once
// `roeopt isp-trade`'s --json object and its human table (README "Power and specific
// impulse"): one source for the CLI and any other reader.
#include <string>

#include "io/case_config.hpp"
#include "solve/isp_trade.hpp"

namespace roeopt {

// One JSON object on one line: optimum {isp_s, thrust_N, propellant_kg,
// generator_mass_kg, payload_kg, ...}, feasibility_edge_isp_s, curve [{isp_s, status,
// propellant_kg, payload_kg, ...}], closed_form {c_over_dv, isp_s, payload_kg, ...}.
std::string to_json(const case_config& config, const isp_trade_result& result, double time_s);
std::string to_human_report(const case_config& config, const isp_trade_result& result, double time_s);

// Throws config_error (key deputy.power_W) for a config without a power supply, and (key
// operations) for one with burn constraints: the refusals of `roeopt isp-trade` and
// `roeopt.isp_trade`, one message for both.
void require_power_supply(const case_config& config);

}  // namespace roeopt
