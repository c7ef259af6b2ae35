#include "ocp/problem.hpp"

#include <cmath>
#include <stdexcept>

#include "core/constants.hpp"

namespace roeopt {

std::shared_ptr<const planner_model> transfer_problem::planner() const {
  return make_planner_model(model, chief, duration_s, planar(), planner_reference_roe_m());
}

vec6 transfer_problem::planner_reference_roe_m() const {
  if (model != planner_model_kind::eccentric) return vec6::Zero();
  // X_mid = (X0 + Xf) / 2 at tf / 2, coasted back: X_l(0) = X_l(tf/2) + 1.5 n (tf/2) X_a.
  vec6 x = 0.5 * (roe_initial_m + roe_final_m);
  x(roe_l) += 1.5 * chief.mean_motion_rad_s * 0.5 * duration_s * x(roe_a);
  return x;
}

vec6 transfer_problem::required_change() const {
  return roe_final_m - planner()->transition(duration_s, 0.0) * roe_initial_m;
}

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

void transfer_problem::validate() const {
  validate_geometry();
  require(std::isfinite(mass_kg) && mass_kg > 0, "deputy mass must be positive");
  require(std::isfinite(thrust_N) && thrust_N > 0, "thrust must be positive");
  require(std::isfinite(exhaust_velocity_mps) && exhaust_velocity_mps > 0, "exhaust velocity must be positive");
  if (power) {
    require(std::isfinite(power->power_W) && power->power_W > 0, "power must be positive and finite");
    require(std::isfinite(power->efficiency) && power->efficiency > 0 && power->efficiency <= 1,
            "efficiency must be in (0, 1]");
    require(std::isfinite(power->specific_mass_kg_per_W) && power->specific_mass_kg_per_W >= 0,
            "specific mass must be non-negative and finite");
  }
}

void transfer_problem::validate_geometry() const {
  require(std::isfinite(chief.semi_major_axis_m) && chief.semi_major_axis_m > constants::earth_radius_m,
          "chief semi-major axis must exceed the Earth's radius");
  require(std::isfinite(chief.mean_motion_rad_s) && chief.mean_motion_rad_s > 0, "chief mean motion must be positive");
  require(std::isfinite(chief.theta0_rad), "chief theta0 must be finite");
  require(std::isfinite(duration_s) && duration_s > 0, "duration must be positive");
  require(revolutions() <= max_revolutions, "duration must be at most 200 chief revolutions (max_revolutions)");
  require(dimension == 4 || dimension == 6, "dimension must be 4 or 6");
  require(roe_initial_m.allFinite() && roe_final_m.allFinite(), "ROE must be finite");
  if (planar())
    require(roe_initial_m.tail<2>().isZero(0) && roe_final_m.tail<2>().isZero(0),
            "a planar problem has no out-of-plane ROE");
  if (availability)
    require(availability->duration_s() == duration_s,
            "the thrust availability must cover the transfer's duration (rebuild it after changing the duration)");
}

}  // namespace roeopt
