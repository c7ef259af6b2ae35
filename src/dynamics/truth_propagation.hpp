#pragma once
// Truth flights (model.md sec. 9): chief and deputy propagated together in nonlinear
// Cartesian dynamics (two-body, or two-body plus J2), the deputy thrusting in its own
// osculating RTN frame on the burn arcs of a bang-bang schedule; the ROE read back at tf.
//
// Outcomes of the flight (impact, integrator failure, step budget) are a status in
// truth_result; bad inputs (an unsorted schedule, a non-unit direction, a negative mass)
// throw std::invalid_argument, and impossible orbits (deputy_from_roe, the mean/osculating
// map) std::domain_error.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "dynamics/orbital_elements.hpp"

namespace roeopt {

enum class truth_model {
  two_body,  // mu only; mean = osculating elements
  j2,        // mu plus the J2 zonal term (j2_gravity.hpp); elements and ROE are mean (model.md sec. 11)
};
const char* to_string(truth_model model);
std::optional<truth_model> truth_model_from_string(const std::string& name);

struct thrust_schedule {
  bool on_at_start = false;            // thrust on over [0, first switch)
  std::vector<double> switch_times_s;  // [s], strictly increasing, inside (0, tf); thrust toggles at each
  // Unit thrust direction (r, t, n) at t [s], applied in the deputy's OWN osculating RTN frame
  // (rtn_basis of its current state). Needed when thrust_N > 0 and some arc is on; its norm
  // must be 1 to 1e-9 (checked on every call).
  std::function<vec3(double t_s)> direction_rtn;
  double thrust_N = 0;              // T [N], >= 0, on every burn arc
  double exhaust_velocity_mps = 0;  // c = Isp g0 [m/s], > 0 when thrust_N > 0; dm/dt = -T/c
  // The fraction nu in [0, 1] of T available on a burn at t [s] with the deputy at its ECI
  // position [m] (its own shadow: dynamics/eclipse.hpp's lit fraction); empty: always 1.
  std::function<double(double t_s, const vec3& deputy_position_m)> availability;
  // Times [s] inside (0, tf) where nu changes abruptly (the planned shadow's edges): arcs
  // are integrated between them too, so the steps restart near each edge.
  std::vector<double> availability_edges_s;
};

struct truth_sample {
  double t_s = 0;                      // [s]
  cartesian_state chief, deputy;       // ECI states [m, m/s]
  vec3 relative_rtn_m = vec3::Zero();  // deputy - chief position in the chief's RTN frame [m]
  vec6 mean_roe_m = vec6::Zero();      // X of the deputy relative to the chief [m] (mean for j2)
  double mass_kg = 0;                  // deputy mass [kg]
};

struct truth_settings {
  truth_model model = truth_model::two_body;
  // Odeint error control on the scaled state (positions / a, velocities / (a n), mass / m0):
  // per component |err| < abs_tol + rel_tol |x|; both > 0.
  double rel_tol = 1e-12, abs_tol = 1e-12;
  std::vector<double> sample_times_s;  // [s], non-decreasing, within [0, tf]
  // Step budget (bounded time), for accepted and, separately, rejected steps: a
  // 15-revolution flight takes ~850 accepted steps at 1e-12.
  int max_steps = 200000;
};

struct truth_result {
  bool ok = false;
  std::string message;  // why !ok: impact on the Earth, integrator failure, step budget
  // X at tf [m]: osculating = mean for two_body; osculating_to_mean of both spacecraft for j2.
  vec6 final_roe_m = vec6::Constant(NAN);
  double final_mass_kg = NAN;  // [kg]
  // The delta-v the flight applied, the integral of nu T / m over its burns with the
  // deputy's own mass and its own shadow's nu (integrated with the state) [m/s]; 0
  // without thrust. It is c ln(m0 / mf) to integration accuracy.
  double delta_v_mps = NAN;
  std::vector<truth_sample> samples;  // at settings.sample_times_s, in order (those reached when !ok)
  int steps = 0;                      // accepted integrator steps
};

// The map from the chief's mean elements and X to the deputy's ECI state that a flight
// starts from (model.md sec. 9, 11): deputy_from_roe, then for j2 mean_to_osculating,
// then to_cartesian. The flight and the exports of a plan (solve/plan_export.hpp) share it.
cartesian_state deputy_cartesian_state(const keplerian_elements& chief_mean, const vec6& roe_m, truth_model model);

// Flies [0, duration_s] from the chief's elements and the initial ROE, both MEAN elements for
// j2 (each spacecraft mapped with mean_to_osculating), osculating = mean for two_body; the
// deputy's elements come from deputy_from_roe. One ODE system of 14 states (both Cartesian
// states, the deputy mass and its delta-v), scaled by a_c and 1/n_c, integrated by Runge-Kutta-Fehlberg
// 7(8) with adaptive steps, exactly to every switching and sample time (never across a
// switch). Stops with ok = false if either spacecraft falls below R_E, the mass reaches 0,
// the state stops being finite, the step size underflows, or max_steps is exhausted.
truth_result fly_truth(const keplerian_elements& chief_mean, const vec6& roe_initial_m, double mass_kg,
                       double duration_s, const thrust_schedule& thrust, const truth_settings& settings);

}  // namespace roeopt
