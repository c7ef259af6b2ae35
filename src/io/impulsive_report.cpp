#include "io/impulsive_report.hpp"

#include "io/json_report.hpp"
#include "io/json_writer.hpp"

#include <cmath>

namespace roeopt {

impulsive_run run_impulsive(const transfer_problem& problem, const std::vector<double>& times_s,
                            const std::vector<double>& arg_latitudes_rad, const impulsive_options& options) {
  std::vector<double> times = times_s;
  // The thesis quotes impulse positions as the chief's argument of latitude u:
  // t = (u - theta0) / n (thesis Table 4, theta0 = 0).
  for (double arg_latitude_rad : arg_latitudes_rad)
    times.push_back((arg_latitude_rad - problem.chief.theta0_rad) / problem.planner()->arg_latitude_rate());
  impulsive_run run;
  if (times.empty()) {
    run.result = solve_impulsive(problem, options);
  } else {
    run.result = evaluate_fixed_scheme(problem, times, options);
    run.optimum = solve_impulsive(problem, options);
  }
  if (problem.thrust_restricted()) {
    transfer_problem full = problem;
    full.availability.reset();
    run.unrestricted = solve_impulsive(full, options);
  }
  return run;
}

namespace {

// A figure of the primal answer: its value when converged, NaN (null) otherwise, as for a
// solve (result_fields.hpp, answer_figure). The dual bound stays: it is a certified lower
// bound whatever the status.
double answer(const impulsive_result& r, double value) { return r.status == impulsive_status::converged ? value : NAN; }

}  // namespace

std::string to_json(const impulsive_run& run, double isp_s, double mass_kg, const eclipse_timeline& eclipse) {
  const impulsive_result& r = run.result;
  constexpr json_style spaced = json_style::spaced;
  json_object out(spaced);
  out.string("status", to_string(r.status))
      .string("message", r.message)
      .string("mode", run.fixed() ? "fixed_scheme" : "optimum")
      .number("delta_v_mps", answer(r, r.delta_v_mps))
      .number("propellant_kg", answer(r, impulsive_propellant_kg(mass_kg, r.delta_v_mps, isp_s)))
      .number("dual_bound_mps", r.dual_bound_mps)
      .number("relative_gap", answer(r, r.relative_gap))
      .number("isp_s", isp_s)
      .number("mass_kg", mass_kg)
      .number("residual_m", r.residual_m)
      .number("max_primer_norm", r.max_primer_norm)
      // A guarantee of a converged result only (null otherwise).
      .number("time_tolerance_s", r.status == impulsive_status::converged ? r.time_tolerance_s : NAN);
  if (run.optimum) {
    const impulsive_result& optimum = *run.optimum;
    // The excess is over an optimum: null when the free-time solve did not converge.
    const bool comparable = optimum.status == impulsive_status::converged && optimum.delta_v_mps > 0;
    out.number("optimum_delta_v_mps", answer(optimum, optimum.delta_v_mps))
        .string("optimum_status", to_string(optimum.status))
        .number("excess_over_optimum", comparable ? r.delta_v_mps / optimum.delta_v_mps - 1.0 : NAN);
  }
  // The shadow, and the free-time optimum without it (null when the eclipse is off or
  // that optimum did not converge), as `roeopt solve --json` reports them.
  out.raw("eclipse", eclipse_json(eclipse))
      .number("delta_v_without_eclipse_mps",
              run.unrestricted ? answer(*run.unrestricted, run.unrestricted->delta_v_mps) : NAN);
  out.raw("nu_s_per_m", json_array(r.nu.data(), 6, spaced));
  std::vector<std::string> impulses;
  for (const impulse& imp : r.impulses)
    impulses.push_back(json_object(spaced)
                           .number("time_s", imp.time_s)
                           .number("arg_latitude_rad", imp.arg_latitude_rad)
                           .raw("dv_rtn_mps", json_array(imp.dv_rtn_mps.data(), 3, spaced))
                           .number("dv_mps", imp.dv_mps)
                           .number("alpha_deg", imp.alpha_deg)
                           .number("beta_deg", imp.beta_deg)
                           .number("primer_norm", imp.primer_norm)
                           .str());
  out.raw("impulses", json_list(impulses, spaced));
  return out.str();
}

}  // namespace roeopt
