#pragma once
// Damped, regularised Newton for a smooth convex objective, and the softplus that smooths
// its max(0, x) terms: the minimiser of the convex companion's smoothed dual
// (convex_dual.cpp, model.md sec. 6) and of the duty cycle's smoothed support
// (duty_bound.cpp). Each caller runs its own continuation in the width and calls
// minimise_smoothed once per width.
#include <algorithm>
#include <cmath>

namespace roeopt {

struct softplus_terms {
  double value, first, second;
};

// width log(1 + exp(x / width)) and its first two derivatives in x, stable at both ends.
inline softplus_terms softplus(double x_in, double width) {
  const double x = x_in / width;
  // exp(-40) ~ 4e-18 is below the resolution of the sums; cutting there also keeps exp
  // away from its slow underflow path.
  if (x < -40) return {0.0, 0.0, 0.0};
  if (x > 40) return {width * x, 1.0, 0.0};
  const double e = std::exp(-std::abs(x));
  const double sp = (x > 0 ? x : 0.0) + std::log1p(e);
  const double sig = x > 0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
  return {width * sp, sig, sig * (1.0 - sig) / width};
}

struct smoothed_newton_settings {
  int max_iterations = 60;
  // Stationary where the Newton decrement -g^T step is at most this times max(|f|,
  // value_floor) (the objective's own rounding); then no step is taken.
  double stationary_decrement = 1e-15;
  double value_floor = 0;
  // After a step, stop where its decrement was at most this times max(|f|, value_floor)
  // (negative: never; the stationary test ends the iteration instead).
  double converged_decrement = -1;
};

struct smoothed_newton_state {
  // The regularisation, relative to the Hessian's scale that `step_of` applies; carried
  // from call to call where a caller keeps it across widths.
  double mu = 1e-10;
  int evaluations = 0;  // objective evaluations with derivatives (one a Newton iteration)
  double value = NAN;   // f at the start of the last iteration
};

// Minimises f from x in place. objective(x, grad, hess) returns f(x) and, where grad and
// hess are not null, fills them; step_of(grad, hess, mu) returns the step -(H + mu s I)^-1
// g for the caller's Hessian scale s (and its own linear solve). Each iteration tries up
// to 12 regularisations (mu x 100 after a non-descent step or a failed line search, x 0.1
// after a full step, at least 1e-14) with an Armijo backtracking line search (sufficient
// decrease 1e-4 of the decrement, up to 40 halvings); it ends where the decrement is
// stationary, no step descends, or after max_iterations.
template <class Vector, class Matrix, class Objective, class StepOf>
void minimise_smoothed(Vector& x, const Objective& objective, const StepOf& step_of,
                       const smoothed_newton_settings& settings, smoothed_newton_state& state) {
  Vector g;
  Matrix h;
  for (int it = 0; it < settings.max_iterations; ++it) {
    const double value = objective(x, &g, &h);
    ++state.evaluations;
    state.value = value;
    const double size = std::max(std::abs(value), settings.value_floor);
    double decrement = 0;
    bool stepped = false, stationary = false;
    for (int attempt = 0; attempt < 12 && !stepped; ++attempt) {
      const Vector step = step_of(g, h, state.mu);
      decrement = -g.dot(step);
      if (!step.allFinite() || !(decrement >= 0)) {
        state.mu *= 100;
        continue;
      }
      if (decrement <= settings.stationary_decrement * size) {
        stationary = true;
        break;
      }
      double t = 1.0;
      for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
        const Vector trial = x + t * step;
        if (objective(trial, nullptr, nullptr) <= value - 1e-4 * t * decrement) {
          x = trial;
          stepped = true;
          break;
        }
      }
      if (!stepped)
        state.mu *= 100;
      else if (t == 1.0)  // a full Newton step: less regularisation
        state.mu = std::max(state.mu * 0.1, 1e-14);
    }
    if (!stepped || stationary) break;
    if (decrement <= settings.converged_decrement * size) break;
  }
}

}  // namespace roeopt
