#include "solve/convex_dual.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/constants.hpp"
#include "ocp/shooting_detail.hpp"
#include "solve/gauss_error_bound.hpp"

namespace roeopt {
namespace {

// Numerically stable softplus and its derivatives for phi(s) = width log(1 + exp((s - 1)/width)).
struct softplus_terms {
  double value, first, second;
};
softplus_terms softplus(double s, double width) {
  const double x = (s - 1.0) / width;
  // exp(-40) ~ 4e-18 is below the resolution of the sums; cutting there also keeps exp
  // away from its slow underflow path.
  if (x < -40) return {0.0, 0.0, 0.0};
  if (x > 40) return {width * x, 1.0, 0.0};
  const double e = std::exp(-std::abs(x));
  const double sp = (x > 0 ? x : 0.0) + std::log1p(e);
  const double sig = x > 0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
  return {width * sp, sig, sig * (1.0 - sig) / width};
}

// Solve H x = g on the leading `n` coordinates (the problem's dimensions).
vec6 solve_leading(const mat6& h, const vec6& g, int n) {
  vec6 x = vec6::Zero();
  x.head(n) = h.topLeftCorner(n, n).ldlt().solve(g.head(n));
  return x;
}

constexpr int reach_nodes_per_rev = 256;  // Simpson on a smooth integrand: error ~1e-10 relative

}  // namespace

convex_companion::convex_companion(const transfer_problem& problem, int nodes_per_rev)
    : m_problem(problem), m_model(problem.planner()), m_nx(problem.dimension), m_nu(problem.planar() ? 2 : 3) {
  m_d6 = vec6::Zero();
  m_d6.head(m_nx) = problem.required_change().head(m_nx);
  m_d = m_d6.head(m_nx);
  m_dual = make_quadrature(nodes_per_rev, false);
  m_reach = make_quadrature(reach_nodes_per_rev, true);
}

std::shared_ptr<const convex_companion::quadrature> convex_companion::make_quadrature(int nodes_per_rev,
                                                                                      bool with_gram) const {
  // Keyed by everything the planner model depends on (its kind, the chief's mean
  // elements, the duration, the dimension).
  struct cache_entry {
    planner_model_kind kind;
    double n, theta0, e, i, omega, duration;
    int nodes, nx;
    bool gram;
    std::shared_ptr<const quadrature> value;
  };
  thread_local std::vector<cache_entry> cache;
  const chief_orbit& chief = m_problem.chief;
  for (const auto& e : cache)
    if (e.kind == m_problem.model && e.n == chief.mean_motion_rad_s && e.theta0 == chief.theta0_rad &&
        e.e == chief.eccentricity && e.i == chief.inclination_rad && e.omega == chief.arg_perigee_rad &&
        e.duration == m_problem.duration_s && e.nodes == nodes_per_rev && e.nx == m_nx && e.gram == with_gram)
      return e.value;
  auto built = std::make_shared<quadrature>();
  quadrature& q = *built;
  const double period = constants::two_pi / m_model->mean_motion();
  int intervals = static_cast<int>(std::ceil(nodes_per_rev * m_problem.duration_s / period));
  intervals = std::max(intervals + (intervals % 2), 16);  // Simpson needs an even count
  const double h = m_problem.duration_s / intervals;
  q.t.resize(intervals + 1);
  q.w.resize(intervals + 1);
  q.m.resize(intervals + 1);
  for (int j = 0; j <= intervals; ++j) {
    q.t[j] = h * j;
    q.w[j] = (j == 0 || j == intervals) ? h / 3 : (j % 2 ? 4 * h / 3 : 2 * h / 3);
    q.m[j] = influence(q.t[j]);
    if (with_gram) {
      q.gram.push_back(q.m[j] * q.m[j].transpose());
      vec6 inverse = vec6::Zero();
      for (int i = 0; i < 6; ++i)
        if (q.gram.back()(i, i) > 0) inverse(i) = 1 / std::sqrt(q.gram.back()(i, i));
      q.inverse_row_norms.push_back(inverse);
    }
  }
  if (cache.size() >= 4) cache.erase(cache.begin());
  cache.push_back({m_problem.model, chief.mean_motion_rad_s, chief.theta0_rad, chief.eccentricity,
                   chief.inclination_rad, chief.arg_perigee_rad, m_problem.duration_s, nodes_per_rev, m_nx, with_gram,
                   built});
  return built;
}

mat63 convex_companion::influence(double t_s) const {
  mat63 m = m_model->final_influence(t_s, m_problem.duration_s);
  if (m_nx < 6) {
    m.bottomRows(6 - m_nx).setZero();
    m.rightCols(3 - m_nu).setZero();
  }
  return m;
}

vec6 convex_companion::initial_costate(const vecx& nu) const {
  vec6 lambda_f = vec6::Zero();
  lambda_f.head(m_nx) = (m_problem.mass_kg / m_problem.exhaust_velocity_mps) * nu;
  return m_model->transition(m_problem.duration_s, 0.0).transpose() * lambda_f;
}

dual_solution convex_companion::maximize(double umax, double width_start, double width_end, const vecx* start) const {
  dual_solution out;
  const quadrature& q = *m_dual;
  const int nx = m_nx;
  vec6 nu = vec6::Zero();
  if (start && start->size() == nx && start->allFinite()) {
    nu.head(nx) = *start;
  } else {
    // Minimum-energy adjoint nu = W^-1 d (W the controllability Gramian), scaled so
    // that the primer bound is exceeded a little at its peak: a burn structure to start from.
    mat6 gram = mat6::Zero();
    for (std::size_t j = 0; j < q.t.size(); ++j) gram += q.w[j] * q.m[j] * q.m[j].transpose();
    nu = solve_leading(gram, m_d6, nx);
    double peak = 0;
    for (const auto& mj : q.m) peak = std::max(peak, (mj.transpose() * nu).norm());
    if (!(peak > 0) || !nu.allFinite()) {
      out.ok = m_d.isZero(0);
      out.nu = vecx::Zero(nx);
      return out;
    }
    nu *= 1.2 / peak;
  }

  auto evaluate = [&](const vec6& v, double width, vec6* grad, mat6* hess) {
    double integral = 0;
    if (grad) grad->setZero();
    if (hess) hess->setZero();
    for (std::size_t j = 0; j < q.t.size(); ++j) {
      const vec3 x = q.m[j].transpose() * v;
      const double s = x.norm();
      const auto sp = softplus(s, width);
      integral += q.w[j] * sp.value;
      if (!grad || s == 0 || sp.first == 0) continue;
      const vec3 xh = x / s;
      const vec6 mx = q.m[j] * xh;
      *grad -= (umax * q.w[j] * sp.first) * mx;
      if (hess) {
        // M [phi'' xh xh^T + phi'/s (I - xh xh^T)] M^T
        const Eigen::Matrix3d inner =
            (sp.first / s) * Eigen::Matrix3d::Identity() + (sp.second - sp.first / s) * xh * xh.transpose();
        *hess -= (umax * q.w[j]) * (q.m[j] * inner * q.m[j].transpose());
      }
    }
    if (grad) *grad += m_d6;
    return v.dot(m_d6) - umax * integral;
  };

  double width = width_start;
  vec6 g;
  mat6 hmat;
  double mu_rel = 1e-10;
  while (true) {
    for (int it = 0; it < 60; ++it) {
      const double value = evaluate(nu, width, &g, &hmat);
      ++out.newton_iterations;
      const mat6 neg_h = -hmat;
      const double scale = std::max(neg_h.topLeftCorner(nx, nx).trace() / nx, 1e-300);
      vec6 step;
      double decrement = 0;
      bool stepped = false, stationary = false;
      for (int attempt = 0; attempt < 12 && !stepped; ++attempt) {
        step = solve_leading(neg_h + mu_rel * scale * mat6::Identity(), g, nx);
        decrement = g.dot(step);
        if (!step.allFinite() || decrement < 0) {
          mu_rel *= 100;
          continue;
        }
        if (decrement <= 1e-15 * std::max(std::abs(value), 1e-9)) {
          stepped = stationary = true;
          break;
        }
        double t = 1.0;
        for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
          const vec6 trial = nu + t * step;
          if (evaluate(trial, width, nullptr, nullptr) >= value + 1e-4 * t * decrement) {
            nu = trial;
            stepped = true;
            break;
          }
        }
        if (!stepped)
          mu_rel *= 100;
        else if (t == 1.0)
          mu_rel = std::max(mu_rel * 0.1, 1e-14);
      }
      out.value = value;
      if (!stepped || stationary || decrement <= 1e-13 * std::max(std::abs(value), 1e-9)) break;
    }
    if (width <= width_end) break;
    width = std::max(width / 10.0, width_end);
  }
  out.nu = nu.head(nx);
  out.ok = nu.allFinite();
  return out;
}

