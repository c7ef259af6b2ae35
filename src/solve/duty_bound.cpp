// The duty cycle's infeasibility proof from where it lets the thrust act
// (solve/duty_bound.hpp): the relaxation's support per cell of a partition into
// windows, minimised over nu by smoothed Newton, then bounded from above with the
// planner model's proven primer curvature bound.
#include "solve/duty_bound.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/constants.hpp"
#include "dynamics/planner_model.hpp"
#include "solve/smoothed_newton.hpp"

namespace roeopt {

namespace {

// The offsets are compared on nodes of 64 a revolution, the best one's nu then refined on
// 256 (midpoint rule: (2 pi / 256)^2 / 24 ~ 2.5e-5 relative).
constexpr int scan_nodes_per_rev = 64;
constexpr int optimisation_nodes_per_rev = 256;
// The first cut at k W / 16: the cells' positions in steps of W/16 (368 s at W = 5880
// s, a sixteenth of a window); a proof needs only one offset, and each costs a scan.
constexpr int offsets_tried = 16;
// The smoothing's continuation: from a width of 0.1 of the peak on the scan (from the
// minimum-energy adjoint), from 1e-3 on the refinement (from the scan's minimiser, already
// within the 64-node quadrature's error of the 256-node one), down to 1e-5 on both: the
// smoothing then shifts h by at most width log 2 a second of cell (6.9e-6 peak tf, of the
// order of 1e-5 of h), so nu is that close to the minimiser, well inside the margins
// proofs are made with (3.7e-4 on C 12.7); the proven bound itself is formed unsmoothed.
constexpr double scan_first_eps = 0.1;
constexpr double refine_first_eps = 1e-3;

double revolution_s(const planner_model& model) { return constants::two_pi / model.mean_motion(); }

// The cells with their budgets K_k = min(max_on_s, length), plus what a cell longer than
// window_s adds: the last cell may exceed it by duty_cells' sliver (a cut within 1e-9 of tf
// of tf is dropped), and a window of it burns at most max_on_s, so the whole at most
// max_on_s plus the excess.
struct cell {
  double start, end, budget;
  double length() const { return end - start; }
  bool whole() const { return budget >= length(); }  // the budget covers the cell: top-K is the integral
};

std::vector<cell> cells_of(double tf, const duty_cycle_limit& duty, double offset) {
  std::vector<cell> out;
  for (const auto& c : duty_cells(tf, duty.window_s, offset))
    out.push_back({c[0], c[1], std::min(c[1] - c[0], duty.max_on_s + std::max(0.0, c[1] - c[0] - duty.window_s))});
  return out;
}

// Composite midpoint nodes on every cell, with M(t_j) = Phi(tf, t_j) B(t_j).
struct node_set {
  std::vector<cell> cells;
  std::vector<double> w;
  std::vector<std::size_t> cell_of;
  std::vector<mat63> m;
};

node_set make_nodes(const planner_model& model, double tf, const duty_cycle_limit& duty, double offset,
                    int nodes_per_rev) {
  node_set q;
  q.cells = cells_of(tf, duty, offset);
  const double rev = revolution_s(model);
  for (std::size_t k = 0; k < q.cells.size(); ++k) {
    const cell& c = q.cells[k];
    const int count = std::max(1, static_cast<int>(std::ceil(c.length() * nodes_per_rev / rev)));
    const double h = c.length() / count;
    for (int i = 0; i < count; ++i) {
      q.w.push_back(h);
      q.cell_of.push_back(k);
      q.m.push_back(model.final_influence(c.start + (i + 0.5) * h, tf));
    }
  }
  return q;
}

// The exact top-K integral of a cell on the nodes: the largest values first.
double top_integral(std::vector<std::pair<double, double>>& value_weight, double budget) {
  std::sort(value_weight.begin(), value_weight.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  double sum = 0, left = budget;
  for (const auto& [v, w] : value_weight) {
    if (left <= 0) break;
    const double take = std::min(w, left);
    sum += take * v;
    left -= take;
  }
  return sum;
}

double support_on_nodes(const node_set& q, const vec6& nu) {
  std::vector<std::vector<std::pair<double, double>>> per_cell(q.cells.size());
  for (std::size_t j = 0; j < q.w.size(); ++j)
    per_cell[q.cell_of[j]].push_back({(q.m[j].transpose() * nu).norm(), q.w[j]});
  double sum = 0;
  for (std::size_t k = 0; k < q.cells.size(); ++k) sum += top_integral(per_cell[k], q.cells[k].budget);
  return sum;
}

// min over nu with nu^T d = 1 of sum_k h_k(nu) on the nodes, h_k = min over tau_k of
// K_k tau_k + sum_{j in k} w_j max(0, s_j - tau_k), s_j = |M_j^T nu| (tau_k = 0 on a cell
// its budget covers), each max smoothed by softplus of width eps s_peak, eps first_eps
// down to 1e-5 by tenths, by damped Newton on (y, tau) with nu = d / |d|^2 + Z y, Z an orthonormal basis of
// d's complement on the problem's coordinates. Returns nu (zero-padded).
vec6 minimise_support(const node_set& q, const vec6& d6, int nx, const vec6& start, double first_eps) {
  // Z: the complement of d in R^nx, from a QR of [d, I].
  Eigen::MatrixXd basis(nx, nx + 1);
  basis.col(0) = d6.head(nx);
  basis.rightCols(nx) = Eigen::MatrixXd::Identity(nx, nx);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(basis);
  const Eigen::MatrixXd full_q = qr.householderQ() * Eigen::MatrixXd::Identity(nx, nx);
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(6, nx - 1);
  z.topRows(nx) = full_q.rightCols(nx - 1);
  const vec6 nu0 = d6 / d6.squaredNorm();
  std::vector<int> tau_index(q.cells.size(), -1);
  int free_cells = 0;
  for (std::size_t k = 0; k < q.cells.size(); ++k)
    if (!q.cells[k].whole()) tau_index[k] = free_cells++;
  const int ny = nx - 1, nz = ny + free_cells;
  const auto nu_of = [&](const Eigen::VectorXd& v) -> vec6 { return nu0 + z * v.head(ny); };

  Eigen::VectorXd x(nz);
  x.head(ny) = z.transpose() * (start / start.dot(d6) - nu0);
  // tau_k: the value above which the budget's worth of nodes lies (the exact minimiser).
  {
    const vec6 nu = nu_of(x);
    std::vector<std::vector<std::pair<double, double>>> per_cell(q.cells.size());
    for (std::size_t j = 0; j < q.w.size(); ++j)
      per_cell[q.cell_of[j]].push_back({(q.m[j].transpose() * nu).norm(), q.w[j]});
    for (std::size_t k = 0; k < q.cells.size(); ++k) {
      if (tau_index[k] < 0) continue;
      auto& v = per_cell[k];
      std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      double left = q.cells[k].budget, tau = 0;
      for (const auto& [s, w] : v) {
        tau = s;
        if ((left -= w) <= 0) break;
      }
      x(ny + tau_index[k]) = tau;
    }
  }
  const auto evaluate = [&](const Eigen::VectorXd& v, double width, Eigen::VectorXd* grad, Eigen::MatrixXd* hess) {
    const vec6 nu = nu_of(v);
    double value = 0;
    vec6 g_nu = vec6::Zero();
    mat6 h_nu = mat6::Zero();
    Eigen::MatrixXd h_cross = Eigen::MatrixXd::Zero(6, free_cells);
    Eigen::VectorXd g_tau = Eigen::VectorXd::Zero(free_cells), h_tau = Eigen::VectorXd::Zero(free_cells);
    for (std::size_t k = 0; k < q.cells.size(); ++k)
      if (tau_index[k] >= 0) value += q.cells[k].budget * v(ny + tau_index[k]);
    for (std::size_t j = 0; j < q.w.size(); ++j) {
      const int ti = tau_index[q.cell_of[j]];
      const double tau = ti >= 0 ? v(ny + ti) : 0.0;
      const vec3 xj = q.m[j].transpose() * nu;
      const double s = xj.norm();
      const softplus_terms sp = softplus(s - tau, width);
      value += q.w[j] * sp.value;
      if (!grad || s == 0) continue;
      const vec3 xh = xj / s;
      const vec6 g = q.m[j] * xh;
      g_nu += (q.w[j] * sp.first) * g;
      // M [sp'' xh xh^T + sp'/s (I - xh xh^T)] M^T: the Hessian of sp(|M^T nu| - tau).
      const Eigen::Matrix3d inner =
          (sp.first / s) * Eigen::Matrix3d::Identity() + (sp.second - sp.first / s) * xh * xh.transpose();
      h_nu += q.w[j] * (q.m[j] * inner * q.m[j].transpose());
      if (ti >= 0) {
        g_tau(ti) -= q.w[j] * sp.first;
        h_tau(ti) += q.w[j] * sp.second;
        h_cross.col(ti) -= (q.w[j] * sp.second) * g;
      }
    }
    if (grad) {
      for (std::size_t k = 0; k < q.cells.size(); ++k)
        if (tau_index[k] >= 0) g_tau(tau_index[k]) += q.cells[k].budget;
      grad->resize(nz);
      grad->head(ny) = z.transpose() * g_nu;
      grad->tail(free_cells) = g_tau;
      hess->resize(nz, nz);
      hess->topLeftCorner(ny, ny) = z.transpose() * h_nu * z;
      hess->topRightCorner(ny, free_cells) = z.transpose() * h_cross;
      hess->bottomLeftCorner(free_cells, ny) = hess->topRightCorner(ny, free_cells).transpose();
      hess->bottomRightCorner(free_cells, free_cells) = h_tau.asDiagonal();
    }
    return value;
  };
  // Newton on each width, regularised relative to the Hessian's largest diagonal entry
  // from 1e-12 afresh (a nearly pure Newton step on a convex objective, raised by 100
  // where a step does not descend): at most 80 iterations (a cap: each width starts from
  // the last one's minimiser), stationary at a decrement of 1e-14 of h (the sum over the
  // nodes rounds near there).
  smoothed_newton_settings settings;
  settings.max_iterations = 80;
  settings.stationary_decrement = 1e-14;
  const auto step_of = [nz](const Eigen::VectorXd& g, const Eigen::MatrixXd& h, double mu) -> Eigen::VectorXd {
    const double scale = std::max(h.diagonal().cwiseAbs().maxCoeff(), 1e-300);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(h + mu * scale * Eigen::MatrixXd::Identity(nz, nz));
    return -ldlt.solve(g);
  };
  for (double eps = first_eps; eps >= 0.99e-5; eps /= 10) {  // to 1e-5 (0.99e-5: eps's rounding)
    double peak = 0;
    {
      const vec6 nu = nu_of(x);
      for (const auto& mj : q.m) peak = std::max(peak, (mj.transpose() * nu).norm());
    }
    const double width = eps * peak;
    const auto objective = [&](const Eigen::VectorXd& v, Eigen::VectorXd* grad, Eigen::MatrixXd* hess) {
      return evaluate(v, width, grad, hess);
    };
    smoothed_newton_state state;
    state.mu = 1e-12;
    minimise_smoothed<Eigen::VectorXd, Eigen::MatrixXd>(x, objective, step_of, settings, state);
  }
  return nu_of(x);
}

}  // namespace

std::vector<std::array<double, 2>> duty_cells(double tf_s, double window_s, double offset_s) {
  if (window_s >= tf_s) return {{0.0, tf_s}};
  std::vector<double> cuts{0.0};
  // A cut within 1e-9 of tf of tf would leave a sliver cell; it is dropped, and the last
  // cell, longer than window_s by at most that, gets the excess in its budget (cells_of).
  // 1e-9 tf: far above the cuts' rounding (c += window_s, a few ulps of tf, 1e-15 tf) and
  // far below any window.
  const double sliver = 1e-9 * tf_s;
  for (double c = offset_s > sliver ? offset_s : window_s; c < tf_s - sliver; c += window_s) cuts.push_back(c);
  cuts.push_back(tf_s);
  std::vector<std::array<double, 2>> out;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) out.push_back({cuts[i], cuts[i + 1]});
  return out;
}

double duty_support_estimate(const transfer_problem& problem, const duty_cycle_limit& duty, double offset_s,
                             const vec6& nu, double accel_mps2, int nodes_per_rev) {
  const auto model = problem.planner();
  const node_set q = make_nodes(*model, problem.duration_s, duty, offset_s, nodes_per_rev);
  return accel_mps2 * support_on_nodes(q, nu);
}

double duty_support_upper_bound(const transfer_problem& problem, const duty_cycle_limit& duty, double offset_s,
                                const vec6& nu, double accel_mps2, int panels_per_rev) {
  const auto model = problem.planner();
  const double tf = problem.duration_s, rev = revolution_s(*model);
  constexpr double ulp = std::numeric_limits<double>::epsilon();
  // p(t) = primer_map(t) lambda0 = B(t)^T Phi(tf, t)^T nu: the costates whose primer is
  // M(t)^T nu, the function primer_accel_bound bounds.
  const mat6 phi_f = model->transition(tf, 0.0);
  const vec6 lambda0 = phi_f.transpose() * nu;
  const double lambda_norm = lambda0.norm();
  // lambda0's own rounding, carried through the primer map below.
  const double lambda_rounding = 64 * ulp * phi_f.norm() * nu.norm();
  if (!lambda0.allFinite()) return NAN;
  double total = 0;
  try {
    for (const cell& c : cells_of(tf, duty, offset_s)) {
      const int panels = std::max(1, static_cast<int>(std::ceil(c.length() * panels_per_rev / rev)));
      const double h = c.length() / panels;
      // U on each panel: the line between the node values raised by their rounding, plus
      // P h^2 / 8.
      std::vector<double> upper(static_cast<std::size_t>(panels) + 1);
      for (int i = 0; i <= panels; ++i) {
        const double t = i == panels ? c.end : c.start + i * h;
        const mat63 b = model->control_matrix(t);
        const mat6 phi = model->transition(0.0, t);
        const mat36 map = b.transpose() * phi.transpose();
        const double rounding = 64 * ulp * b.norm() * phi.norm() * lambda_norm + map.norm() * lambda_rounding;
        upper[static_cast<std::size_t>(i)] = (map * lambda0).norm() + rounding;
      }
      std::vector<std::array<double, 2>> line(static_cast<std::size_t>(panels));
      double top = 0;
      for (int i = 0; i < panels; ++i) {
        const double t0 = c.start + i * h, t1 = i + 1 == panels ? c.end : t0 + h;
        const double curvature = model->primer_accel_bound(lambda0, t0, t1) * (t1 - t0) * (t1 - t0) / 8;
        const auto iu = static_cast<std::size_t>(i);
        line[iu] = {upper[iu] + curvature, upper[iu + 1] + curvature};
        top = std::max({top, line[iu][0], line[iu][1]});
      }
      if (!std::isfinite(top)) return NAN;
      // K tau + integral of max(0, U - tau) (any tau >= 0 gives a bound), and the
      // measure of {U > tau}: its derivative is K minus it.
      const auto at = [&](double tau, double& measure) {
        double integral = 0;
        measure = 0;
        for (const auto& [u0, u1] : line) {
          const double lo = std::min(u0, u1), hi = std::max(u0, u1);
          if (lo >= tau) {
            integral += h * (0.5 * (u0 + u1) - tau);
            measure += h;
          } else if (hi > tau) {
            const double fraction = (hi - tau) / (hi - lo);
            integral += 0.5 * h * fraction * (hi - tau);
            measure += h * fraction;
          }
        }
        return c.budget * tau + integral;
      };
      double measure = 0;
      if (c.whole()) {
        total += at(0.0, measure);
        continue;
      }
      // The minimising tau, where the measure above it is the budget: by bisection, to
      // 1e-15 of the top (the doubles' resolution, ~50 halvings; 100 a cap). Any tau gives
      // a bound: the bisection's precision only tightens it.
      double lo = 0, hi = top;
      for (int it = 0; it < 100 && hi - lo > 1e-15 * top; ++it) {
        const double mid = 0.5 * (lo + hi);
        at(mid, measure);
        (measure > c.budget ? lo : hi) = mid;
      }
      total += at(hi, measure);
    }
  } catch (const std::logic_error&) {
    return NAN;  // a planner model without a proven curvature bound
  }
  // The sums' own rounding: a few thousand additions of positive terms.
  return accel_mps2 * total * (1 + 1e-12);
}

duty_infeasibility duty_cycle_infeasibility(const transfer_problem& problem, const duty_cycle_limit& duty,
                                            double lightest_mass_kg) {
  duty_infeasibility best;
  if (problem.thrust_restricted() || !(lightest_mass_kg > 0)) return best;
  const auto model = problem.planner();
  const int nx = problem.dimension;
  const double tf = problem.duration_s;
  vec6 d6 = vec6::Zero();
  d6.head(nx) = problem.required_change().head(nx);
  if (d6.isZero(0)) return best;
  const double accel = problem.thrust_N / lightest_mass_kg;
  // k W / 16, and the cells aligned on tf (the last one whole).
  std::vector<double> offsets{0.0};
  if (duty.window_s < tf) {
    for (int k = 1; k < offsets_tried; ++k) offsets.push_back(duty.window_s * k / offsets_tried);
    offsets.push_back(std::fmod(tf, duty.window_s));
  }
  // nu minimising h on the nodes of q with nu^T d = 1, from `start`, scaled so that its
  // largest |M^T nu| on the nodes is 1; false where it is not finite.
  const auto minimised = [&](const node_set& q, const vec6& start, vec6& nu, double first_eps) {
    nu = minimise_support(q, d6, nx, start, first_eps);
    double peak = 0;
    for (const auto& mj : q.m) peak = std::max(peak, (mj.transpose() * nu).norm());
    if (!(peak > 0) || !nu.allFinite()) return false;
    nu /= peak;
    return true;
  };
  // nu^T d less its rounding: 6 products, 8 ulps of sum |nu_i d_i|.
  const auto target_of = [&](const vec6& nu) {
    return nu.dot(d6) - 8 * std::numeric_limits<double>::epsilon() * nu.cwiseAbs().dot(d6.cwiseAbs());
  };
  // The proof at one offset: nu refined on the finer nodes from the scan's nu, and the
  // proven bound formed for it.
  const auto prove_at = [&](double offset, const vec6& scan_nu) {
    duty_infeasibility at;
    const node_set q = make_nodes(*model, tf, duty, offset, optimisation_nodes_per_rev);
    vec6 nu;
    if (!minimised(q, scan_nu, nu, refine_first_eps)) return at;
    at.offset_s = offset;
    at.nu = nu;
    at.accel_mps2 = accel;
    at.target_mps = target_of(nu);
    at.reach_estimate_mps = accel * support_on_nodes(q, nu);
    at.cells_s = duty_cells(tf, duty.window_s, offset);
    at.reach_bound_mps = duty_support_upper_bound(problem, duty, offset, nu, accel);
    at.proven = at.reach_bound_mps < at.target_mps;
    at.margin_m = (at.target_mps - at.reach_bound_mps) / nu.norm();
    return at;
  };
  double best_ratio = INFINITY, best_offset = NAN;
  vec6 best_nu = vec6::Zero();
  for (const double offset : offsets) {
    const node_set q = make_nodes(*model, tf, duty, offset, scan_nodes_per_rev);
    // The start: the minimum-energy adjoint W^-1 d on the nodes.
    mat6 gram = mat6::Zero();
    for (std::size_t j = 0; j < q.m.size(); ++j) gram += q.w[j] * q.m[j] * q.m[j].transpose();
    vec6 start = vec6::Zero(), nu;
    start.head(nx) = gram.topLeftCorner(nx, nx).ldlt().solve(d6.head(nx));
    if (!start.allFinite() || !(start.dot(d6) > 0) || !minimised(q, start, nu, scan_first_eps)) continue;
    const double ratio = accel * support_on_nodes(q, nu) / target_of(nu);
    // An offset whose scan estimate is within the scan's quadrature error of the target
    // (the midpoint rule on 64 nodes a revolution: (2 pi / 64)^2 / 24 ~ 4e-4 relative,
    // doubled) is proven at once: a proof needs only to hold, and the remaining offsets
    // then cost nothing.
    if (ratio < 1 + 1e-3) {
      duty_infeasibility at = prove_at(offset, nu);
      if (at.proven) return at;
    }
    if (!(ratio < best_ratio)) continue;
    best_ratio = ratio;
    best_offset = offset;
    best_nu = nu;
  }
  if (std::isnan(best_offset)) return best;
  // None proven: the figures at the offset whose estimate is lowest (the proof formed
  // again there when it was tried above: it fails the same way, deterministically).
  return prove_at(best_offset, best_nu);
}

std::string describe(const duty_infeasibility& proof, const duty_cycle_limit& duty) {
  std::ostringstream m;
  m.precision(6);
  m << "the duty cycle's windows cut at";
  for (const auto& c : proof.cells_s) m << " " << c[0];
  m << " s, each burning at most min(max_on_s " << duty.max_on_s << " s, its length), let the thrust (at most "
    << proof.accel_mps2 << " m/s^2, at the lightest mass any plan reaches) deliver at most " << proof.reach_bound_mps
    << " m/s along the dual direction nu (proven: the primer's curvature bound on panels of 1/1024 revolution), where "
       "the target needs "
    << proof.target_mps << " m/s";
  if (proof.proven) m << ": no plan comes within " << proof.margin_m << " m of the target";
  return m.str();
}

}  // namespace roeopt
