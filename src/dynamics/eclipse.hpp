#pragma once
// The Earth's shadow along the chief's orbit (config key `eclipse`), as the thrust
// available to a solar-electric deputy (dynamics/thrust_availability.hpp).
//
// Shadow models (Montenbruck & Gill, Satellite Orbits, sec. 3.4.2), of an inertial
// position r [m] with the Sun at r_sun [m], both geocentric EME2000:
// - cylindrical: in shadow iff r . s^ < 0 and |r - (r . s^) s^| < R_E; on/off;
// - conical: with a = asin(R_S / |r_sun - r|) (the Sun's apparent radius), b = asin(R_E / |r|)
//   (the Earth's) and c the angle between the Earth's centre and the Sun seen from r, lit
//   where c >= a + b, umbra where c < b - a, and in between the lit fraction of the solar
//   disc, 1 - A / (pi a^2), A the area of the discs' overlap.
//
// By default the shadow is taken along the chief's orbit: nu is then a known function of
// time, not of the deputy's state (no costate jumps at the edges). An edge crosses the
// two spacecraft about separation / speed apart (1 km at 7.5 km/s is 0.13 s; case B's 5-10
// km, ~1.3 s). With shadow_of deputy, nu stays a known function of time but is taken
// along the planned deputy path (solve/deputy_shadow.hpp), re-planned until its edges
// settle. The truth flight uses the deputy's own shadow (solve/truth_check.cpp) and
// reports the difference.
//
// The chief's inertial orbit: the config's mean elements (a, e, i, RAAN, omega, M at the
// epoch), with RAAN, omega and M advancing at the J2 secular rates for the J2 planner
// (model.md sec. 10: RAAN at -2 kappa cos i, omega at kappa Q, M at n + kappa P), at n
// alone for the Keplerian one.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "dynamics/planner_model.hpp"
#include "dynamics/thrust_availability.hpp"

namespace roeopt {

enum class eclipse_model { none, cylindrical, conical };
const char* to_string(eclipse_model model);
std::optional<eclipse_model> eclipse_model_from_string(const std::string& text);

// Whose path a plan's shadow is taken along (config key eclipse.shadow_of): the chief's
// orbit (nu a function of time known before the solve), or the planned path of the
// deputy itself (solve/deputy_shadow.hpp: nu re-taken along each plan until its edges
// settle).
enum class shadow_body { chief, deputy };
const char* to_string(shadow_body body);
std::optional<shadow_body> shadow_body_from_string(const std::string& text);

// The Sun's radius [m] (IAU 2015 nominal, 695 700 km).
inline constexpr double sun_radius_m = 695.7e6;

// The lit fraction nu in [0, 1] at r under `model` (1 for none).
double lit_fraction(eclipse_model model, const vec3& r_m, const vec3& r_sun_m);

// Continuous shadow functions whose roots are the shadow's edges, positive on the lit side:
// cylindrical: |r_perp| - R_E behind the Earth (r . s^ < 0), else |r| - R_E [m];
// conical: the penumbra function c - (a + b) and the umbra function c - (b - a) [rad].
double cylindrical_shadow_function(const vec3& r_m, const vec3& r_sun_m);
double penumbra_function(const vec3& r_m, const vec3& r_sun_m);
double umbra_function(const vec3& r_m, const vec3& r_sun_m);

// The chief's inertial orbit over a transfer, and the Sun along it.
class chief_ephemeris {
 public:
  // chief: mean elements at t = 0; epoch_julian_date: the UTC of t = 0 as a Julian date.
  chief_ephemeris(const chief_orbit& chief, planner_model_kind model, double epoch_julian_date);
  vec3 position_m(double t_s) const;
  vec3 sun_position_m(double t_s) const;
  double epoch_julian_date() const { return m_epoch_jd; }
  // Proven bounds over the whole orbit: |dr/dt| [m/s] and the rate of r^ [rad/s], with
  // the secular rates of the orbit's plane and perigee included.
  double speed_bound_mps() const { return m_speed_bound; }
  double min_radius_m() const { return m_min_radius; }
  double max_radius_m() const { return m_max_radius; }
  double direction_rate_bound() const { return m_direction_rate_bound; }
  // |d|r|/dt| [m/s]: the radial speed alone, a e |M'| / sqrt(1 - e^2) (the frame's
  // rotation leaves |r| unchanged); 0 on a circular orbit.
  double radial_speed_bound_mps() const { return m_radial_speed_bound; }