template <class PieceFactors>
convex_companion::piece_integrals convex_companion::integrate_pieces(const vecx& nu_in,
                                                                     const std::vector<double>& breaks_s,
                                                                     const PieceFactors& factors, double band) const {
  // The pieces of [0, tf] between the roots of s = |M^T nu| = 1, the shooting's panel
  // bounds and `breaks_s`, each integrated by 8-point Gauss-Legendre. s = |B(t)^T
  // Phi(0, t)^T lambda~| with lambda~ = Phi(tf, 0)^T nu: the primer of the costates
  // lambda~, so the roots of s = 1 are located exactly as the shooting locates switches
  // (a switching function with m~ = 1 and lambda_m = 1, ocp/shooting_detail.hpp), and
  // every piece's integrand is smooth: panels of 1/32 revolution, as the burn arcs are
  // integrated (ocp/burn_quadrature.cpp: rounding level on such panels), and each
  // piece's error bounded (gauss_error_bound).
  using namespace shooting_detail;
  vec6 nu = vec6::Zero();
  nu.head(m_nx) = nu_in;
  const double n = m_model->mean_motion();
  const vec6 lambda = m_model->transition(m_problem.duration_s, 0.0).transpose() * nu;
  const double lambda_norm = lambda.norm();
  const primer_terms terms{m_model.get(), n, lambda / n};  // q = n primer_map (lambda / n) = M^T nu
  // With a band, the pieces change sign with hysteresis: a piece below ends where s
  // reaches 1 + band, a piece above where it falls to 1 - band. Where the primer is flat
  // at 1 (a singular transfer, solve/singular_arc.hpp: |s - 1| ~ 1e-15 throughout) the
  // exact roots of s = 1 are rounding noise, as many as the root search can find; a band
  // of 1e-12 leaves none. Inside a piece the integrand may then sit up to `band` on the
  // wrong side of zero; the pieces' error bounds allow for it (allowance below).
  bool above = false;
  const auto excess_at = [&above, band](double, double primer_norm) {
    return switching_value{primer_norm - (above ? 1.0 - band : 1.0 + band), 1.0};
  };
  const double tau_f = n * m_problem.duration_s;
  // TOMS 748's tolerance on a root (eps_tolerance(50): 2^-49 relative), with a margin of 8.
  const double root_tolerance_s = std::ldexp(1.0, -46) * std::max(tau_f, 1.0) / n;
  const auto grid = make_panel_grid(*m_model, m_problem, tau_f, constants::two_pi / 32);
  std::size_t next_break = 0;  // the first break after tau
  double tau = 0, tau_arc_start = -1;
  piece_integrals out;
  double magnitude = 0;  // sum of |piece values|, for the summation's rounding
  std::size_t pieces = 0;
  above = terms.primer(0.0).norm() > 1 + band;
  // Gauss-Legendre on [a, b], with its error bound; `cached` when [a, b] is panel k whole
  // (its nodes' G tabulated); root_ends: how many of a, b are computed roots.
  const auto gauss = [&](double a, double b, bool cached, std::size_t k, int root_ends) {
    const double half = 0.5 * (b - a), mid = 0.5 * (b + a);
    const double mid_s = mid / n;
    const std::array<piece_factor, 2> phi = factors(above, mid_s);
    if (phi[0].zero() && phi[1].zero() &&
        (band == 0 || (factors(!above, mid_s)[0].zero() && factors(!above, mid_s)[1].zero())))
      return;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (std::size_t j = 0; j < gauss_nodes.size(); ++j) {
      const double tau_j = mid + half * gauss_nodes[j];
      const vec3 q = cached ? vec3(grid->nodes[k][j] * terms.w) : terms.primer(tau_j);
      const double s = q.norm(), excess = std::max(above ? s - 1.0 : 1.0 - s, 0.0);
      for (int i = 0; i < 2; ++i)
        if (!phi[i].zero()) sum(i) += gauss_weights[j] * std::max(phi[i].value(tau_j / n, mid_s), 0.0) * excess;
    }
    const Eigen::Vector2d value = (half / n) * sum;  // dt = dtau / n
    out.value += value;
    magnitude += value.cwiseAbs().sum();
    ++pieces;
    const planner_model::primer_expansion expansion = m_model->expand_primer(lambda, mid_s);
    const gauss_piece piece{a / n, b / n, root_ends, root_tolerance_s};
    // The band's allowance: the clipped excess differs from the analytic phi (s - 1)
    // by at most band phi, in the quadrature and in the integral (2 band phi L), and the
    // other side's term, dropped, is at most band phi_other (L the piece's length; phi is
    // constant or T / m(t), monotone, so its largest value on the piece is at an end).
    const std::array<piece_factor, 2> other = factors(!above, mid_s);
    const auto largest = [&](const piece_factor& f) {
      return f.zero() ? 0.0 : std::max({f.value(a / n, mid_s), f.value(b / n, mid_s), 0.0});
    };
    for (int i = 0; i < 2; ++i)
      out.error_bound(i) += gauss_error_bound(*m_model, expansion, lambda_norm, piece, phi[i]) +
                            band * ((b - a) / n) * (2 * largest(phi[i]) + largest(other[i]));
  };
  bool started_at_root = false;
  // A bound on the roots: a trigonometric polynomial of the model's harmonics has a few
  // roots of s = 1 a revolution, and 64 a revolution is far beyond any. Past it the roots
  // are rounding noise (a flat primer): then the band; and past it with the band (a
  // primer grazing 1 + band over long stretches), no answer.
  const double max_roots = 64 * (tau_f / constants::two_pi + 1);
  int roots = 0;
  for (std::size_t k = 0; tau < tau_f;) {
    const double t1 = grid->bounds[k + 1];
    const bool whole = tau == grid->bounds[k];
    const double root =
        locate_switch(terms, tau, t1, tau_arc_start, above, excess_at, whole ? &grid->checks[k] : nullptr);
    if (root >= 0 && ++roots > max_roots && band == 0) return integrate_pieces(nu_in, breaks_s, factors, 1e-12);
    if (std::isnan(root) || roots > max_roots) {  // a nu whose primer overflows, or chatters within the band
      out.value = out.error_bound = Eigen::Vector2d::Constant(NAN);
      return out;
    }
    const double end = root >= 0 ? root : t1;
    // The breaks split the integration only, not the root search: a break next to a
    // root (a flown switch where s = 1 at tf) would leave a piece of a few ulps.
    double a = tau;
    bool a_is_root = started_at_root;
    while (next_break < breaks_s.size() && n * breaks_s[next_break] <= a) ++next_break;
    for (; next_break < breaks_s.size() && n * breaks_s[next_break] < end; ++next_break) {
      gauss(a, n * breaks_s[next_break], false, k, a_is_root ? 1 : 0);
      a = n * breaks_s[next_break];
      a_is_root = false;
    }
    gauss(a, end, whole && root < 0 && a == tau, k, (a_is_root ? 1 : 0) + (root >= 0 ? 1 : 0));
    if (root >= 0) {
      above = !above;
      tau_arc_start = root;
    } else {
      ++k;
    }
    started_at_root = root >= 0;
    tau = end;
  }
  // Recursive summation of the pieces: within (pieces + 8) ulps of their magnitudes.
  out.error_bound +=
      Eigen::Vector2d::Constant(static_cast<double>(pieces + 8) * std::numeric_limits<double>::epsilon() * magnitude);
  return out;
}

