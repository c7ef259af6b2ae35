#pragma once
// Programmatic thesis problems for the numeric tests (the regression tests read
// the shipped configs instead, through the config layer).
#include "core/constants.hpp"
#include "ocp/problem.hpp"

namespace roeopt::test {

// Case B/C chief (thesis 5.2): a = 7121 km, theta0 = 0; m0 = 350 kg, Isp 762.6568 s,
// two revolutions. accel is the thrust acceleration at m0 [m/s^2].
inline transfer_problem thesis_rendezvous(double accel_mps2, bool three_d) {
  transfer_problem p;
  p.chief = chief_orbit::from_semi_major_axis(7121e3, 0.0);
  p.mass_kg = 350;
  p.thrust_N = accel_mps2 * p.mass_kg;
  p.exhaust_velocity_mps = 762.6568 * constants::g0;
  p.duration_s = 2 * constants::two_pi / p.chief.mean_motion_rad_s;
  p.dimension = three_d ? 6 : 4;
  p.roe_initial_m << 50, -10000, 230, -50, 0, 0;
  p.roe_final_m << 0, -5000, 150, 0, 0, 0;
  if (three_d) p.roe_final_m << 0, -5000, 150, 0, 89.986, 1.571;
  return p;
}

// Case A geometry (thesis 5.1): circular chief at 750 km, only dlambda changes.
inline transfer_problem thesis_rephasing(double delta_a_m, double delta_dlambda_m, double accel_mps2 = 1e-4) {
  transfer_problem p = thesis_rendezvous(accel_mps2, false);
  p.chief = chief_orbit::from_semi_major_axis(constants::earth_radius_m + 750e3, 0.0);
  p.duration_s = 2 * constants::two_pi / p.chief.mean_motion_rad_s;
  p.roe_initial_m << delta_a_m, 0, 0, 0, 0, 0;
  p.roe_final_m << delta_a_m, delta_dlambda_m, 0, 0, 0, 0;
  return p;
}

}  // namespace roeopt::test
