// `roeopt impulsive CASE.yaml`: the minimum-delta-v impulsive transfer of the same
// linear model (model.md sec. 6), or the optimal vectors of a given impulse scheme.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "io/case_config.hpp"
#include "io/impulsive_report.hpp"
#include "solve/impulsive.hpp"

namespace roeopt::app {

namespace {

struct impulsive_args {
  std::string config_path;
  bool json = false;
  double isp_s = 300.0;  // chemical Isp of the impulsive comparison (thesis-cases.md)
  std::vector<std::string> overrides;
  std::vector<double> times_s;
  std::vector<double> arg_latitudes_rad;
};

void print_table(std::ostream& out, const impulsive_result& r, const impulsive_args& args, double mass_kg, bool fixed,
                 const impulsive_result* optimum, const impulsive_result* unrestricted) {
  out << (fixed ? "fixed impulse scheme" : "impulsive optimum") << ": " << to_string(r.status) << " (" << r.message
      << ")\n";
  out << std::fixed << std::setprecision(6);
  // The primal figures are an answer's only (converged); the dual bound is certified always.
  const bool answer = r.status == impulsive_status::converged;
  if (answer)
    out << "  delta-v       " << r.delta_v_mps << " m/s\n";
  else
    out << "  delta-v       \u2014 m/s\n";
  out << "  dual bound    " << r.dual_bound_mps << " m/s (relative gap ";
  if (answer)
    out << std::scientific << std::setprecision(2) << r.relative_gap << std::fixed << std::setprecision(6) << ")\n";
  else
    out << "\u2014)\n";
  out << "  propellant    ";
  if (answer)
    out << impulsive_propellant_kg(mass_kg, r.delta_v_mps, args.isp_s);
  else
    out << "\u2014";
  out << " kg at Isp " << std::setprecision(1) << args.isp_s << " s, m0 " << mass_kg << " kg\n" << std::setprecision(6);
  out << "  max |M^T nu|  " << std::setprecision(12) << r.max_primer_norm << std::setprecision(6) << "\n";
  // A scheme is compared with the optimum only where the optimum is one (converged).
  if (optimum && optimum->status == impulsive_status::converged)
    out << "  optimum       " << optimum->delta_v_mps << " m/s (this scheme " << std::setprecision(3)
        << 100.0 * (r.delta_v_mps / optimum->delta_v_mps - 1.0) << "% above)\n"
        << std::setprecision(6);
  else if (optimum)
    out << "  optimum       \u2014 (the free-time optimum " << to_string(optimum->status) << ": " << optimum->message
        << "; no comparison)\n";
  // With an eclipse: the free-time optimum with thrust available throughout.
  if (unrestricted && unrestricted->status == impulsive_status::converged)
    out << "  no eclipse    " << unrestricted->delta_v_mps << " m/s (the free-time optimum without the shadow)\n";
  else if (unrestricted)
    out << "  no eclipse    \u2014 (the free-time optimum without the shadow " << to_string(unrestricted->status)
        << ")\n";
  // The time accuracy is a guarantee of a converged optimum only.
  if (!fixed && r.status == impulsive_status::converged)
    out << "  time tolerance " << std::scientific << std::setprecision(1) << r.time_tolerance_s << " s\n" << std::fixed;
  else if (!fixed)
    out << "  time tolerance \u2014\n";
  out << "     time [s]   u [rad]      dv_r       dv_t       dv_n    |dv| [m/s]  alpha [deg]  beta [deg]\n";
  for (const impulse& imp : r.impulses) {
    out << std::setw(13) << std::setprecision(3) << imp.time_s << std::setw(10) << std::setprecision(4)
        << imp.arg_latitude_rad << std::setprecision(6) << std::setw(11) << imp.dv_rtn_mps(0) << std::setw(11)
        << imp.dv_rtn_mps(1) << std::setw(11) << imp.dv_rtn_mps(2) << std::setw(12) << imp.dv_mps
        << std::setprecision(3) << std::setw(12) << imp.alpha_deg << std::setw(12) << imp.beta_deg << "\n";
  }
}

int run_impulsive(const impulsive_args& args) {
  case_config config;
  try {
    config = load_case_config(args.config_path, args.overrides);
  } catch (const config_error& e) {
    std::cerr << e.what() << "\n";
    return exit_bad_config;
  }
  const transfer_problem& problem = config.problem;
  try {
    const impulsive_run run = run_impulsive(problem, args.times_s, args.arg_latitudes_rad);
    const impulsive_result& result = run.result;
    const impulsive_result* reference = run.fixed() ? &*run.optimum : nullptr;
    if (args.json)
      std::cout << to_json(run, args.isp_s, problem.mass_kg, config.eclipse) << "\n";
    else
      print_table(std::cout, result, args, problem.mass_kg, run.fixed(), reference,
                  run.unrestricted ? &*run.unrestricted : nullptr);
    switch (result.status) {
      case impulsive_status::converged: return exit_converged;
      case impulsive_status::infeasible: return exit_infeasible;
      case impulsive_status::failed: return exit_not_converged;
    }
    return exit_not_converged;
  } catch (const std::invalid_argument& e) {
    // A problem the config accepted but the impulsive solver cannot take (e.g. a time
    // outside [0, duration]): bad usage of this command.
    std::cerr << "roeopt impulsive: " << e.what() << "\n";
    return exit_usage;
  }
}

}  // namespace

command_runner register_impulsive(CLI::App& app) {
  auto args = std::make_shared<impulsive_args>();
  CLI::App* sub =
      app.add_subcommand("impulsive",
                         "Minimum-delta-v impulsive transfer of the same model (dual of model.md sec. 6), or the "
                         "optimal impulse vectors at given times");
  sub->add_option("config", args->config_path, "case config (YAML)")->required();
  sub->add_flag("--json", args->json, "print one JSON object");
  sub->add_option("--isp-s", args->isp_s, "chemical specific impulse for the propellant [s]")
      ->check(CLI::PositiveNumber);
  sub->add_option("--set", args->overrides, "override a config value, key.path=value (repeatable)");
  sub->add_option("--times", args->times_s, "fixed impulse times [s], comma separated")->delimiter(',');
  sub->add_option("--arg-latitudes-rad", args->arg_latitudes_rad,
                  "fixed impulse positions as the chief's argument of latitude [rad], comma separated "
                  "(t = (u - theta0) / n)")
      ->delimiter(',');
  return [args]() { return run_impulsive(*args); };
}

}  // namespace roeopt::app