namespace {

piece_factor constant_factor(double value) {
  piece_factor f;
  f.constant = value;
  return f;
}

}  // namespace

dual_lower_bound convex_companion::lower_bound_from(const vecx& nu, double umax, double excess_integral,
                                                    double excess_error_bound) const {
  dual_lower_bound out;
  if (std::isnan(excess_integral)) return out;  // no bound from a nu whose primer overflows
  vec6 nu6 = vec6::Zero();
  nu6.head(m_nx) = nu;
  // nu^T d's rounding: 6 products, 8 ulps of sum |nu_i d_i|.
  const double rounding = 8 * std::numeric_limits<double>::epsilon() * nu6.cwiseAbs().dot(m_d6.cwiseAbs());
  out.quadrature_error_mps = umax * excess_error_bound + rounding;
  out.value_mps = nu6.dot(m_d6) - umax * excess_integral - out.quadrature_error_mps;
  return out;
}

dual_lower_bound convex_companion::exact_value(const vecx& nu, double umax) const {
  const piece_integrals integral = integrate_pieces(nu, {}, [](bool above, double) {
    return std::array<piece_factor, 2>{constant_factor(above ? 1.0 : 0.0), piece_factor{}};
  });
  return lower_bound_from(nu, umax, integral.value(0), integral.error_bound(0));
}

