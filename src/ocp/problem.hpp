#pragma once
// The fuel-optimal transfer problem in SI units (model.md sec. 4): maximise m(tf)
// with tf fixed, X(0) = X0, X(tf) = Xf, |T| <= Tmax.
#include <string>

#include "core/constants.hpp"
#include "core/types.hpp"
#include <memory>

#include "dynamics/planner_model.hpp"
#include "dynamics/thrust_availability.hpp"

namespace roeopt {

// The longest transfer, in chief revolutions. Time and memory grow with it (the
// shooting's panel table, 83 KB a revolution; the companion's quadrature, up to
// 3.3 MB a revolution at its finest refinement), and the linear planner models are
// far outside their domain long before (a domain warning from 50 revolutions).
constexpr double max_revolutions = 200;

struct transfer_problem {
  chief_orbit chief;                                         // near-circular chief, mean elements (model.md sec. 3, 10)
  planner_model_kind model = planner_model_kind::keplerian;  // the planner's plant (config key `model`)
  double mass_kg = 0;                                        // m0, deputy initial mass [kg], > 0
  double thrust_N = 0;                                       // Tmax [N], > 0
  double exhaust_velocity_mps = 0;                           // c = Isp g0 [m/s], > 0
  double duration_s = 0;                                     // tf [s], > 0
  int dimension = 6;                                         // 4: planar (da, dl, dex, dey), 6: 3D
  vec6 roe_initial_m = vec6::Zero();                         // X0 [m]; planar cases have zero out-of-plane entries
  vec6 roe_final_m = vec6::Zero();                           // Xf [m]
  // nu(t): the fraction of thrust_N available at t over [0, tf] (the Earth's shadow,
  // dynamics/eclipse.hpp); null means always full, and every result is as without it.
  std::shared_ptr<const thrust_availability> availability;

  bool planar() const { return dimension == 4; }
  // True when some of [0, tf] has less than the full thrust.
  bool thrust_restricted() const { return availability && !availability->always_full(); }
  // The planner model of this problem (model, chief, duration, planar).
  std::shared_ptr<const planner_model> planner() const;
  // Tmax / m0 [m/s^2]
  double initial_accel_mps2() const { return thrust_N / mass_kg; }
  // The transfer's length in chief revolutions (of the mean motion).
  double revolutions() const { return duration_s * chief.mean_motion_rad_s / constants::two_pi; }
  // d = Xf - Phi(tf, 0) X0 [m]: what the thrust must produce (model.md sec. 6).
  vec6 required_change() const;
  // Throws std::invalid_argument naming the offending field: validate_geometry() (the
  // chief, the duration, the dimension and the ROE: all the impulsive solver needs),
  // then the deputy (mass, thrust, exhaust velocity).
  void validate() const;
  void validate_geometry() const;
};

}  // namespace roeopt
