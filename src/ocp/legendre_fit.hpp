#pragma once
// The degree-7 Legendre interpolant of values at the 8 Gauss-Legendre nodes
// (shooting_detail::gauss_nodes) and its integral: how the semi-analytic shooting map
// (ocp/burn_quadrature.cpp) has lambda_m and a inside a burn panel without more primer
// evaluations. Internal to the ocp layer.
#include <array>
#include <cstddef>

#include "ocp/shooting_detail.hpp"

namespace roeopt::shooting_detail {

// T(j, k) = (2j + 1)/2 w_k P_j(x_k): Legendre coefficients from values at the nodes
// (exact up to degree 7 by the rule's exactness up to degree 15).
inline const std::array<std::array<double, 8>, 8>& legendre_from_nodes() {
  static const auto table = [] {
    std::array<std::array<double, 8>, 8> t{};
    for (std::size_t k = 0; k < 8; ++k) {
      const double x = gauss_nodes[k];
      std::array<double, 8> legendre{};
      legendre[0] = 1;
      legendre[1] = x;
      for (std::size_t j = 1; j + 1 < 8; ++j) {
        const double jd = static_cast<double>(j);
        legendre[j + 1] = ((2.0 * jd + 1.0) * x * legendre[j] - jd * legendre[j - 1]) / (jd + 1.0);
      }
      for (std::size_t j = 0; j < 8; ++j)
        t[j][k] = (2.0 * static_cast<double>(j) + 1.0) / 2.0 * gauss_weights[k] * legendre[j];
    }
    return t;
  }();
  return table;
}

// integral from -1 to x of sum_j c_j P_j = sum_j c_j (P_{j+1}(x) - P_{j-1}(x)) / (2j + 1)
// (and x + 1 for j = 0).
template <class Value>
Value legendre_integral(const std::array<Value, 8>& c, double x) {
  double p_prev = 1, p = x;  // P_{j-1}, P_j, starting at j = 1
  Value sum = c[0] * (x + 1);
  for (std::size_t j = 1; j < c.size(); ++j) {
    const double jd = static_cast<double>(j);
    const double next = ((2.0 * jd + 1.0) * x * p - jd * p_prev) / (jd + 1.0);
    sum += c[j] * ((next - p_prev) / (2.0 * jd + 1.0));
    p_prev = p;
    p = next;
  }
  return sum;
}

}  // namespace roeopt::shooting_detail