flown_certificate convex_companion::certify_flown(const vecx& nu, double umax, const flown_thrust& flown) const {
  // Delta-v - D(nu; d_flown) = integral of |u| - nu^T M u + umax max(0, s - 1), with
  // d_flown = integral of M u dt the change the flown control makes (weak duality,
  // model.md sec. 6). With u along the primer of costates proportional to nu, nu^T M u
  // = |u| s, so the integrand is |u| (1 - s) + umax max(0, s - 1): on a burn (|u| =
  // T/m <= umax) (T/m)(1 - s) where s <= 1 and (umax - T/m)(s - 1) where s > 1, on a
  // coast umax max(0, s - 1). Each node's value is >= 0, and so is the sum. The same
  // pass integrates max(0, s - 1) for D(nu) against the requested target.
  const std::vector<double>& switches = flown.switch_times_s;
  // burned_before[k]: thrusting time before switch k.
  std::vector<double> burned_before(switches.size() + 1, 0.0);
  bool on = flown.on_at_start;
  double last = 0;
  for (std::size_t k = 0; k < switches.size(); ++k) {
    burned_before[k + 1] = burned_before[k] + (on ? switches[k] - last : 0.0);
    last = switches[k];
    on = !on;
  }
  const double flow = flown.thrust_N / m_problem.exhaust_velocity_mps;  // [kg/s]
  const piece_integrals integrals = integrate_pieces(nu, switches, [&](bool above, double mid_s) {
    // Which flown arc the piece lies in: the pieces are split at every switch.
    const auto arc =
        static_cast<std::size_t>(std::upper_bound(switches.begin(), switches.end(), mid_s) - switches.begin());
    const bool burning = flown.on_at_start == (arc % 2 == 0);
    const piece_factor excess = constant_factor(above ? 1.0 : 0.0);
    if (!burning) return std::array<piece_factor, 2>{constant_factor(above ? umax : 0.0), excess};
    piece_factor gap;  // above: umax - T/m(t); below: T/m(t)
    gap.constant = above ? umax : 0.0;
    gap.thrust_coefficient = above ? -1.0 : 1.0;
    gap.thrust_N = flown.thrust_N;
    gap.flow_kg_s = flow;
    const double arc_start = arc == 0 ? 0.0 : switches[arc - 1];
    gap.mass_mid_kg = m_problem.mass_kg - flow * (burned_before[arc] + (mid_s - arc_start));
    return std::array<piece_factor, 2>{gap, excess};
  });
  flown_certificate out;
  out.gap_mps = integrals.value(0) + integrals.error_bound(0);
  const dual_lower_bound bound = lower_bound_from(nu, umax, integrals.value(1), integrals.error_bound(1));
  out.dual_value_mps = bound.value_mps;
  out.quadrature_error_mps = bound.quadrature_error_mps;
  return out;
}

