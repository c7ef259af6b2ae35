#pragma once
// Phi(t, s) by numerical integration of dPhi/dt = A Phi, Phi(s, s) = I (Dormand-Prince
// at 1e-13): the independent check of every planner model's closed-form transition.
#include <array>
#include <boost/numeric/odeint.hpp>

#include "core/types.hpp"

namespace roeopt::test {

// The same for a plant whose A varies in time: a(t) returns A(t).
template <class StateMatrix>
mat6 integrated_varying_transition(const StateMatrix& a, double s, double t) {
  using state = std::array<double, 36>;
  state y{};
  for (int i = 0; i < 6; ++i) y[i * 6 + i] = 1.0;
  auto rhs = [&](const state& x, state& dx, double time) {
    Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> phi(x.data());
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> dphi(dx.data());
    dphi = a(time) * phi;
  };
  boost::numeric::odeint::integrate_adaptive(
      boost::numeric::odeint::make_controlled(1e-13, 1e-13, boost::numeric::odeint::runge_kutta_dopri5<state>()), rhs,
      y, s, t, 10.0);
  return Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(y.data());
}

inline mat6 integrated_transition(const mat6& a, double s, double t) {
  using state = std::array<double, 36>;
  state y{};
  for (int i = 0; i < 6; ++i) y[i * 6 + i] = 1.0;
  auto rhs = [&](const state& x, state& dx, double) {
    Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> phi(x.data());
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> dphi(dx.data());
    dphi = a * phi;
  };
  boost::numeric::odeint::integrate_adaptive(
      boost::numeric::odeint::make_controlled(1e-13, 1e-13, boost::numeric::odeint::runge_kutta_dopri5<state>()), rhs,
      y, s, t, 10.0);
  return Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(y.data());
}

}  // namespace roeopt::test
