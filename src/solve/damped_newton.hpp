#pragma once
// Damped Newton for square root-finding problems, thesis eqs. 143-145:
//   p <- p + K1 dp;  accept if E_max(new) < K2 E_max(old);  otherwise halve the
//   step, at most `max_bisections` times, then stop with non-convergence.
// E_max is the largest residual component divided by its tolerance, so
// convergence is E_max <= 1.
#include <functional>
#include <optional>
#include <string>

#include "core/types.hpp"

namespace roeopt {

struct newton_evaluation {
  bool ok = false;
  vecx residual;
  matx jacobian;  // only when requested
  std::string error;
};

enum class newton_status { converged, max_iterations, bisections_exhausted, singular_jacobian, evaluation_failed };
const char* to_string(newton_status status);
std::optional<newton_status> newton_status_from_string(const std::string& text);

struct newton_settings {
  double step_fraction_k1 = 1.0;
  double error_growth_k2 = 2.5;
  int max_bisections = 5;
  int max_iterations = 40;
  // After convergence, chord steps continue while E_max > polish_error (see damped_newton).
  double polish_error = 1e-2;
  // Form every trial's Jacobian with its residual, so that an accepted trial that
  // needs another step is not evaluated twice. It pays where the Jacobian is cheap
  // against the residual: the semi-analytic shooting map's costs ~10 % more with it
  // (measured, case C "50.9": 43 against 40 us), the Odeint map's twice as much.
  bool eager_jacobian = false;
  // Where the Jacobian is rank-deficient at the QR threshold, take the minimum-norm
  // least-squares step instead of stopping (the multiple-arc system, whose rows for
  // a and ex nearly coincide when every burn sits near one argument of latitude).
  bool least_squares_if_singular = false;
  // Stop (status max_iterations) once two accepted steps in a row each changed E_max by
  // less than this fraction of it, while E_max > 1: Newton then converges linearly to a
  // least-squares minimum with a nonzero residual (a root is approached quadratically),
  // and at that rate E_max would take over 0.69 / fraction steps to halve. A measured
  // rule, not a proof (its caller says where it was measured). 0: never.
  double stall_relative_change = 0;
  // Iterations past max_iterations allowed to a solve in Newton's quadratic phase (its
  // last step taken whole and E_max cut at least 100-fold by it), so that a solve about to
  // converge is not cut at the cap by chance. 0: none.
  int quadratic_grace_iterations = 0;
};

struct newton_outcome {
  newton_status status = newton_status::evaluation_failed;
  vecx unknowns;
  newton_evaluation last;  // at `unknowns`
  int iterations = 0;
  double error_max = 0;  // E_max at the end
  std::string message;
};

using newton_function = std::function<newton_evaluation(const vecx& unknowns, bool with_jacobian)>;

// Levenberg-Marquardt on the same scaled residual: steps -(J^T J + mu diag(J^T J))^-1 J^T r,
// mu lowered after a success and raised after a failure. Slower than Newton but with
// a far larger basin where the Jacobian is nearly singular (arcs about to vanish).
newton_outcome levenberg_marquardt(const newton_function& function, vecx unknowns, const vecx& tolerances,
                                   int max_iterations);

// tolerances: one per residual component (> 0).
newton_outcome damped_newton(const newton_function& function, vecx unknowns, const vecx& tolerances,
                             const newton_settings& settings);

}  // namespace roeopt