double convex_companion::burn_primer_integral(const vecx& nu_in) const {
  vec6 nu = vec6::Zero();
  nu.head(m_nx) = nu_in;
  double integral = 0;
  const quadrature& q = *m_dual;
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    const double s = (q.m[j].transpose() * nu).norm();
    if (s > 1) integral += q.w[j] * s;
  }
  return integral;
}

int convex_companion::shortest_burn_nodes(const vecx& nu_in) const {
  vec6 nu = vec6::Zero();
  nu.head(m_nx) = nu_in;
  const quadrature& q = *m_dual;
  int shortest = std::numeric_limits<int>::max(), run = 0;
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    if ((q.m[j].transpose() * nu).norm() > 1) {
      ++run;
    } else if (run > 0) {
      shortest = std::min(shortest, run);
      run = 0;
    }
  }
  if (run > 0) shortest = std::min(shortest, run);
  return shortest;
}

double convex_companion::minimize_weighted_reach(const std::vector<double>& weights, double delta_start,
                                                 vec6& nu) const {
  // min sum_j rho_j |M_j^T nu| subject to nu^T d = 1, rho_j = Simpson weight * w(t_j).
  // nu = nu_p + N z with N an orthonormal basis of d's complement (within the problem's
  // dimensions); |x| is smoothed as sqrt(|x|^2 + delta^2) with delta -> 1e-10 (|M^T nu|
  // is of order one at the optimum).
  const quadrature& q = *m_reach;
  const int nx = m_nx;
  const vec6 nu_p = m_d6 / m_d6.squaredNorm();
  Eigen::HouseholderQR<matx> qr(m_d);
  mat6 basis = mat6::Zero();  // columns 0..nx-2 span d's complement
  basis.topLeftCorner(nx, nx - 1) = matx(qr.householderQ()).rightCols(nx - 1);
  vec6 z = basis.transpose() * (nu - nu_p);
  auto objective = [&](const vec6& zz, double delta, vec6* grad, mat6* hess) {
    const vec6 v = nu_p + basis * zz;
    double f = 0;
    vec6 gx = vec6::Zero();
    mat6 hx = mat6::Zero();
    for (std::size_t j = 0; j < q.t.size(); ++j) {
      const vec3 x = q.m[j].transpose() * v;
      const double r = std::sqrt(x.squaredNorm() + delta * delta);
      const double rho = q.w[j] * weights[j];
      f += rho * r;
      if (!grad && !hess) continue;
      const vec6 mx = q.m[j] * x;
      if (grad) gx += (rho / r) * mx;
      // rho M (I - x x^T / r^2) M^T / r
      if (hess) hx += (rho / r) * q.gram[j] - (rho / (r * r * r)) * (mx * mx.transpose());
    }
    if (grad) *grad = basis.transpose() * gx;
    if (hess) *hess = basis.transpose() * hx * basis;
    return f;
  };
  for (double delta = delta_start; delta >= 1e-10; delta *= 0.1) {
    for (int it = 0; it < 50; ++it) {
      vec6 g;
      mat6 h;
      const double f = objective(z, delta, &g, &h);
      const int k = nx - 1;
      const mat6 hreg = h + 1e-14 * std::max(h.topLeftCorner(k, k).trace(), 1e-300) * mat6::Identity();
      const vec6 step = -solve_leading(hreg, g, k);
      const double decrement = -g.dot(step);
      if (!step.allFinite() || decrement <= 1e-16 * f) break;
      double t = 1;
      bool moved = false;
      for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
        const vec6 trial = z + t * step;
        if (objective(trial, delta, nullptr, nullptr) <= f - 1e-4 * t * decrement) {
          z = trial;
          moved = true;
          break;
        }
      }
      if (!moved || decrement <= 1e-14 * f) break;
    }
  }
  nu = nu_p + basis * z;
  double f = 0;
  for (std::size_t j = 0; j < q.t.size(); ++j) f += q.w[j] * weights[j] * (q.m[j].transpose() * nu).norm();
  return f;
}

