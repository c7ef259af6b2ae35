#pragma once
// The impulsive transfer's dual (solve/impulsive.hpp) in scaled variables, and the
// search of its primer |M(t)^T nu| for local maxima: shared by the free-time optimum and
// the fixed schemes of solve/impulsive.cpp.
#include <array>
#include <memory>
#include <vector>

#include "core/types.hpp"
#include "dynamics/planner_model.hpp"
#include "ocp/problem.hpp"
#include "solve/semi_infinite_kkt.hpp"

namespace roeopt::impulsive_dual {

// Sizes are at most 3 x 6 (r,t,n x six ROE): the barrier method's, off the heap.
using gmat = cone_matrix;
using nvec = cone_vector;
using pvec = cone_point;

// The dual in scaled variables: time phi = n t [rad], G(phi) = n M(t)^T (3 x 6, the
// drift column reaching 3 n tf on the Keplerian plant), x = nu / n, c = d / |d|. Then
// p = G x = M^T nu, the objective nu^T d = n |d| c^T x, and scaled magnitudes
// a_k = |dv_k| / (n |d|) satisfy sum_k G_k^T p_k a_k = c. Everything is O(1) for the
// Newton solves. M = Phi(tf, t) B(t) and its time derivatives come from the problem's
// planner model (model.md sec. 6), restricted to the problem's rows and columns. As a
// cone_family (solve/semi_infinite_kkt.hpp), its parameter s is phi.
//
// Where the thrust is restricted (the Earth's shadow: problem.availability), an impulse
// can only be given where nu(t) > 0, so the primal's times and the dual's constraint
// |G x| <= 1 both live on the segments of phi where nu > 0 (the closures of the maximal
// intervals, thrust_availability::available_intervals): the dual's value is then a lower
// bound of the masked primal, and so of the low-thrust problem with the same mask (whose
// thrust also acts only there). Without a restriction there is one segment, [0, phi_f].
class scaled_dual final : public cone_family {
 public:
  explicit scaled_dual(const transfer_problem& problem)
      : m_rows(problem.planar() ? 2 : 3),
        m_cols(problem.planar() ? 4 : 6),
        m_n(problem.chief.mean_motion_rad_s),
        m_tf(problem.duration_s),
        m_phi_f(problem.chief.mean_motion_rad_s * problem.duration_s),
        m_model(problem.planner()),
        m_restricted(problem.thrust_restricted()) {
    if (problem.thrust_restricted())
      for (const auto& interval : problem.availability->available_intervals())
        m_segments.push_back({m_n * interval[0], m_n * interval[1]});
    else
      m_segments.push_back({0.0, m_phi_f});
  }

  int rows() const { return m_rows; }
  int cols() const override { return m_cols; }
  double mean_motion() const { return m_n; }
  double phi_final() const { return m_phi_f; }
  double s_end() const override { return m_phi_f; }
  const planner_model& planner() const { return *m_model; }
  // Whether the thrust is restricted (then segments() may be several, or none).
  bool restricted() const { return m_restricted; }
  // The segments of phi where impulses may sit, sorted and disjoint (none when nu = 0
  // throughout: no impulse at all).
  const std::vector<std::array<double, 2>>& segments() const { return m_segments; }
  // The segment that holds phi (the nearest one for a phi in none).
  std::array<double, 2> segment_of(double phi) const override;
  // Whether an impulse may sit at phi: inside a segment.
  bool available(double phi) const;

  // n M(t)^T
  gmat g(double phi) const override { return restricted(m_n * m_model->final_influence(phi / m_n, m_tf).transpose()); }
  // dG/dphi = dM^T/dt
  gmat dg(double phi) const override {
    mat63 m, m_rate, m_accel;
    m_model->final_influence_derivatives(phi / m_n, m_tf, m, m_rate, m_accel);
    return restricted(m_rate.transpose());
  }
  // d2G/dphi2 = (1/n) d2M^T/dt2
  gmat ddg(double phi) const override {
    mat63 m, m_rate, m_accel;
    m_model->final_influence_derivatives(phi / m_n, m_tf, m, m_rate, m_accel);
    return restricted(m_accel.transpose() / m_n);
  }
  double primer_sq(const nvec& x, double phi) const { return (g(phi) * x).squaredNorm(); }
  // (1/2) d|p|^2/dphi = p . p': its roots are the stationary points of |M^T nu|.
  double half_slope(const nvec& x, double phi) const { return (g(phi) * x).dot(dg(phi) * x); }

 private:
  gmat restricted(const mat36& full) const { return full.topLeftCorner(m_rows, m_cols); }

  int m_rows, m_cols;
  double m_n, m_tf, m_phi_f;
  std::shared_ptr<const planner_model> m_model;
  bool m_restricted;
  std::vector<std::array<double, 2>> m_segments;
};

// A stationary point of |G(phi) x| (or an end point) that is a local maximum.
struct primer_maximum {
  double phi = 0;
  double value = 0;        // |G x|
  double bracket_rad = 0;  // width of the bracket that contains phi (0 at an end point)
  bool end_point = false;  // an end of a segment (of [0, phi_f], or a shadow edge): its time is fixed
};

// All local maxima of |G(phi) x| on the model's segments (on [0, phi_f] without a
// restriction): sign changes + to - of p . p' on a fine grid of each, each refined by
// TOMS 748 until its bracket is narrower than tol_phi, and each segment's ends where the
// norm falls into the segment (end_point). A sign change of a continuous function
// guarantees a root inside the final bracket.
std::vector<primer_maximum> local_maxima(const scaled_dual& model, const nvec& x, int points_per_rev, double tol_phi);

// The largest value of the maxima (0 for none).
double largest(const std::vector<primer_maximum>& maxima);

}  // namespace roeopt::impulsive_dual
