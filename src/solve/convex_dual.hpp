#pragma once
// The convex companion of model.md sec. 6 (constant-mass approximation):
//   maximise D(nu) = nu^T d - umax * integral_0^tf max(0, |M(t)^T nu| - 1) dt,
// its softplus-smoothed version solved by Newton with continuation in the width
// (convex_dual.cpp), the exact (non-smoothed) D as a certified lower bound and the flown
// transfer's gap (certificate.cpp), and the minimum thrust (minimum_thrust.cpp).
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "core/types.hpp"
#include "dynamics/planner_model.hpp"
#include "ocp/problem.hpp"
#include "solve/gauss_error_bound.hpp"

namespace roeopt {

struct dual_solution {
  bool ok = false;
  vecx nu;           // dual variable on the problem's dimensions [s^-1]
  double value = 0;  // smoothed dual value at the last width [m/s]
  int newton_iterations = 0;
};

struct min_thrust_solution {
  bool ok = false;
  double thrust_N = 0;                  // exact reach limit with the always-on mass profile
  double constant_mass_thrust_N = NAN;  // m0 umin of model.md sec. 6 (cold starts only)
  vecx nu;                              // minimiser of integral |M^T nu| w(t) dt with nu^T d = 1
  // [lo, hi] with the minimum thrust of the reach quadrature's problem inside: lo from
  // nu (weak duality: every thrust below is infeasible), hi from a control built to
  // reach d with it (every thrust above is feasible). NaN where none was found.
  std::array<double, 2> bracket_N{NAN, NAN};
};

// A bang-bang thrust history at constant thrust: on during [0, first switch) if
// on_at_start, toggled at every switch.
struct flown_thrust {
  bool on_at_start = false;
  std::vector<double> switch_times_s;  // increasing, inside (0, tf)
  double thrust_N = 0;
};

struct flown_certificate {
  double gap_mps = NAN;               // an upper bound on Delta-v - D(nu; d_flown) [m/s], >= 0
  double dual_value_mps = NAN;        // a lower bound on D(nu) against the requested target [m/s]
  double quadrature_error_mps = NAN;  // the bound on dual_value's quadrature error, subtracted [m/s]
};

// A lower bound on the exact D(nu): the quadrature's value less its proven error bound.
struct dual_lower_bound {
  double value_mps = -INFINITY;
  double quadrature_error_mps = NAN;  // subtracted [m/s]
};

class convex_companion {
 public:
  // nodes_per_rev: composite Simpson nodes per chief revolution.
  convex_companion(const transfer_problem& problem, int nodes_per_rev);

  int size() const { return m_nx; }  // 4 planar, 6 3D
  const vecx& required_change() const { return m_d; }

  // Smoothed maximisation with widths width_start -> width_end (factor 10 per level).
  dual_solution maximize(double umax_mps2, double width_start, double width_end, const vecx* start = nullptr) const;
  // A lower bound on the exact D(nu) for a constant acceleration bound umax (the
  // integral split at the roots of |M^T nu| = 1, integrated by Gauss-Legendre, less the
  // proven bound on that quadrature's error), so a lower bound on the minimum delta-v
  // of every problem whose acceleration bound is <= umax.
  dual_lower_bound exact_value(const vecx& nu, double umax_mps2) const;
  // For a bang-bang transfer whose thrust is along the primer of costates proportional
  // to nu (the converged costates: nu = c lambda(tf) / mf), umax >= T/mf: its gap
  // Delta-v - D(nu; d_flown), d_flown the change that transfer makes, as the integral
  // of a pointwise non-negative function (weak duality pointwise): >= 0 by
  // construction, and free of the cancellation of Delta-v - D when both are close;
  // and, from the same pass, exact_value(nu, umax). Both with their quadrature error
  // bounds: the gap is raised by its bound, the dual value lowered by its.
  flown_certificate certify_flown(const vecx& nu, double umax_mps2, const flown_thrust& flown) const;
  // integral over {|M^T nu| > 1} of |M^T nu| dt [s]: with lambda_m' = T|p|/m^2 it
  // gives lambda_m(0) ~ 1 - T/(c m0) * this (model.md sec. 6 scaling).
  double burn_primer_integral(const vecx& nu) const;
  // Fewest consecutive quadrature nodes inside one burn arc ({|M^T nu| > 1}); a burn
  // resolved by only a few nodes makes a poor guess of its switching times.
  int shortest_burn_nodes(const vecx& nu) const;
  // Costates of the indirect problem from nu: lambda(t) = (m0/c) Phi(tf,t)^T nu.
  vec6 initial_costate(const vecx& nu) const;
  // Exact minimum thrust (model.md sec. 6 feasibility, with the mass decreasing as on
  // an always-on arc: a(t) = T / (m0 - T t / c)). start: a previous minimiser.
  min_thrust_solution minimum_thrust(const vecx* start = nullptr) const;

