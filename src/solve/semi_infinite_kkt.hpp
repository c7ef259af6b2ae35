#pragma once
// The semi-infinite second-order-cone program
//
//     maximise c^T x  s.t.  |G(s) x| <= 1  for all s in [0, s_end],
//
// with G(s) a smooth family of small matrices (solve/barrier_method.hpp's sizes). Its
// optimum is supported on finitely many tight points s_k with magnitudes a_k >= 0:
// sum_k a_k G(s_k)^T p_k = c with p_k = G(s_k) x, |p_k| = 1, and p_k . p_k' = 0 where
// s_k is a free interior point (a maximum of |G(s) x| in s). kkt_newton solves these
// conditions by Newton from a guess of x and of the points; exchange_active_set corrects
// the set of points around it until the bound holds where the caller looks.
#include <array>
#include <vector>

#include "solve/barrier_method.hpp"

namespace roeopt {

// G(s) and its first two derivatives in s, on [0, s_end()]. The bound may hold on
// segments of it only (solve/impulsive_dual.hpp: where thrust is available): a free
// point then moves inside its segment, and becomes fixed at the segment's end.
class cone_family {
 public:
  virtual ~cone_family() = default;
  virtual int cols() const = 0;  // the size of x
  virtual double s_end() const = 0;
  // The segment [lo, hi] of the constraint's domain that holds s (default: [0, s_end]).
  virtual std::array<double, 2> segment_of(double /*s*/) const { return {0.0, s_end()}; }
  virtual cone_matrix g(double s) const = 0;
  virtual cone_matrix dg(double s) const = 0;   // dG/ds
  virtual cone_matrix ddg(double s) const = 0;  // d2G/ds2

 protected:
  cone_family() = default;
  cone_family(const cone_family&) = default;
  cone_family& operator=(const cone_family&) = default;
};

// One tight point of the KKT system: its parameter, its magnitude a_k, and whether s
// is an unknown (a maximum inside [0, s_end]) or fixed; `label` is the caller's name for
// it, carried unchanged (solve/impulsive.cpp: a fixed scheme's index of its time).
struct tight_point {
  double s = 0;
  double a = 0;
  bool s_free = false;
  int label = -1;
};

// Newton on the KKT conditions above, with unknowns x, a_k and the free s_k; x and
// `points` are updated in place (a free s_k driven onto an end of its segment,
// cone_family::segment_of, becomes fixed there).
// True when the residual's largest entry is below 1e-14 (1e-12 where a step could not
// decrease it further). `iterations` is increased by the Newton steps taken.
bool kkt_newton(const cone_family& family, const cone_vector& c, cone_vector& x, std::vector<tight_point>& points,
                int max_iter, int& iterations);

// The two corrections of the active set between Newton solves, on `points`:
// merge_coincident (free points only): in order of s, a point within 1e-9 of the one
// before adds its magnitude to it (two points Newton drove onto one maximum); true if
// any did. drop_most_negative: a negative a_k is the multiplier of a bound that should
// not be tight (a_k >= 0), so the most negative one, below -1e-12 of sum |a|, leaves
// (the first of equals); true if one did.
bool merge_coincident(std::vector<tight_point>& points);
bool drop_most_negative(std::vector<tight_point>& points);

// The active-set exchange around kkt_newton: Newton on the active points, then each
// round one of these: coincident points merged (if merge_free), the most negative
// magnitude out, or the bound's violators in: admit_violators(x, points) adds them and
// returns whether the bound was violated (false: done, true returned). False when a
// Newton fails or max_rounds run out; x and points as the last round left them.
template <class AdmitViolators>
bool exchange_active_set(const cone_family& family, const cone_vector& c, int max_newton_iterations, int max_rounds,
                         bool merge_free, std::vector<tight_point>& points, cone_vector& x, int& iterations,
                         const AdmitViolators& admit_violators) {
  for (int round = 0; round < max_rounds; ++round) {
    if (!kkt_newton(family, c, x, points, max_newton_iterations, iterations)) return false;
    if (merge_free && merge_coincident(points)) continue;
    if (drop_most_negative(points)) continue;
    if (!admit_violators(x, points)) return true;
  }
  return false;
}

}  // namespace roeopt
