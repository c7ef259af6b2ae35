#pragma once
// The impulsive companion of the low-thrust problem (model.md sec. 6, last
// paragraph): the globally minimum-delta-v set of impulses for the same linear
// ROE model, end points and duration,
//
//     minimise sum_k |dv_k|  s.t.  sum_k M(t_k) dv_k = d,  t_k free in [0, tf],
//
// with M(t) = Phi(tf, t) B(t) and d = Xf - Phi(tf, 0) X0, solved through its
// dual (Lawden's primer bound)
//
//     maximise nu^T d  s.t.  |M(t)^T nu| <= 1 for all t in [0, tf].
//
// Impulses sit where the bound is tight; dv_k = |dv_k| M(t_k)^T nu. A second
// entry point evaluates a scheme with given impulse times (optimal vectors only).
//
// Where the problem's thrust is restricted (problem.availability: the Earth's shadow),
// the impulse times and the bound are both restricted to where nu(t) > 0 (the closures
// of its maximal intervals): the impulses sit only in sunlight or penumbra, and the dual
// bound nu^T d is a lower bound of that masked problem, below the low-thrust optimum
// with the same shadow (whose thrust also acts only there).
#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "ocp/problem.hpp"

namespace roeopt {

// converged: every check of impulsive_options holds. infeasible: the given impulse
// times cannot produce d (fixed schemes only). failed: a check did not hold.
enum class impulsive_status { converged, infeasible, failed };
const char* to_string(impulsive_status status);
std::optional<impulsive_status> impulsive_status_from_string(const std::string& text);

struct impulsive_options {
  // Constraint grid of the first finite dual (before the exchange steps add the
  // continuous-time maxima of |M^T nu|), points per chief revolution, >= 16.
  int grid_points_per_rev = 720;
  // Samples per revolution of d|M^T nu|^2/dt used to bracket its roots (each bracket
  // is then refined to time_tolerance_s), >= 64. |M^T nu|^2 is a trigonometric
  // polynomial of degree 2 in theta with coefficients at most quadratic in t, so its
  // derivative has a handful of roots per revolution: this grid separates them.
  int search_points_per_rev = 2880;
  // Primer bound: converged needs max_t |M(t)^T nu| <= 1 + primer_tolerance, > 0.
  double primer_tolerance = 1e-10;
  // Width of the bracket of every interior impulse time [s], > 0.
  double time_tolerance_s = 1e-9;
  // converged needs (primal - dual) / primal <= gap_tolerance, > 0.
  double gap_tolerance = 1e-8;
  // converged needs max_i |sum_k M(t_k) dv_k - d|_i <= residual_tolerance |d|, > 0.
  double residual_tolerance = 1e-9;
  int max_exchange_iterations = 30;  // finite-dual solves with added constraint times, >= 1
  int max_newton_iterations = 60;    // Newton iterations of each KKT polish, >= 1
  // When both polishes fail near the free drift, also polish from the subsets of the end
  // impulses (solve_impulsive_attempt). `roeopt impulsive` wants that answer; the solver's
  // impulsive seed does not: there the unpolished basic solution is the better start (on
  // 20 points of the rephasing map next to the free drift the subset polish's answer sent
  // the seed to the smoothing homotopy, 0.13 -> 0.33 s a point, the same delta-v to 4e-6).
  bool end_subset_polish = true;

  // Throws std::invalid_argument naming the bad field (e.g. "impulsive.primer_tolerance").
  void validate() const;
};

struct impulse {
  double time_s = 0;               // t_k in [0, tf] [s]
  double arg_latitude_rad = 0;     // chief's theta0 + n t_k [rad]
  vec3 dv_rtn_mps = vec3::Zero();  // (radial, along-track, normal) [m/s]; normal = 0 when planar
  double dv_mps = 0;               // |dv_k| [m/s]
  double alpha_deg = 0;            // atan2(dv_r, dv_t) [deg] (model.md sec. 1)
  double beta_deg = 0;             // asin(dv_n / |dv|) [deg]
  double primer_norm = 0;          // |M(t_k)^T nu| (1 on an optimal impulse)
};

struct impulsive_result {
  impulsive_status status = impulsive_status::failed;
  std::string message;
  double delta_v_mps = NAN;     // primal: sum_k |dv_k| [m/s]
  double dual_bound_mps = NAN;  // nu^T d with nu scaled to satisfy the bound on the checked set [m/s]
  double relative_gap = NAN;    // (delta_v - dual_bound) / delta_v
  double residual_m = NAN;      // max_i |sum_k M(t_k) dv_k - d|_i [m]
  // max over t in [0, tf] (where nu > 0) of |M(t)^T nu| (for a fixed scheme > 1 shows the
  // scheme is not the free-time optimum); located by the same bracketing as the impulse times.
  double max_primer_norm = NAN;
  // Guaranteed accuracy of the interior impulse times [s]: the width of the final
  // bracket of the root of d|M^T nu|^2/dt, plus the distance between that root and the
  // time the KKT polish converged to. End-point impulses and fixed times are exact (0).
  double time_tolerance_s = NAN;
  vec6 nu = vec6::Constant(NAN);  // dual variable [s/m]; out-of-plane entries 0 when planar
  std::vector<impulse> impulses;  // ordered by time (fixed scheme: in the given order)
  int exchange_iterations = 0;    // finite-dual solves used
  int newton_iterations = 0;      // KKT polish iterations used (all rounds)
};

// Propellant of an impulsive manoeuvre: m0 (1 - exp(-dv / (Isp g0))) [kg].
double impulsive_propellant_kg(double mass_kg, double delta_v_mps, double isp_s);

// |M(t)^T nu| restricted to the problem's dimension (rows r,t and the 4 in-plane
// columns when planar): the primer of the impulsive dual.
double impulsive_primer_norm(const transfer_problem& problem, const vec6& nu, double t_s);

// The free-time optimum. Needs chief, duration, ROE and availability of the problem
// (thrust, mass and exhaust velocity are not used); status infeasible when no impulses
// where nu > 0 can produce d. Throws std::invalid_argument for a bad problem or options.
impulsive_result solve_impulsive(const transfer_problem& problem, const impulsive_options& options = {});

// The optimal impulse vectors for the given times in [0, tf] (thesis Schemas 1-4).
// status infeasible when the times cannot produce d. Throws std::invalid_argument for a
// time outside [0, tf] or where nu = 0, an empty list, or a bad problem or options.
impulsive_result evaluate_fixed_scheme(const transfer_problem& problem, const std::vector<double>& times_s,
                                       const impulsive_options& options = {});

}  // namespace roeopt