 private:
  // Composite Simpson nodes with M(t_j), zero outside the problem's dimensions so that
  // all the algebra is fixed-size (6 x 3) and allocation-free.
  struct quadrature {
    std::vector<double> t, w;  // nodes [s] and weights [s]
    // integral of nu from 0 to t_j [s] (t_j without a restriction): the always-on mass's
    // propellant is (T/c) times it. With a restricted thrust the nodes are composite
    // Simpson on each piece of nu where nu > 0 (none on the others) and the weights carry
    // nu(t_j): every quadrature of the companion integrates nu times its integrand.
    std::vector<double> used;
    std::vector<mat63> m;  // M(t_j), restricted and zero-padded
    // M(t_j) M(t_j)^T, for the reach quadrature only: the Hessian of |M^T nu| is
    // (M M^T - M x x^T M^T / |x|^2) / |x|, and with M M^T stored a node costs a third.
    std::vector<mat6> gram;
    // 1 / |M(t_j)^T e_i| = 1 / sqrt((M M^T)_ii), 0 where it vanishes (the reach bracket's
    // coordinate controls; stored with the Gramians, since square roots are its cost).
    std::vector<vec6> inverse_row_norms;
  };
  // Built once per thread for a given chief, duration and dimension: a sweep over
  // targets or thrust reuses the same nodes and matrices without allocating.
  std::shared_ptr<const quadrature> make_quadrature(int nodes_per_rev, bool with_gram) const;
  mat63 influence(double t_s) const;  // M(t), restricted and zero-padded
  // The minimum-energy adjoint W^-1 d, W = sum_j w_j M_j M_j^T the controllability
  // Gramian on the nodes of `q`: the cold start of the dual and of the minimum thrust.
  vec6 gramian_adjoint(const quadrature& q) const;
  // The smoothed dual D_width(v) = v^T d - umax integral softplus(|M^T v|, width) on the
  // dual nodes (model.md sec. 6), with its gradient and Hessian where asked for.
  double smoothed_dual(const vec6& v, double umax, double width, vec6* grad, mat6* hess) const;
  // The two integrals over [0, tf] of phi_k(t) max(0, s - 1) where s = |M(t)^T nu| > 1 and
  // phi_k(t) max(0, 1 - s) where s < 1, (phi_0, phi_1) = factors(s > 1 on the piece, the
  // piece's mid time): on pieces split at the roots of s = 1 and at `breaks_s`, with a
  // proven bound on each one's quadrature error (solve/gauss_error_bound.hpp). Pieces
  // whose factors are both zero are skipped. NaN where the primer of nu overflows.
  struct piece_integrals {
    Eigen::Vector2d value = Eigen::Vector2d::Zero();
    Eigen::Vector2d error_bound = Eigen::Vector2d::Zero();
  };
  // nu^T d - umax (the integral of max(0, s - 1)) less the integral's error bound and
  // nu^T d's rounding: a lower bound on D(nu); -infinity where the integral is NaN.
  dual_lower_bound lower_bound_from(const vecx& nu, double umax_mps2, double excess_integral,
                                    double excess_error_bound) const;
  // band: the hysteresis of the pieces' sign changes (see the definition); 0 unless the
  // exact roots prove to be rounding noise (a flat primer), when it retries with 1e-12.
  template <class PieceFactors>
  piece_integrals integrate_pieces(const vecx& nu, const std::vector<double>& breaks_s, const PieceFactors& factors,
                                   double band = 0) const;
  double minimize_weighted_reach(const std::vector<double>& weights, double delta_start, vec6& nu) const;
  // h(nu) = sum_j rho_j weights_j |M_j^T nu| on the reach nodes (rho_j their weights).
  double weighted_reach(const std::vector<double>& weights, const vec6& nu) const;
  // The start of the reach minimisation (nu^T d = 1): the Gramian solution, or the
  // neighbour's minimiser `start` where that is lower on the unweighted reach (`warm`).
  vec6 reach_start(const vecx* start, bool& warm) const;
  // weights_j = 1 / (1 - T t_j / (c m0)) on the reach nodes, 1e300 past the burn-out.
  void set_always_on_weights(double thrust_N, std::vector<double>& weights) const;
  // [lo, hi] (see min_thrust_solution::bracket_N) and, in estimate_N, the fixed point of
  // T = m0 / h_nu(T) on the reach nodes, inside it.
  std::array<double, 2> reach_bracket(const vec6& nu, double thrust_N, double& estimate_N) const;
  // The two ends of reach_bracket for a nu with nu^T d = 1: every thrust below the first
  // is infeasible, the second (NaN where none was found) is feasible.
  double reach_infeasible_below(const vec6& nu, double thrust_N) const;
  // The same end proven on the exact integral: the largest T found with T h+(T) <= m0,
  // h+ = reach_support_upper_bound (NaN where none is).
  double reach_proven_infeasible_below(const vec6& nu, double thrust_N) const;
  // What reach_support_upper_bound computes from nu alone, kept across the thrusts at
  // which one reach_proven_infeasible_below evaluates it: the pieces, the primer's excess
  // |p| - 1 at each piece's Gauss nodes and the primer's part of its error bound
  // (gauss_primer_bounds), and nu's integrals and its penumbra spans' bounds that the mass factor
  // reads. T enters only through the factor phi (the mass m0 - (T/c) integral_0^t nu),
  // which is formed afresh from these at every call: each call returns the same double
  // as without the memo. Valid for the nu it was filled for (checked on every call).
  struct support_memo {
    struct piece {
      int kind = 0;                    // 0: nu = 0 there, 1: in a penumbra span, 2: nu = 1 (or no restriction)
      double span_integral = 0;        // in a span: the upper bound on integral nu |primer_map(t) lambda| over it
      double used_s = 0;               // integral of nu to the piece's middle (full) or to its end (in a span)
      bool has_nodes = false;          // excess and primer formed (on the first Gauss rule over the piece)
      std::array<double, 8> excess{};  // |primer_map(t_j) lambda| - 1 at the 8 Gauss nodes
      gauss_primer_bounds primer;
    };
    struct key_hash {
      std::size_t operator()(const std::pair<double, double>& k) const;
    };
    bool ready = false;
    vec6 nu = vec6::Constant(NAN);
    double peak = 0, lambda_norm = 0, used_tf_s = 0;
    vec6 lambda = vec6::Zero();
    std::vector<double> bounds;                                             // the pieces' ends before halving
    std::vector<double> nu_piece_used_end_s;                                // integral of nu to each nu piece's end
    std::unordered_map<std::pair<double, double>, piece, key_hash> pieces;  // by [a, b]
  };
  // An upper bound on the exact h_nu(T) = integral nu(t) |M(t)^T nu| / (1 - (T/(c m0))
  // integral_0^t nu) dt: the certificate's Gauss pieces with their proven error bounds
  // (solve/certificate.cpp); NaN where the primer of nu overflows. memo: see
  // support_memo (none: formed for this call only).
  double reach_support_upper_bound(const vec6& nu, double thrust_N, support_memo* memo = nullptr) const;
  double reach_feasible_above(const vec6& nu, double lo) const;
  // r of the control reach_feasible_above builds at thrust t_N (its image r d), NaN where
  // it is off the ray of d; `used`: the time-integral of its throttle.
  double reach_ratio(const std::vector<vec3>& primer_direction, double t_N, double& used) const;
  // a_j = 1 / (1 - T t_j / (c m0)) on the reach quadrature's node j: the always-on mass.
  double always_on_weight(double thrust_N, std::size_t j) const;
  // The quadrature of a restricted thrust (see quadrature::used); not cached.
  std::shared_ptr<const quadrature> make_restricted_quadrature(int nodes_per_rev, bool with_gram) const;
  // integral of nu over [0, tf] [s]: tf without a restriction.
  double available_time_s() const;

  transfer_problem m_problem;
  std::shared_ptr<const planner_model> m_model;
  int m_nx, m_nu;
  vecx m_d;
  vec6 m_d6;                                  // d, zero-padded
  std::shared_ptr<const quadrature> m_dual;   // for the smoothed dual (kinks at the switches want fine nodes)
  std::shared_ptr<const quadrature> m_reach;  // for the minimum thrust (a smooth integrand)
};

}  // namespace roeopt