min_thrust_solution convex_companion::minimum_thrust(const vecx* start) const {
  min_thrust_solution out;
  if (m_d.isZero(0)) {  // the free drift: reached with no thrust at all
    out.ok = true;
    out.nu = vecx::Zero(m_nx);
    return out;
  }
  const quadrature& q = *m_reach;
  // Start from the Gramian solution W^-1 d scaled to nu^T d = 1, or from a neighbour's
  // minimiser when that is better on the objective: a neighbour's direction can be
  // nearly orthogonal to this d, and scaled to nu^T d = 1 it would start far away.
  mat6 gram = mat6::Zero();
  for (std::size_t j = 0; j < q.t.size(); ++j) gram += q.w[j] * q.m[j] * q.m[j].transpose();
  vec6 nu = solve_leading(gram, m_d6, m_nx);
  nu /= nu.dot(m_d6);
  auto reach_integral = [&](const vec6& v) {
    double f = 0;
    for (std::size_t j = 0; j < q.t.size(); ++j) f += q.w[j] * (q.m[j].transpose() * v).norm();
    return f;
  };
  bool warm_started = false;
  if (start && start->size() == m_nx && start->allFinite() && start->dot(m_d) > 0) {
    vec6 warm = vec6::Zero();
    warm.head(m_nx) = *start / start->dot(m_d);
    if (reach_integral(warm) < reach_integral(nu)) {
      nu = warm;
      warm_started = true;
    }
  }
  const double m0 = m_problem.mass_kg, c = m_problem.exhaust_velocity_mps;
  std::vector<double> weights(q.t.size(), 1.0);
  // With the thrust always on, m(t) = m0 - T t / c and the reach condition is
  // T J(T) >= m0 with J(T) = min integral |M^T nu| / (1 - T t / (c m0)) dt: a fixed point
  // that converges in a few passes because the propellant is a tiny fraction of m0.
  // Cold, it starts from the constant-mass minimum m0 u_min (model.md sec. 6); warm,
  // from the neighbour's direction as it stands, and the first pass does the rest.
  double thrust;
  if (warm_started) {
    thrust = m0 / reach_integral(nu);
  } else {
    out.constant_mass_thrust_N = m0 / minimize_weighted_reach(weights, 1e-3, nu);
    thrust = out.constant_mass_thrust_N;
  }
  auto set_weights = [&](double t_N) {
    for (std::size_t j = 0; j < q.t.size(); ++j) {
      const double remaining = 1.0 - t_N * q.t[j] / (c * m0);
      weights[j] = remaining > 0 ? 1.0 / remaining : 1e300;
    }
  };
  // The fixed point in T for nu as it stands first, a pass over the nodes each: nu is
  // a minimiser, so its error moves J only at second order, and the first Newton pass
  // below then starts from weights within ~1e-8 of the final ones instead of ~1e-4
  // (the propellant fraction). That saves one of the three Newton passes a solve took.
  for (int pass = 0; pass < 5; ++pass) {
    set_weights(thrust);
    double weighted = 0;
    for (std::size_t j = 0; j < q.t.size(); ++j) weighted += q.w[j] * weights[j] * (q.m[j].transpose() * nu).norm();
    const double next = m0 / weighted;
    const bool settled = std::abs(next - thrust) <= 1e-13 * thrust;
    thrust = next;
    if (settled || !std::isfinite(thrust)) break;
  }
  for (int pass = 0; pass < 20; ++pass) {
    set_weights(thrust);
    // The weights move by ~1e-5 between passes, and a neighbour's minimiser is close:
    // Newton at the final smoothing suffices (a warm first pass from 1e-8 instead gave
    // the same min_thrust_N to 3e-15 on sweeps/rephasing-map.yaml, 3 % more instructions).
    const double next = m0 / minimize_weighted_reach(weights, 1e-10, nu);
    // 1e-10 relative is below the quadrature error of the reach integral itself.
    const bool done = std::abs(next - thrust) <= 1e-10 * thrust;
    thrust = next;
    if (done) break;
  }
  out.thrust_N = thrust;
  out.nu = nu.head(m_nx);
  out.ok = std::isfinite(thrust) && thrust > 0;
  if (out.ok) {
    out.bracket_N = reach_bracket(nu, thrust);
    // The bracket's lower end is the fixed point of T = m0 / h_nu(T) for this nu, settled
    // to rounding where the passes above stop at 1e-10: the same estimate, sharper.
    if (std::isfinite(out.bracket_N[0])) out.thrust_N = out.bracket_N[0];
  }
  return out;
}

