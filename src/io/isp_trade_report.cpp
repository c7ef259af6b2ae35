#include "io/isp_trade_report.hpp"

#include <iomanip>
#include <sstream>

#include "io/json_writer.hpp"

namespace roeopt {

void require_power_supply(const case_config& config) {
  if (!config.problem.power)
    throw config_error(config.source_name, 0, "deputy.power_W",
                       "isp-trade needs a power supply: give deputy.power_W and deputy.efficiency (or --power W "
                       "with deputy.efficiency)");
  // The Isp search solves the unconstrained transfer: under burn constraints its optimum
  // would be silently wrong.
  if (config.operations.enabled)
    throw config_error(config.source_name, 0, "operations",
                       "isp-trade solves the unconstrained transfer and does not take burn constraints; remove the "
                       "operations: block");
}

std::string to_json(const case_config& config, const isp_trade_result& r, double time_s) {
  const transfer_problem& p = config.problem;
  const power_supply& power = *p.power;
  constexpr json_style spaced = json_style::spaced;
  const isp_trade_point& o = r.optimum;
  json_object optimum(spaced);
  optimum.number("isp_s", o.isp_s)
      .number("thrust_N", o.thrust_N)
      .number("propellant_kg", o.propellant_kg)
      .number("generator_mass_kg", r.generator_mass_kg)
      .number("payload_kg", o.payload_kg)
      .number("delta_v_mps", o.delta_v_mps)
      .number("burn_time_s", o.burn_time_s);
  std::vector<std::string> curve;
  for (const isp_trade_point& point : r.curve) {
    json_object entry(spaced);
    entry.number("isp_s", point.isp_s)
        .string("status", to_string(point.status))
        .number("propellant_kg", point.propellant_kg)
        .number("payload_kg", point.payload_kg)
        .number("thrust_N", point.thrust_N)
        .number("delta_v_mps", point.delta_v_mps)
        .number("burn_time_s", point.burn_time_s)
        .boolean("from_search", point.from_search);
    curve.push_back(entry.str());
  }
  const isp_trade_closed_form& cf = r.closed_form;
  json_object closed(spaced);
  closed.number("c_over_dv", cf.c_over_dv)
      .number("isp_s", cf.isp_s)
      .number("payload_kg", cf.payload_kg)
      .number("k", cf.k)
      .number("delta_v_mps", cf.delta_v_mps)
      .number("burn_time_s", cf.burn_time_s)
      .number("min_duration_s", cf.min_duration_s)
      .number("isp_difference_s", cf.isp_s - o.isp_s)
      .number("payload_difference_kg", cf.payload_kg - o.payload_kg);
  json_object out(spaced);
  out.string("status", r.ok ? "converged" : "failed")
      .string("message", r.message)
      .string("config_file", config.source_name)
      .number("mass_kg", p.mass_kg)
      .number("power_W", power.power_W)
      .number("efficiency", power.efficiency)
      .number("specific_mass_kg_per_W", power.specific_mass_kg_per_W)
      .raw("optimum", optimum.str())
      .number("feasibility_edge_isp_s", r.feasibility_edge_isp_s)
      .raw("feasibility_edge_bracket_isp_s", json_array(r.feasibility_edge_bracket_isp_s.data(), 2, spaced))
      .number("min_thrust_N", r.min_thrust_N)
      .raw("curve", json_list(curve, spaced))
      .raw("closed_form", closed.str())
      .integer("solves", r.solves)
      .number("time_s", time_s);
  return out.str();
}

std::string to_human_report(const case_config& config, const isp_trade_result& r, double time_s) {
  const transfer_problem& p = config.problem;
  const power_supply& power = *p.power;
  std::ostringstream out;
  out << std::setprecision(6);
  out << config.source_name << ": isp trade at " << power.power_W << " W, efficiency " << power.efficiency << ", "
      << power.specific_mass_kg_per_W << " kg/W (generator " << r.generator_mass_kg << " kg), m0 " << p.mass_kg
      << " kg\n";
  if (!r.message.empty()) out << "  note             " << r.message << "\n";
  out << "  feasibility edge Isp " << r.feasibility_edge_isp_s << " s (in [" << r.feasibility_edge_bracket_isp_s[0]
      << ", " << r.feasibility_edge_bracket_isp_s[1] << "]): T = 2 eta P / c meets T_min " << r.min_thrust_N << " N\n";
  if (r.ok) {
    const isp_trade_point& o = r.optimum;
    out << "  optimum          Isp " << o.isp_s << " s, thrust " << o.thrust_N << " N, propellant " << o.propellant_kg
        << " kg, payload " << std::setprecision(9) << o.payload_kg << std::setprecision(6) << " kg\n";
    out << "                   delta-v " << o.delta_v_mps << " m/s, burn time " << o.burn_time_s << " s\n";
    const isp_trade_closed_form& cf = r.closed_form;
    out << "  eq. 91           K " << cf.k << ": c/dV " << cf.c_over_dv << ", Isp " << cf.isp_s << " s, payload "
        << std::setprecision(9) << cf.payload_kg << std::setprecision(6) << " kg (Isp " << cf.isp_s - o.isp_s
        << " s from the exact optimum); dt_min " << cf.min_duration_s << " s\n";
  }
  out << "      Isp [s]   status       propellant [kg]   payload [kg]\n";
  for (const isp_trade_point& point : r.curve)
    out << std::setw(13) << std::setprecision(7) << point.isp_s << "   " << std::left << std::setw(11)
        << to_string(point.status) << std::right << std::setw(17) << std::setprecision(9) << point.propellant_kg
        << std::setw(15) << point.payload_kg << (point.from_search ? "  (search)" : "") << "\n";
  out << "  " << r.solves << " solves in " << std::setprecision(3) << time_s << " s\n";
  return out.str();
}

}  // namespace roeopt
