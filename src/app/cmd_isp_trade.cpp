// `roeopt isp-trade CASE.yaml`: the payload-maximising specific impulse at the case's
// power (thesis sec. 3.3.1), with the thesis's closed form (eq. 91) beside it.
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "io/case_config.hpp"
#include "io/isp_trade_report.hpp"
#include "io/text_util.hpp"
#include "solve/isp_trade.hpp"

namespace roeopt::app {

namespace {

struct isp_trade_args {
  std::string config_path;
  bool json = false;
  double power_W = NAN;
  std::string isp_range;
  std::vector<std::string> overrides;
};

// "LO:HI" -> {LO, HI}; false for anything else.
bool parse_range(const std::string& text, double& low, double& high) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) return false;
  try {
    std::size_t used_low = 0, used_high = 0;
    low = std::stod(text.substr(0, colon), &used_low);
    high = std::stod(text.substr(colon + 1), &used_high);
    return used_low == colon && used_high == text.size() - colon - 1 && std::isfinite(low) && std::isfinite(high);
  } catch (const std::exception&) {
    return false;
  }
}

int run_isp_trade(const isp_trade_args& args) {
  isp_trade_options trade;
  if (!args.isp_range.empty()) {
    if (!parse_range(args.isp_range, trade.isp_low_s, trade.isp_high_s) || !(trade.isp_low_s > 0) ||
        !(trade.isp_high_s > trade.isp_low_s)) {
      std::cerr << "roeopt isp-trade: --isp must be LO:HI with 0 < LO < HI [s] (got '" << args.isp_range << "')\n";
      return exit_usage;
    }
  }
  std::vector<std::string> overrides = args.overrides;
  if (!std::isnan(args.power_W)) overrides.push_back("deputy.power_W=" + format_round_trip(args.power_W));
  case_config config;
  try {
    config = load_case_config(args.config_path, overrides);
    require_power_supply(config);
  } catch (const config_error& e) {
    std::cerr << e.what() << "\n";
    return exit_bad_config;
  }
  const auto started = std::chrono::steady_clock::now();
  const isp_trade_result result = isp_trade(config.problem, config.solver, trade);
  const double time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (args.json)
    std::cout << to_json(config, result, time_s) << "\n";
  else
    std::cout << to_human_report(config, result, time_s);
  return result.ok ? exit_converged : exit_not_converged;
}

}  // namespace

command_runner register_isp_trade(CLI::App& app) {
  auto args = std::make_shared<isp_trade_args>();
  CLI::App* sub = app.add_subcommand(
      "isp-trade",
      "Payload-maximising specific impulse at the case's power (T = 2 eta P / c), with the thesis's eq. 91 beside it");
  sub->add_option("config", args->config_path, "case config (YAML) with deputy.power_W and deputy.efficiency")
      ->required();
  sub->add_flag("--json", args->json, "print one JSON object");
  sub->add_option("--power", args->power_W, "electric power [W] (replaces deputy.power_W or the thrust)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--isp", args->isp_range,
                  "Isp range of the grid LO:HI [s] (default: a tenth of the "
                  "feasibility edge to 1.05 times it)");
  sub->add_option("--set", args->overrides, "override a config value, key.path=value (repeatable)");
  return [args]() { return run_isp_trade(*args); };
}

}  // namespace roeopt::app
