#pragma once
// Fixed-size (6 x 6) linear algebra on a problem of fewer dimensions, zero-padded.
#include "core/types.hpp"

namespace roeopt {

// Solve H x = g on the leading `n` coordinates (the problem's dimensions).
inline vec6 solve_leading(const mat6& h, const vec6& g, int n) {
  vec6 x = vec6::Zero();
  x.head(n) = h.topLeftCorner(n, n).ldlt().solve(g.head(n));
  return x;
}

}  // namespace roeopt
