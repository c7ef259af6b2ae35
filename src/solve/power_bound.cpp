#include "solve/power_bound.hpp"

#include <Eigen/Cholesky>
#include <iomanip>
#include <sstream>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/constants.hpp"
#include "ocp/shooting_detail.hpp"

namespace roeopt {

namespace {

using shooting_detail::gauss_nodes;
using shooting_detail::gauss_weights;
constexpr int gauss_points = static_cast<int>(gauss_nodes.size());

// Trefethen's bound for one panel of half-width r: g(z) = p(z)^T p(z) is entire, and on the
// Bernstein ellipse E_rho (inside the disc |z - t_mid| <= R = r (rho + 1/rho) / 2)
//   |g(z) - g(t_mid)| = |(p(z) - p_mid)^T (p(z) + p_mid)| <= delta (2 |p_mid| + delta),
//   delta = R |p'_mid| + remainder(R) >= |p(z) - p_mid|;
// Gauss is exact on the constant g(t_mid), so the error is that of g - g(t_mid):
//   <= r 64 M / (15 (1 - rho^-2) rho^(2n)). The best of a few rho.
double panel_error_bound(const planner_model& model, const planner_model::primer_expansion& mid, double r) {
  const double p_mid = mid.value.norm(), rate = mid.rate.norm();
  double best = std::numeric_limits<double>::infinity();
  for (double rho : {1.5, 2.0, 3.0, 5.0, 8.0, 13.0, 21.0}) {
    const double big_r = 0.5 * r * (rho + 1 / rho);
    const double delta = big_r * rate + model.primer_remainder_bound(mid, big_r);
    const double m = delta * (2 * p_mid + delta);
    best = std::min(best, r * 64.0 / 15.0 * m / ((1 - 1 / (rho * rho)) * std::pow(rho, 2 * gauss_points)));
  }
  return best;
}

minimum_energy on_panels(const planner_model& model, double tf_s, int dimension, const vec6& d, int panels) {
  minimum_energy out;
  out.panels = panels;
  const double half = 0.5 * tf_s / panels;
  std::vector<mat63> influence(static_cast<std::size_t>(panels * gauss_points));
  mat6 g = mat6::Zero();
  for (int k = 0; k < panels; ++k) {
    const double mid = (2 * k + 1) * half;
    for (int j = 0; j < gauss_points; ++j) {
      const mat63& m = influence[static_cast<std::size_t>(k * gauss_points + j)] =
          model.final_influence(mid + half * gauss_nodes[static_cast<std::size_t>(j)], tf_s);
      g.noalias() += (half * gauss_weights[static_cast<std::size_t>(j)]) * m * m.transpose();
    }
  }
  out.gramian = g;
  const Eigen::Index dim = dimension;
  const Eigen::MatrixXd block = g.topLeftCorner(dim, dim);
  const Eigen::VectorXd target = d.head(dim);
  // A scale-free solve: G's entries span (n a)^-2 tf (in plane) to tf^3 (along track).
  const Eigen::VectorXd scale = block.diagonal().cwiseSqrt();
  if (!target.allFinite()) return out;
  if (target.isZero(0)) {  // no change to make: J* = 0, exactly
    out.ok = true;
    out.energy_m2_s3 = 0;
    out.error_bound_m2_s3 = 0;
    return out;
  }
  if (!(scale.minCoeff() > 0)) return out;
  const Eigen::MatrixXd scaled = scale.cwiseInverse().asDiagonal() * block * scale.cwiseInverse().asDiagonal();
  const Eigen::LLT<Eigen::MatrixXd> llt(scaled);
  if (llt.info() != Eigen::Success) return out;
  const Eigen::VectorXd nu = scale.cwiseInverse().asDiagonal() * llt.solve(scale.cwiseInverse().asDiagonal() * target);
  if (!nu.allFinite()) return out;
  out.multiplier.head(dim) = nu;
  // v^T G v at v = nu, node by node (the quadrature's own), and its error bound per panel
  // on p(t) = M(t)^T nu = primer_map(t) Phi(tf, 0)^T nu.
  const vec6 lambda0 = model.transition(tf_s, 0.0).transpose() * out.multiplier;
  double quadratic = 0, error = 0;
  for (int k = 0; k < panels; ++k) {
    const double mid = (2 * k + 1) * half;
    for (int j = 0; j < gauss_points; ++j) {
      const vec3 p = influence[static_cast<std::size_t>(k * gauss_points + j)].transpose() * out.multiplier;
      quadratic += half * gauss_weights[static_cast<std::size_t>(j)] * p.squaredNorm();
    }
    error += panel_error_bound(model, model.expand_primer(lambda0, mid), half);
  }
  // Rounding: each node's |p|^2 and the sums, a few ulps each; 64 ulps of the total.
  error += 64 * std::numeric_limits<double>::epsilon() * quadratic;
  const double linear = 2 * out.multiplier.dot(d);
  out.error_bound_m2_s3 = error;
  out.energy_m2_s3 = linear - quadratic - error;
  out.ok = std::isfinite(out.energy_m2_s3);
  return out;
}

}  // namespace

minimum_energy minimum_energy_transfer(const planner_model& model, double tf_s, int dimension, const vec6& d) {
  const double revolutions = tf_s * model.mean_motion() / constants::two_pi;
  int panels = std::max(8, static_cast<int>(std::ceil(8 * revolutions)));
  minimum_energy out = on_panels(model, tf_s, dimension, d, panels);
  for (int refinement = 0; refinement < 4 && out.ok && !(out.error_bound_m2_s3 <= 1e-10 * out.energy_m2_s3);
       ++refinement) {
    panels *= 2;
    out = on_panels(model, tf_s, dimension, d, panels);
  }
  return out;
}

minimum_energy minimum_energy_transfer(const transfer_problem& problem) {
  return minimum_energy_transfer(*problem.planner(), problem.duration_s, problem.dimension, problem.required_change());
}

double power_limited_propellant_kg(double mass_kg, double energy_m2_s3, double jet_power_W) {
  // m0 - 1/(1/m0 + x) = m0^2 x / (1 + m0 x), without the cancellation of the first form.
  const double x = std::max(energy_m2_s3, 0.0) / (2 * jet_power_W);
  return mass_kg * mass_kg * x / (1 + mass_kg * x);
}

void apply_power_supply(const transfer_problem& problem, solve_result& r) {
  if (!problem.power) return;
  const power_supply& power = *problem.power;
  r.generator_mass_kg = power.generator_mass_kg();
  if (std::isfinite(r.propellant_kg)) r.payload_kg = problem.mass_kg - r.propellant_kg - r.generator_mass_kg;
  const minimum_energy energy = minimum_energy_transfer(problem);
  if (!energy.ok) {
    r.warnings.push_back(
        "the power-limited bound could not be computed (the planner's Gramian is singular over "
        "this duration)");
    return;
  }
  r.min_energy_m2_s3 = energy.energy_m2_s3;
  r.power_limited_bound_kg = power_limited_propellant_kg(problem.mass_kg, energy.energy_m2_s3, power.jet_power_W());
  if (r.status != solve_status::converged) return;
  // The answer reaches Xf + e, not Xf: J*(d + e) >= J_lo + 2 nu^T e (the bound's own
  // variational form), so the check allows 2 |nu^T e|; and 1e-9 of the propellant for the
  // mass's integration (integration_rel_tol is 1e-11 by default).
  vec6 miss = r.terminal_error_vector_m;
  if (!miss.allFinite()) miss.setZero();
  const double reached_energy = energy.energy_m2_s3 - 2 * std::abs(energy.multiplier.dot(miss));
  const double allowed =
      power_limited_propellant_kg(problem.mass_kg, reached_energy, power.jet_power_W()) - 1e-9 * r.propellant_kg;
  if (r.propellant_kg < allowed) {
    std::ostringstream text;
    text << std::setprecision(9) << "propellant " << r.propellant_kg << " kg is below the power-limited bound "
         << r.power_limited_bound_kg << " kg (no engine at " << power.jet_power_W()
         << " W of jet power can do that): a defect";
    r.warnings.push_back(text.str());
    r.status = solve_status::failed;
    r.termination = termination_type::verification_failed;
    r.message = text.str();
  }
}

}  // namespace roeopt