 private:
  // The perifocal -> ECI rotation R3(-Omega) R1(-i) R3(-omega) at the given angles (the
  // expression of to_cartesian, so that positions agree with it to the bit).
  static Eigen::Matrix3d perifocal_to_eci(double raan_rad, double inclination_rad, double arg_perigee_rad);

  chief_orbit m_chief;
  double m_epoch_jd;
  double m_raan_rate = 0, m_perigee_rate = 0, m_anomaly_rate = 0;  // [rad/s]
  double m_eta = 1;                                                // sqrt(1 - e^2)
  Eigen::Matrix3d m_fixed_rotation;  // perifocal_to_eci at t = 0: all t when the plane and perigee stay
  double m_speed_bound = 0, m_min_radius = 0, m_max_radius = 0, m_direction_rate_bound = 0;
  double m_radial_speed_bound = 0;
};

// Bounds over a transfer on a path r(t) that the root search of its shadow functions
// needs: |dr/dt| [m/s], the range of |r| [m], the rate of r^ [rad/s] and |d|r|/dt| [m/s]
// (the Earth's apparent radius moves with |r| alone; a negative value stands for
// speed_mps, the bound that holds on any path).
struct path_bounds {
  double speed_mps = 0, min_radius_m = 0, max_radius_m = 0, direction_rate = 0;
  double radial_speed_mps = -1;
};

// The shadow of a transfer along the chief's orbit (or, with shadow_of deputy, along the
// plan's deputy path).
struct eclipse_timeline {
  eclipse_model model = eclipse_model::none;
  shadow_body shadow_of = shadow_body::chief;
  // The plans solved along the deputy's path before its edges settled (0 for the chief's).
  int shadow_rounds = 0;
  // Each passage through the shadow (nu < 1: penumbra entry to exit, or the cylinder's
  // entry to exit), clipped to [0, tf] [s].
  std::vector<std::array<double, 2>> intervals_s;
  // The umbra's part of each (nu = 0); for the cylindrical model, the same intervals.
  std::vector<std::array<double, 2>> umbra_s;
  // 1 - (1/tf) integral of nu: the fraction of the thrust the dark takes.
  double shadow_fraction = 0;
  thrust_availability availability{0.0};
};

// The edges are the roots of the shadow functions along the orbit, to 1e-4 s: [0, tf] is
// bisected until each interval is either proven free of roots (|g(a)| + |g(b)| > L (b - a)
// with L a proven bound on |dg/dt|, so g keeps its sign there) or 1 ms long; a sign
// change across a 1-ms interval is then refined by TOMS 748. Every shadow (and every
// lit gap) longer than 1 ms is found: it contains an interval end. The penumbra's lit
// fraction becomes a partial piece of the availability (thrust_availability::fit_partial).
eclipse_timeline chief_eclipses(eclipse_model model, const chief_ephemeris& ephemeris, double duration_s);

// The same along any path: position_m(t) [m, EME2000] with `bounds`, the Sun from the
// ephemeris at epoch_julian_date + t.
eclipse_timeline eclipses_along(eclipse_model model, const std::function<vec3(double)>& position_m,
                                const path_bounds& bounds, double epoch_julian_date, double duration_s);

// The same for a problem: its chief, planner model and duration. The last few timelines
// are kept per thread, by these arguments: the points of a sweep that share a chief, an
// epoch and a duration (a map over the targets or the thrust) compute it once.
eclipse_timeline chief_eclipses(eclipse_model model, const chief_orbit& chief, planner_model_kind planner,
                                double epoch_julian_date, double duration_s);

// The roots of g on [t0, t1] as above, sorted, given |dg/dt| <= rate_bound: exposed for
// the tests (edges against a plain bisection).
std::vector<double> shadow_roots(const std::function<double(double)>& g, double rate_bound, double t0_s, double t1_s);

// The roots of g's two components, each as shadow_roots finds it alone (the same spans
// bisected, the same leaves refined, so the same roots), from one bisection that
// evaluates both at each time and keeps a span while either is unproven on it.
std::array<std::vector<double>, 2> shadow_roots_pair(const std::function<std::array<double, 2>(double)>& g,
                                                     double rate_bound, double t0_s, double t1_s);

}  // namespace roeopt