std::array<double, 2> convex_companion::reach_bracket(const vec6& nu_in, double thrust_N) const {
  // On the reach quadrature's nodes, T is feasible iff T rho(T) >= m0, rho(T) = max{r :
  // r d in R(T)}, R(T) = {sum_j w_j M_j u_j : |u_j| <= a_j} with a_j = 1/(1 - T t_j/(c m0))
  // (the always-on mass, in units of T/m0), and rho(T) = min over nu^T d = 1 of
  // h(nu) = sum_j w_j a_j |M_j^T nu| (gauge duality); T rho(T) increases with T.
  const quadrature& q = *m_reach;
  const double m0 = m_problem.mass_kg, c = m_problem.exhaust_velocity_mps;
  const int nx = m_nx;
  const auto weight = [&](double t_N, std::size_t j) { return 1.0 / (1.0 - t_N * q.t[j] / (c * m0)); };
  std::array<double, 2> bracket{NAN, NAN};
  const double nu_d = nu_in.dot(m_d6);
  if (!(nu_d > 0) || !(thrust_N * m_problem.duration_s < c * m0)) return bracket;
  const vec6 nu = nu_in / nu_d;
  // Lower: any nu bounds rho(T) <= h(nu), so T h_nu(T) < m0 makes T infeasible. T_lo is
  // the fixed point of T = m0 / h_nu(T), taken where T h_nu(T) <= m0 holds: every
  // thrust below it is then infeasible.
  const auto support = [&](double t_N) {
    double h = 0;
    for (std::size_t j = 0; j < q.t.size(); ++j) h += q.w[j] * weight(t_N, j) * (q.m[j].transpose() * nu).norm();
    return h;
  };
  double lo = thrust_N;
  for (int pass = 0; pass < 20; ++pass) {
    const double next = m0 / support(lo);
    const bool settled = std::abs(next - lo) <= 4 * std::numeric_limits<double>::epsilon() * lo;
    lo = next;
    if (settled) break;
  }
  if (const double h = support(lo); lo * h > m0) lo = m0 / h;  // then below: T h(T) increases with T
  bracket[0] = lo;
  // Upper: a control that reaches d. u_j = a_j (z_j + sum_i beta_i y^_ij) / (1 + |beta|_1)
  // with z_j = x_j / sqrt(|x_j|^2 + delta^2), x_j = M_j^T nu (full thrust along the primer
  // where it is not small, less where it nearly vanishes: the smoothed minimiser's
  // gradient, which is parallel to d), y_ij = M_j^T e_i, and beta cancelling what is left
  // across d: its image is r d with r = gamma / (1 + |beta|_1), a point of R(T) on the ray
  // of d. `used` returns sum_j w_j |u_j| / a_j, the time-integral of the throttle.
  const double delta = 1e-10;  // the minimiser's last smoothing (minimize_weighted_reach)
  // z_j, which does not depend on the thrust: once for every attempt below.
  std::vector<vec3> primer_direction(q.t.size());
  for (std::size_t j = 0; j < q.t.size(); ++j) {
    const vec3 x = q.m[j].transpose() * nu;
    primer_direction[j] = x / std::sqrt(x.squaredNorm() + delta * delta);
  }
  const auto reach_ratio = [&](double t_N, double& used) -> double {
    vec6 g = vec6::Zero();
    mat6 v = mat6::Zero();
    // M_j y_ij = (M_j M_j^T) e_i and |y_ij|^2 = (M_j M_j^T)_ii: from the stored Gramians.
    for (std::size_t j = 0; j < q.t.size(); ++j) {
      const double wa = q.w[j] * weight(t_N, j);
      g += wa * (q.m[j] * primer_direction[j]);
      for (int i = 0; i < nx; ++i) v.col(i) += (wa * q.inverse_row_norms[j](i)) * q.gram[j].col(i);
    }
    const vecx d = m_d6.head(nx);
    const matx across = matx::Identity(nx, nx) - d * d.transpose() / d.squaredNorm();
    // beta only where g is off the ray by more than rounding; across V has rank nx - 1 at
    // most (it maps into d's complement), and the SVD's threshold keeps its rounding-level
    // singular value (1e-16 of the largest) from amplifying what it solves for. Kept only
    // if it helps. (A complete orthogonal decomposition left 2.6e-11 of g off the ray on
    // one of the 200 random problems of the cross-check; the SVD leaves 1e-16 on all.)
    vecx beta = vecx::Zero(nx);
    const double g_off = (across * g.head(nx)).norm();
    if (g_off > 1e-14 * g.head(nx).norm()) {
      Eigen::JacobiSVD<matx> svd(across * v.topLeftCorner(nx, nx), Eigen::ComputeThinU | Eigen::ComputeThinV);
      svd.setThreshold(1e-10);
      const vecx solved = svd.solve(-across * g.head(nx));
      if (solved.allFinite() && (across * (g.head(nx) + v.topLeftCorner(nx, nx) * solved)).norm() < g_off)
        beta = solved;
    }
    const vecx image = g.head(nx) + v.topLeftCorner(nx, nx) * beta;
    const double beta_norm = beta.lpNorm<1>();
    // Off the ray by 1e-12 of its length at most (1e-8 m of a 10-km change): rounding
    // level; more means neither g nor the correction is on it.
    if ((across * image).norm() > 1e-12 * image.norm()) return NAN;
    used = 0;
    for (std::size_t j = 0; j < q.t.size(); ++j) {
      // u_j = z_j + M_j^T (sum_i beta_i e_i / |y_ij|): one product.
      vec6 scaled = vec6::Zero();
      scaled.head(nx) = beta.cwiseProduct(q.inverse_row_norms[j].head(nx));
      const vec3 u = primer_direction[j] + q.m[j].transpose() * scaled;
      used += q.w[j] * u.norm() / (1 + beta_norm);
    }
    return image.dot(d) / d.squaredNorm() / (1 + beta_norm);
  };
  // Scaled by s <= 1 to land on d exactly, the control throttles to sigma_j = s |u_j| m/m0
  // of T. It is heavier than on the always-on profile (m >= m_on) by the propellant it
  // has not burnt, (T/c) integral (1 - sigma) <= (T/c) (tf - s used) since sigma_j >=
  // s |u_j| / a_j; so sigma <= s (1 + T (tf - s used) / (c m_on(tf))), and the flight is
  // possible when that is <= 1 for the s it needs: s <= s_max, the fixed point below.
  double hi = lo;
  for (int attempt = 0; attempt < 10; ++attempt) {
    double used = 0;
    const double ratio = reach_ratio(hi, used);
    if (!(ratio > 0)) return bracket;
    const double s_needed = m0 / (hi * ratio);
    const double end_mass = m0 - hi * m_problem.duration_s / c;
    double s_max = 1;
    for (int k = 0; k < 30; ++k) s_max = 1 / (1 + hi * (m_problem.duration_s - s_max * used) / (c * end_mass));
    if (s_needed <= s_max) {
      bracket[1] = hi;
      return bracket;
    }
    hi *= (s_needed / s_max) * (1 + 1e-14);
  }
  return bracket;
}

}  // namespace roeopt
