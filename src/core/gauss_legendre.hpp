#pragma once
// The 8-point Gauss-Legendre rule on [-1, 1]: the rule of the burn arcs' quadratures
// (ocp/burn_quadrature.cpp), of the certificate's (solve/convex_dual.cpp), of the
// exports' burn integrals and of the penumbra's Legendre fit (dynamics/thrust_availability.cpp).
#include <array>

namespace roeopt {

constexpr std::array<double, 8> gauss_nodes = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                               -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                               0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> gauss_weights = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                                 0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                                 0.2223810344533745, 0.1012285362903763};

}  // namespace roeopt
