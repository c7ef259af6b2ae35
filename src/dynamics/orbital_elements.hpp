#pragma once
// Classical (Keplerian) elements, Cartesian ECI states, and the ROE of model.md sec. 2 and 9.
// Elliptic orbits about the Earth (mu = constants::mu_earth) only.
//
// Conventions (Schaub and Junkins, Analytical Mechanics of Space Systems, ch. 9):
// - angles in radians; to_elements returns raan, arg_perigee and mean_anomaly in [0, 2 pi),
//   inclination in [0, pi];
// - circular orbit (e = 0): the argument of perigee is 0, so the mean anomaly is the
//   argument of latitude measured from the node;
// - equatorial orbit (i = 0 or pi): the raan is 0, the node is the ECI x axis.
// Errors (e >= 1, a non-elliptic state, an impossible deputy) are std::domain_error with a
// message saying which quantity is out of range; no function here returns NaN.
#include <Eigen/Dense>

#include "core/types.hpp"

namespace roeopt {

struct keplerian_elements {
  double semi_major_axis_m = 0;  // a [m], > 0
  double eccentricity = 0;       // e [-], 0 <= e < 1
  double inclination_rad = 0;    // i [rad], 0 <= i <= pi
  double raan_rad = 0;           // Omega, right ascension of the ascending node [rad]
  double arg_perigee_rad = 0;    // omega [rad]
  double mean_anomaly_rad = 0;   // M [rad]
};

struct cartesian_state {
  vec3 position_m = vec3::Zero();    // ECI position [m]
  vec3 velocity_mps = vec3::Zero();  // ECI velocity [m/s]
};

// Solves Kepler's equation E - e sin E = M by Newton to rounding; returns E in the same
// 2 pi branch as M (E - M is bounded by e). Throws std::domain_error unless 0 <= e < 1.
double eccentric_anomaly(double mean_anomaly_rad, double eccentricity);
// True anomaly f from the mean anomaly M, in the same 2 pi branch as M.
double true_anomaly_from_mean(double mean_anomaly_rad, double eccentricity);
// Mean anomaly M from the true anomaly f, in the same 2 pi branch as f.
double mean_anomaly_from_true(double true_anomaly_rad, double eccentricity);

// x wrapped to (-pi, pi].
double wrap_pi(double x_rad);
// x wrapped to [0, 2 pi).
double wrap_two_pi(double x_rad);

// Elements -> ECI state (two-body, mu_earth). Throws std::domain_error for a <= 0, e < 0 or
// e >= 1, or a non-finite element.
cartesian_state to_cartesian(const keplerian_elements& elements);
// ECI state -> elements with the conventions above. Throws std::domain_error for a state
// that is not an elliptic orbit (zero position, zero angular momentum, energy >= 0).
keplerian_elements to_elements(const cartesian_state& state);

// X = a_c [da, dlambda, dex, dey, dix, diy] [m] of the deputy relative to the chief
// (model.md sec. 2, thesis eq. 102), with theta = omega + M; the differences of theta and
// Omega are wrapped to (-pi, pi] before use.
vec6 roe_from_elements(const keplerian_elements& chief, const keplerian_elements& deputy);

// The deputy's elements from the chief's and X (model.md sec. 9): the inverse of
// roe_from_elements whenever |Omega_d - Omega_c| and |theta_d - theta_c| stay below pi
// (so that the wrapping in roe_from_elements is the identity). Returned angles are not
// wrapped (raan_d = raan_c + diy / sin i_c, etc.), so that the inverse holds to rounding.
// At e_d = 0 the deputy's argument of perigee is 0. Throws std::domain_error for an
// equatorial chief (sin i_c < 1e-9) with diy != 0, or a deputy with a_d <= 0, e_d >= 1,
// i_d < 0 or i_d > pi, or a non-finite input.
keplerian_elements deputy_from_roe(const keplerian_elements& chief, const vec6& roe_m);

// The RTN -> ECI rotation of a state: columns r-hat (radial, away from the Earth), t-hat =
// n-hat x r-hat (along-track), n-hat = (r x v)/|r x v| (orbit normal). model.md sec. 1.
Eigen::Matrix3d rtn_basis(const cartesian_state& state);

}  // namespace roeopt
