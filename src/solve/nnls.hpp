#pragma once
// Non-negative least squares: min |A a - b| subject to a >= 0 (Lawson and Hanson's
// active-set method), for a few columns.
#include "core/types.hpp"

namespace roeopt {

// The minimiser a (size A.cols()); entries outside the final passive set are exactly 0.
vecx nnls(const matx& a_mat, const vecx& b);

}  // namespace roeopt
