#pragma once
// The fuel-optimal transfer problem in SI units (model.md sec. 4): maximise m(tf)
// with tf fixed, X(0) = X0, X(tf) = Xf, |T| <= Tmax.
#include <string>

#include "core/constants.hpp"
#include "core/types.hpp"
#include <memory>
#include <optional>

#include "dynamics/planner_model.hpp"
#include "dynamics/thrust_availability.hpp"

namespace roeopt {

// The longest transfer, in chief revolutions. Time and memory grow with it (the
// shooting's panel table, 83 KB a revolution; the companion's quadrature, up to
// 3.3 MB a revolution at its finest refinement), and the linear planner models are
// far outside their domain long before (a domain warning from 50 revolutions).
constexpr double max_revolutions = 200;

// An electric thruster sized by its power (thesis sec. 3.3, eqs. 85-87): the jet power
// eta_e P = T c / 2, so a thruster at constant c runs at T = 2 eta_e P / c, and the
// generator weighs alpha P. The solve uses only the thrust derived from it; the power,
// the efficiency and alpha stay with the problem for the payload bookkeeping and the
// power-limited bound (solve/power_bound.hpp).
struct power_supply {
  double power_W = 0;                 // P, electric power to the thruster [W], > 0
  double efficiency = 1;              // eta_e, in (0, 1]
  double specific_mass_kg_per_W = 0;  // alpha, generator mass per watt [kg/W], >= 0
  double jet_power_W() const { return efficiency * power_W; }
  double generator_mass_kg() const { return specific_mass_kg_per_W * power_W; }
  // T = 2 eta_e P / c [N] (eq. 86)
  double thrust_N(double exhaust_velocity_mps) const { return 2.0 * jet_power_W() / exhaust_velocity_mps; }
};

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
  // Given where the thrust comes from the power (deputy.power_W): thrust_N is then
  // power->thrust_N(exhaust_velocity_mps).
  std::optional<power_supply> power;
  // nu(t): the fraction of thrust_N available at t over [0, tf] (the Earth's shadow,
  // dynamics/eclipse.hpp); null means always full, and every result is as without it.
  std::shared_ptr<const thrust_availability> availability;

  bool planar() const { return dimension == 4; }
  // True when some of [0, tf] has less than the full thrust.
  bool thrust_restricted() const { return availability && !availability->always_full(); }
  // The planner model of this problem (model, chief, duration, planar, and for the
  // eccentric model its reference orbit).
  std::shared_ptr<const planner_model> planner() const;
  // The ROE at t = 0 of the orbit the eccentric model linearises about (model.md sec. 12,
  // "Reference orbit"): the Keplerian coast through (X0 + Xf) / 2 at tf / 2. Zero for
  // the other models. Part of every cache key of the planner's tables.
  vec6 planner_reference_roe_m() const;
  // Tmax / m0 [m/s^2]
  double initial_accel_mps2() const { return thrust_N / mass_kg; }
  // The transfer's length in chief revolutions (of the mean motion).
  double revolutions() const { return duration_s * chief.mean_motion_rad_s / constants::two_pi; }
  // d = Xf - Phi(tf, 0) X0 [m]: what the thrust must produce (model.md sec. 6).
  vec6 required_change() const;
  // Throws std::invalid_argument naming the offending field: validate_geometry() (the
  // chief, the duration, the dimension and the ROE: all the impulsive solver needs),
  // then the deputy (mass, thrust, exhaust velocity, and the power supply if given).
  void validate() const;
  void validate_geometry() const;
};

}  // namespace roeopt
