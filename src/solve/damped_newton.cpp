#include "solve/damped_newton.hpp"

#include <cmath>
#include <optional>
#include <sstream>

#include "core/enum_names.hpp"

namespace roeopt {

namespace {

constexpr auto newton_status_names = make_enum_names(
    std::pair{newton_status::evaluation_failed, "evaluation_failed"}, std::pair{newton_status::converged, "converged"},
    std::pair{newton_status::max_iterations, "max_iterations"},
    std::pair{newton_status::bisections_exhausted, "bisections_exhausted"},
    std::pair{newton_status::singular_jacobian, "singular_jacobian"});

}  // namespace

const char* to_string(newton_status status) { return newton_status_names.name(status); }
std::optional<newton_status> newton_status_from_string(const std::string& text) {
  return newton_status_names.parse(text);
}

namespace {

// The polish of a converged Newton solve (chord steps, below), on its last factorised Jacobian
// (`last`, or the current one's where none was factorised yet).
template <class ErrorOf>
void polish(const newton_function& function, const vecx& row_scale, const ErrorOf& error_of,
            const newton_settings& settings, std::optional<Eigen::ColPivHouseholderQR<matx>>& last_factorization,
            vecx& unknowns, newton_evaluation& current, double& error) {
  // A start already inside the tolerance (a warm start converged at iteration 0) has
  // no factorisation yet: factorise its Jacobian, so that it is polished as well.
  if (!last_factorization && current.jacobian.rows() == current.residual.size() && current.jacobian.allFinite()) {
    Eigen::ColPivHouseholderQR<matx> qr(row_scale.asDiagonal() * current.jacobian);
    qr.setThreshold(1e-13);
    if (qr.rank() == current.jacobian.cols()) last_factorization = std::move(qr);
  }
  // Polish: chord steps on the last factorised Jacobian (one residual evaluation
  // each, no new Jacobian) while each at least halves E_max, down to
  // settings.polish_error. Newton stops anywhere below the tolerance; without this,
  // solves of one problem from different starts (a sweep's warm start, a cold
  // single solve) differed by up to 3e-8 in delta-v on sweeps/rephasing-map.yaml.
  for (int chord = 0; last_factorization && chord < 3 && error > settings.polish_error; ++chord) {
    const vecx trial = unknowns - last_factorization->solve(current.residual.cwiseProduct(row_scale));
    newton_evaluation next = function(trial, false);
    if (!next.ok || !(error_of(next.residual) <= 0.5 * error)) break;
    unknowns = trial;
    error = error_of(next.residual);
    current = std::move(next);
  }
}

}  // namespace

newton_outcome damped_newton(const newton_function& function, vecx unknowns, const vecx& tolerances,
                             const newton_settings& settings) {
  newton_outcome out;
  auto error_of = [&](const vecx& r) { return r.cwiseQuotient(tolerances).lpNorm<Eigen::Infinity>(); };
  newton_evaluation current = function(unknowns, true);
  if (!current.ok) {
    out.status = newton_status::evaluation_failed;
    out.message = "initial guess: " + current.error;
    out.unknowns = unknowns;
    out.last = current;
    return out;
  }
  double error = error_of(current.residual);
  const vecx row_scale = tolerances.cwiseInverse();
  std::optional<Eigen::ColPivHouseholderQR<matx>> last_factorization;
  int stalled_steps = 0;        // accepted steps in a row within settings.stall_relative_change
  bool last_full_step = false;  // the last accepted step taken whole (no bisection)
  double error_before_step = INFINITY;
  while (true) {
    if (error <= 1.0) {
      out.status = newton_status::converged;
      polish(function, row_scale, error_of, settings, last_factorization, unknowns, current, error);
      break;
    }
    if (stalled_steps >= 2) {
      out.status = newton_status::max_iterations;
      std::ostringstream msg;
      msg << "no convergence: E_max stalled at " << error << " after " << out.iterations << " Newton iterations";
      out.message = msg.str();
      break;
    }
    // Past the cap, a solve in Newton's quadratic phase (its last step whole, E_max cut
    // at least 100-fold) is let finish (settings.quadratic_grace_iterations).
    const bool quadratic = last_full_step && error < 1e-2 * error_before_step;
    if (out.iterations >= settings.max_iterations &&
        !(quadratic && out.iterations < settings.max_iterations + settings.quadratic_grace_iterations)) {
      out.status = newton_status::max_iterations;
      std::ostringstream msg;
      msg << "no convergence in " << settings.max_iterations << " Newton iterations (E_max " << error << ")";
      out.message = msg.str();
      break;
    }
    ++out.iterations;
    // Rows scaled by 1/tolerance so that pivoting sees comparable equations (eq. 137).
    const matx scaled_jacobian = row_scale.asDiagonal() * current.jacobian;
    const vecx scaled_residual = current.residual.cwiseProduct(row_scale);
    Eigen::ColPivHouseholderQR<matx> qr(scaled_jacobian);
    qr.setThreshold(1e-13);
    const bool rank_deficient = qr.rank() < scaled_jacobian.cols();
    if (!scaled_jacobian.allFinite() || (rank_deficient && !settings.least_squares_if_singular)) {
      out.status = newton_status::singular_jacobian;
      out.message = "singular shooting Jacobian";
      break;
    }
    const vecx step = rank_deficient ? vecx(-scaled_jacobian.completeOrthogonalDecomposition().solve(scaled_residual))
                                     : vecx(-qr.solve(scaled_residual));  // eq. 137
    last_factorization = std::move(qr);
    bool accepted = false, jacobian_failed = false;
    double fraction = settings.step_fraction_k1;  // eq. 143
    for (int bisection = 0; bisection <= settings.max_bisections; ++bisection, fraction *= 0.5) {
      const vecx trial = unknowns + fraction * step;
      // The residual decides acceptance; the Jacobian is formed only for an accepted
      // point that still needs another step, unless settings.eager_jacobian: then with
      // the residual, saving the accepted trial's second evaluation.
      const bool jacobian_now = settings.eager_jacobian;
      newton_evaluation next = function(trial, jacobian_now);
      if (next.ok) {
        const double next_error = error_of(next.residual);
        if (next_error < settings.error_growth_k2 * error) {  // eq. 144
          if (next_error > 1.0 && !jacobian_now) next = function(trial, true);
          if (!next.ok) {
            jacobian_failed = true;
            out.message = "Jacobian evaluation failed at an accepted step: " + next.error;
            break;
          }
          const bool stalled = std::abs(next_error - error) < settings.stall_relative_change * error;
          stalled_steps = stalled ? stalled_steps + 1 : 0;
          unknowns = trial;
          current = std::move(next);
          error_before_step = error;
          last_full_step = bisection == 0;
          error = next_error;
          accepted = true;
          break;
        }
      }
    }
    if (jacobian_failed) {
      out.status = newton_status::evaluation_failed;
      break;
    }
    if (!accepted) {  // eq. 145
      out.status = newton_status::bisections_exhausted;
      std::ostringstream msg;
      msg << "no acceptable step after " << settings.max_bisections << " bisections (E_max " << error << ")";
      out.message = msg.str();
      break;
    }
  }
  out.unknowns = unknowns;
  out.last = std::move(current);
  out.error_max = error;
  return out;
}

newton_outcome levenberg_marquardt(const newton_function& function, vecx unknowns, const vecx& tolerances,
                                   int max_iterations) {
  newton_outcome out;
  const vecx row_scale = tolerances.cwiseInverse();
  newton_evaluation current = function(unknowns, true);
  out.unknowns = unknowns;
  if (!current.ok) {
    out.status = newton_status::evaluation_failed;
    out.message = "initial guess: " + current.error;
    out.last = current;
    return out;
  }
  auto error_of = [&](const vecx& r) { return r.cwiseProduct(row_scale).lpNorm<Eigen::Infinity>(); };
  double error = error_of(current.residual);
  double cost = current.residual.cwiseProduct(row_scale).squaredNorm();
  double mu = 1e-3;
  int failures = 0;
  while (error > 1.0 && out.iterations < max_iterations && failures < 40) {
    ++out.iterations;
    const matx j = row_scale.asDiagonal() * current.jacobian;
    const vecx r = current.residual.cwiseProduct(row_scale);
    const matx jtj = j.transpose() * j;
    const vecx diag = jtj.diagonal().cwiseMax(1e-30);
    const vecx step = -(jtj + mu * matx(diag.asDiagonal())).ldlt().solve(j.transpose() * r);
    newton_evaluation next = step.allFinite() ? function(unknowns + step, true) : newton_evaluation{};
    const double next_cost = next.ok ? next.residual.cwiseProduct(row_scale).squaredNorm() : INFINITY;
    if (next.ok && next_cost < cost) {
      unknowns += step;
      current = std::move(next);
      cost = next_cost;
      error = error_of(current.residual);
      mu = std::max(mu / 3.0, 1e-12);
      failures = 0;
    } else {
      mu *= 4.0;
      ++failures;
    }
  }
  out.status = error <= 1.0 ? newton_status::converged : newton_status::max_iterations;
  if (error > 1.0) {
    std::ostringstream msg;
    msg << "Levenberg-Marquardt stopped after " << out.iterations << " iterations (E_max " << error << ")";
    out.message = msg.str();
  }
  out.unknowns = unknowns;
  out.last = std::move(current);
  out.error_max = error;
  return out;
}

}  // namespace roeopt
