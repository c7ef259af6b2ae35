#pragma once
// The semi-infinite second-order-cone program
//
//     maximise c^T x  s.t.  |G(s) x| <= 1  for all s in [0, s_end],
//
// with G(s) a smooth family of small matrices (solve/barrier_method.hpp's sizes). Its
// optimum is supported on finitely many tight points s_k with magnitudes a_k >= 0:
// sum_k a_k G(s_k)^T p_k = c with p_k = G(s_k) x, |p_k| = 1, and p_k . p_k' = 0 where
// s_k is a free interior point (a maximum of |G(s) x| in s). kkt_newton solves these
// conditions by Newton from a guess of x and of the points.
#include <vector>

#include "solve/barrier_method.hpp"

namespace roeopt {

// G(s) and its first two derivatives in s, on [0, s_end()].
class cone_family {
 public:
  virtual ~cone_family() = default;
  virtual int cols() const = 0;  // the size of x
  virtual double s_end() const = 0;
  virtual cone_matrix g(double s) const = 0;
  virtual cone_matrix dg(double s) const = 0;   // dG/ds
  virtual cone_matrix ddg(double s) const = 0;  // d2G/ds2

 protected:
  cone_family() = default;
  cone_family(const cone_family&) = default;
  cone_family& operator=(const cone_family&) = default;
};

// One tight point of the KKT system: its parameter, its magnitude a_k, and whether s
// is an unknown (a maximum inside [0, s_end]) or fixed.
struct tight_point {
  double s = 0;
  double a = 0;
  bool s_free = false;
};

// Newton on the KKT conditions above, with unknowns x, a_k and the free s_k; x and
// `points` are updated in place (a free s_k driven onto 0 or s_end becomes fixed there).
// True when the residual's largest entry is below 1e-14 (1e-12 where a step could not
// decrease it further). `iterations` is increased by the Newton steps taken.
bool kkt_newton(const cone_family& family, const cone_vector& c, cone_vector& x, std::vector<tight_point>& points,
                int max_iter, int& iterations);

}  // namespace roeopt
