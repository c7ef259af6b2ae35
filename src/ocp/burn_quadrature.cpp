// The semi-analytic shooting map (model.md sec. 5): no ODE is integrated.
//
// With X~(tau) = Phi(tau, 0) a(tau), the state pulled back to t = 0, the dynamics
// dX/dt = A X + B u become da/dtau = Phi(0, tau) B^ u, and with the bang-bang control of
// eq. 124 (thrust thrust_scale/m~, thrust_scale = (T/m0) / (n^2 L), along the primer q = G w on burns, nothing on coasts):
//   a' = thrust_scale G^T q^ / m~,   m~' = -kappa,   lambda_m' = kappa |q| / m~^2   (burns),
//   a' = m~' = lambda_m' = 0                                              (coasts),
// with G^T = Phi(0, tau) B^ (the primer's own matrix: q = G w). Nothing on the right
// depends on a, so a(tf) is a sum of quadratures over the burn arcs; the mass is linear
// on each burn; lambda_m is a quadrature too. The sensitivities d/du follow the same
// way: on a burn, with d m~/du constant along it,
//   (da/du)'        = thrust_scale G^T (I - q^ q^T) G / (m~ |q|) [w columns] - thrust_scale G^T q^ / m~^2 dm~/du,
//   (dlambda_m/du)' = kappa q^T G / m~^2 [w columns]                 - 2 kappa |q| / m~^3 dm~/du,
// and at a switch the Leibniz terms of the moving limits, (f- - f+) dts/du with
// dts/du = -(dcS/du) / (dcS/dtau) (the same jump as the variational equations').
//
// Each burn is cut into panels of at most 1/32 revolution (the configured max step, and
// at most pi/8) integrated by 8-point Gauss-Legendre. The integrands are built from B(t)
// and Phi(0, t), trigonometric polynomials in theta of low degree times polynomials in
// t, and from 1/m~ with m~ linear and bounded away from zero, all analytic: the rule's
// error on a panel of h rad is of order (h/2)^16 / 16! times the integrand's 16th
// derivative in theta, about 1e-27 of its size at h = 0.196 for the first harmonic, and
// below rounding for the J2 plant's harmonics (those of degree k > 8 are below 1e-12
// of B). tests/burn_quadrature_test.cpp checks this against a 16-point rule and against
// the Odeint propagation.
#include <algorithm>
#include <array>
#include <cmath>

#include "core/constants.hpp"
#include "ocp/legendre_fit.hpp"
#include "ocp/shooting.hpp"
#include "ocp/shooting_detail.hpp"

namespace roeopt {
namespace {

using namespace shooting_detail;

using shooting_detail::gauss_nodes;
using shooting_detail::gauss_weights;

// The pulled-back state y = [a (6), m~, lambda_m] and, with the Jacobian, d y / du.
struct pulled_back_state {
  vec6 a = vec6::Zero();
  double mass = 1;
  double lambda_m = 0;
};
using pulled_back_sensitivities = sensitivity_matrix;  // rows [a (6), m~, lambda_m]

// The primer at the 8 nodes of one burn panel, kept so that the switch search and the
// quadrature share them.
struct burn_panel {
  double t1 = 0, t2 = 0;
  // G at the nodes: computed here (g), or a panel grid's or span panel's table of them
  // (shared_g), which outlives the panel and is read in place rather than copied.
  std::array<mat36, gauss_nodes.size()> g;
  const std::array<mat36, gauss_nodes.size()>* shared_g = nullptr;
  const mat36& g_at(std::size_t k) const { return shared_g ? (*shared_g)[k] : g[k]; }
  std::array<vec3, gauss_nodes.size()> q;
  std::array<double, gauss_nodes.size()> primer_norm;
  // On a partial piece of the thrust availability (null elsewhere: nu = 1): nu at the
  // nodes and its integral from t1 to each node and to t2 [rad], which set the mass
  // there (m~ = m~(t1) - kappa integral nu).
  const thrust_availability::piece* partial = nullptr;
  std::array<double, gauss_nodes.size()> nu{};
  std::array<double, gauss_nodes.size()> used{};
  double used_total = 0;
  double partial_start = 0;  // the partial piece's antiderivative at t1 (panel_used)
  // On a span panel (penumbra_spans): the product weights w_j, which replace the Gauss
  // weight times nu at the nodes; used and used_total are the span's.
  const std::array<double, gauss_nodes.size()>* product_weight = nullptr;
  const span_panel* span = nullptr;
  bool nu_weighted() const { return partial || product_weight; }
  // Legendre coefficients on [t1, t2] of the degree-7 interpolants of |q| / m~^2 and
  // of G^T q^ / m~ at the nodes: lambda_m and a inside the panel (the switch search,
  // the samples) without more primer evaluations. The latter only serve samples: they
  // are formed when the first sample falls in the panel (fit_a_rate).
  std::array<double, gauss_nodes.size()> lambda_rate_legendre;
  mutable std::array<vec6, gauss_nodes.size()> a_rate_legendre;
  mutable bool a_rate_fitted = false;
};

// The integrals over burns of the rates' partials in m~: d a'/dm~ = -thrust_scale G^T q^ /
// m~^2 and d lambda_m'/dm~ = -2 kappa |q| / m~^3, what a change of the mass at one time
// does to a and lambda_m later (the mass's own rate, -kappa, does not depend on it).
struct mass_partials {
  vec6 a = vec6::Zero();
  double lambda_m = 0;
};

// A prescribed switch as its time's column needs it (quadrature_structured_impl): the
// mass partials integrated before it, the change of y per second of its time, and the
// primer's norm and the mass there.
struct switch_shift {
  mass_partials before;
  Eigen::Matrix<double, base_size, 1> dy;
  double primer_norm = 0, scaled_mass = 1;
};

struct burn_quadrature {
  primer_terms terms;
  double thrust_scale;  // (T/m0) / (n^2 L)
  double kappa;         // mass-rate scale T / (c m0 n)
  // The costates among the unknowns: w's first `dimension` entries (the rest are zero).
  // The sensitivities' columns for the others are read by nothing (fill_terminal takes
  // the unknowns' columns): for a planar problem, integrate() leaves G^T P G's columns
  // 4-5 zero instead of forming them.
  int dimension = 6;
  // A planar problem (w's entries 4-5 zero) on a model whose G is decoupled
  // (planner_model::primer_planes_decoupled): q = (q0, q1, 0) exactly, and the quadrature
  // forms only the in-plane blocks (primer_at, integrate).
  bool in_plane = false;

  // q = G w at a node; in-plane, its first two entries by the sums Eigen's product forms
  // (column by column, in order) without the zero terms: the same doubles.
  vec3 primer_at(const mat36& g) const {
    if (!in_plane) return g * terms.w;
    const vec6& w = terms.w;
    return vec3(((g(0, 0) * w(0) + g(0, 1) * w(1)) + g(0, 2) * w(2)) + g(0, 3) * w(3),
                ((g(1, 0) * w(0) + g(1, 1) * w(1)) + g(1, 2) * w(2)) + g(1, 3) * w(3), 0.0);
  }

  // integral of nu from the panel's t1 to tau [rad] on a partial piece (n times the
  // piece's integral(t1 / n, tau / n), its antiderivative at t1 formed once by fit());
  // tau - t1 where nu = 1.
  double panel_used(const burn_panel& p, double tau) const {
    if (!p.partial) return tau - p.t1;
    const double a = p.t1 / terms.n, b = tau / terms.n;
    return terms.n * (b > a ? p.partial->antiderivative(b) - p.partial_start : 0.0);
  }

  // The primer at the nodes of [t1, t2], and the interpolant of lambda_m's rate, for a
  // burn that is at (t1, y).
  // On a partial piece of nu, `partial` is that piece ([t1, t2] inside it).
  // Without switch_search (a prescribed structure: no switch is searched for, no sample
  // taken) lambda_m's interpolant is not formed.
  void prepare(double t1, double t2, const pulled_back_state& y, burn_panel& p,
               const thrust_availability::piece* partial = nullptr, bool switch_search = true) const {
    const double half = 0.5 * (t2 - t1), mid = 0.5 * (t1 + t2);
    for (std::size_t k = 0; k < gauss_nodes.size(); ++k) p.g[k] = terms.primer_matrix(mid + half * gauss_nodes[k]);
    p.shared_g = nullptr;
    p.partial = partial;
    fit(t1, t2, y, p, switch_search);
  }
  // q at the nodes and the Legendre fits, from G at the nodes.
  void fit(double t1, double t2, const pulled_back_state& y, burn_panel& p, bool switch_search = true) const {
    p.t1 = t1;
    p.t2 = t2;
    const double half = 0.5 * (t2 - t1), mid = 0.5 * (t1 + t2);
    std::array<double, 8> rate;
    p.a_rate_fitted = false;
    if (p.partial) {
      p.partial_start = p.partial->antiderivative(t1 / terms.n);
      for (std::size_t k = 0; k < gauss_nodes.size(); ++k) {
        const double tau = mid + half * gauss_nodes[k];
        p.nu[k] = p.partial->value(tau / terms.n);
        p.used[k] = panel_used(p, tau);
      }
      p.used_total = panel_used(p, t2);
    }
    if (!switch_search) {
      for (std::size_t k = 0; k < gauss_nodes.size(); ++k) {
        p.q[k] = primer_at(p.g_at(k));
        p.primer_norm[k] = p.q[k].norm();
      }
      return;
    }
    for (std::size_t k = 0; k < gauss_nodes.size(); ++k) {
      const double tau = mid + half * gauss_nodes[k];
      p.q[k] = primer_at(p.g_at(k));
      p.primer_norm[k] = p.q[k].norm();
      // nu weighs the thrust (and so lambda_m's rate and the mass's) on a partial piece.
      const double nu = p.partial ? p.nu[k] : 1.0;
      const double scaled_mass = y.mass - kappa * (p.partial ? p.used[k] : tau - t1);
      rate[k] = nu * p.primer_norm[k] / (scaled_mass * scaled_mass);
    }
    const auto& t = legendre_from_nodes();
    for (std::size_t j = 0; j < 8; ++j) {
      double c = 0;
      for (std::size_t k = 0; k < 8; ++k) c += t[j][k] * rate[k];
      p.lambda_rate_legendre[j] = c;
    }
  }
  // The interpolant of G^T q^ / m~ (nu G^T q^ / m~ on a partial piece) of a panel that
  // fit() has prepared, for a burn that is at (t1, y).
  void fit_a_rate(const pulled_back_state& y, const burn_panel& p) const {
    if (p.a_rate_fitted) return;
    const double half = 0.5 * (p.t2 - p.t1), mid = 0.5 * (p.t1 + p.t2);
    std::array<vec6, 8> a_rate;
    for (std::size_t k = 0; k < gauss_nodes.size(); ++k) {
      const double tau = mid + half * gauss_nodes[k];
      const double nu = p.partial ? p.nu[k] : 1.0;
      const double scaled_mass = y.mass - kappa * (p.partial ? p.used[k] : tau - p.t1);
      if (!(p.primer_norm[k] > 0))
        a_rate[k] = vec6::Zero();
      else if (p.partial)
        a_rate[k] = p.g_at(k).transpose() * (p.q[k] * (nu / (p.primer_norm[k] * scaled_mass)));
      else
        a_rate[k] = p.g_at(k).transpose() * (p.q[k] / (p.primer_norm[k] * scaled_mass));
    }
    const auto& t = legendre_from_nodes();
    for (std::size_t j = 0; j < 8; ++j) {
      vec6 ca = vec6::Zero();
      for (std::size_t k = 0; k < 8; ++k) ca += t[j][k] * a_rate[k];
      p.a_rate_legendre[j] = ca;
    }
    p.a_rate_fitted = true;
  }

  // The same with G at the nodes taken from a panel_grid (a whole panel).
  void prepare(const std::array<mat36, 8>& g, double t1, double t2, const pulled_back_state& y, burn_panel& p,
               const thrust_availability::piece* partial = nullptr, bool switch_search = true) const {
    p.shared_g = &g;
    p.partial = partial;
    fit(t1, t2, y, p, switch_search);
  }

  // The burn from t1 to t2 (t2 >= t1), from the state at t1: a, m~ and lambda_m at t2,
  // and, with d, their sensitivities (without the Leibniz terms of t1 and t2, which are
  // the switches' jumps); with `mass`, the integrals of d a'/dm~ and d lambda_m'/dm~
  // over the burn are added to it.
  void integrate(double t1, double t2, pulled_back_state& y, pulled_back_sensitivities* d,
                 const thrust_availability::piece* partial = nullptr, mass_partials* mass = nullptr) const {
    burn_panel p;
    prepare(t1, t2, y, p, partial);
    integrate(p, y, d, mass);
  }
  void integrate(const burn_panel& p, pulled_back_state& y, pulled_back_sensitivities* d,
                 mass_partials* mass = nullptr) const {
    const double half = 0.5 * (p.t2 - p.t1), mid = 0.5 * (p.t1 + p.t2);
    const double m1 = y.mass;
    vec6 a_rate = vec6::Zero();
    double lambda_rate = 0;
    // The integral of thrust_scale G^T P G / (m~ |q|), P = I - q^ q^T.
    mat6 a_by_w = mat6::Zero();
    vec6 a_by_mass = vec6::Zero();    // integral of -thrust_scale G^T q^ / m~^2
    vec6 lambda_by_w = vec6::Zero();  // integral of kappa G^T q^ / m~^2
    double lambda_by_mass = 0;        // integral of -2 kappa |q| / m~^3
    for (std::size_t k = 0; k < gauss_nodes.size(); ++k) {
      const double tau = mid + half * gauss_nodes[k];
      const double node_weight = half * gauss_weights[k];
      const double scaled_mass = m1 - kappa * (p.nu_weighted() ? p.used[k] : tau - p.t1);
      // nu at the node: the thrust is nu T_max on a partial piece of the availability;
      // on a span panel, the product weight (integral nu l_k).
      const double weight = p.product_weight ? (*p.product_weight)[k] : p.partial ? p.nu[k] * node_weight : node_weight;
      const mat36& g = p.g_at(k);
      const double primer_norm = p.primer_norm[k];
      if (!(primer_norm > 0)) continue;  // no direction: no thrust (a burn needs |q| > m~ lambda_m > 0)
      // lambda_m's rate and its mass partial, the same for both kernels.
      lambda_rate += weight * kappa * primer_norm / (scaled_mass * scaled_mass);
      if (d) lambda_by_mass -= 2.0 * weight * kappa * primer_norm / (scaled_mass * scaled_mass * scaled_mass);
      if (in_plane) {
        // The planar problem on a decoupled G: q = (q0, q1, 0) exactly (w4 = w5 = 0), so
        // q^'s third entry, v's entries 4-5, the rows 4-5 of (P G)^T and its third column
        // in rows 0-3 are exact zeros. The in-plane kernel forms the rest by the same
        // sums as below with those zero terms left out: the same doubles (a zero term
        // changes no rounded sum), rows and columns 4-5 of the sums left zero.
        const double u0 = p.q[k](0) / primer_norm, u1 = p.q[k](1) / primer_norm;
        std::array<double, 4> v{};
        for (int j = 0; j < 4; ++j) v[j] = g(0, j) * u0 + g(1, j) * u1;
        const double rate_scale = weight * thrust_scale / scaled_mass;
        for (int j = 0; j < 4; ++j) a_rate(j) += rate_scale * v[j];
        if (d) {
          const double c = weight * thrust_scale / (scaled_mass * primer_norm);
          std::array<double, 4> pg0{}, pg1{};  // (P G)^T's columns 0 and 1, rows 0-3
          for (int j = 0; j < 4; ++j) pg0[j] = g(0, j) - v[j] * u0, pg1[j] = g(1, j) - v[j] * u1;
          for (int j = 0; j < 4; ++j) {
            const double c0 = c * pg0[j], c1 = c * pg1[j];
            for (int i = j; i < 4; ++i) a_by_w(i, j) += pg0[i] * c0 + pg1[i] * c1;
          }
          const double mass_scale = weight * thrust_scale / (scaled_mass * scaled_mass);
          const double lambda_scale = weight * kappa / (scaled_mass * scaled_mass);
          for (int j = 0; j < 4; ++j) a_by_mass(j) -= mass_scale * v[j], lambda_by_w(j) += lambda_scale * v[j];
        }
        continue;
      }
      const vec3 unit = p.q[k] / primer_norm;
      const vec6 v = g.transpose() * unit;  // G^T q^
      a_rate += (weight * thrust_scale / scaled_mass) * v;
      if (d) {
        // G^T P G = (P G)^T (P G) (P is a projector), P G = G - q^ v^T: the sum of
        // three outer products, without G^T G - v v^T's cancellation where G's columns
        // lie along q^.
        const double c = weight * thrust_scale / (scaled_mass * primer_norm);
        const mat63 pg = g.transpose() - v * unit.transpose();  // (P G)^T
        const mat63 cpg = c * pg;
        // Its lower triangle, in pairs of rows (columns 0-1 whole, 2-3 from row 2, 4-5
        // from row 4), mirrored after the nodes.
        for (int j = 0; j < 2; ++j)
          a_by_w.col(j) += pg.col(0) * cpg(j, 0) + pg.col(1) * cpg(j, 1) + pg.col(2) * cpg(j, 2);
        for (int j = 2; j < 4; ++j)
          a_by_w.col(j).tail<4>() +=
              pg.col(0).tail<4>() * cpg(j, 0) + pg.col(1).tail<4>() * cpg(j, 1) + pg.col(2).tail<4>() * cpg(j, 2);
        if (dimension == 6)
          for (int j = 4; j < 6; ++j)
            a_by_w.col(j).tail<2>() +=
                pg.col(0).tail<2>() * cpg(j, 0) + pg.col(1).tail<2>() * cpg(j, 1) + pg.col(2).tail<2>() * cpg(j, 2);
        a_by_mass -= (weight * thrust_scale / (scaled_mass * scaled_mass)) * v;
        lambda_by_w += (weight * kappa / (scaled_mass * scaled_mass)) * v;
      }
    }
    if (d) {
      // In-plane, the kernel left rows and columns 4-5 zero.
      const int formed = in_plane ? 4 : 6;
      for (int j = 1; j < formed; ++j)
        for (int i = 0; i < j; ++i) a_by_w(i, j) = a_by_w(j, i);
      if (dimension < 6 && !in_plane) a_by_w.rightCols(6 - dimension).setZero();
    }
    y.a += a_rate;
    y.lambda_m += lambda_rate;
    y.mass = p.span ? p.span->mass_at_end(m1, kappa) : m1 - kappa * (p.nu_weighted() ? p.used_total : p.t2 - p.t1);
    if (d && mass) {
      mass->a += a_by_mass;
      mass->lambda_m += lambda_by_mass;
    }
    if (d) {
      auto& s = *d;
      const row7 mass_row = s.row(idx_mass);  // constant along the burn
      // Zero where the switch times are prescribed (m~ does not depend on u): its terms
      // are then exact zeros, as are the in-plane sums' rows and columns 4-5, and adding
      // them changes nothing.
      const bool mass_moves = (mass_row.array() != 0).any();
      if (in_plane) {
        s.topLeftCorner<4, 4>() += a_by_w.topLeftCorner<4, 4>();
        if (mass_moves) s.topRows<4>() += a_by_mass.head<4>() * mass_row;
        s.row(idx_lambda_m).head<4>() += lambda_by_w.head<4>().transpose();
      } else {
        s.topLeftCorner<6, 6>() += a_by_w;
        if (mass_moves) s.topRows<6>() += a_by_mass * mass_row;
        s.row(idx_lambda_m).head<6>() += lambda_by_w.transpose();
      }
      if (mass_moves) s.row(idx_lambda_m) += lambda_by_mass * mass_row;
    }
  }

  // c S and m~ at tau from |q(tau)|, on the arc that is at (t1, y); on a burn lambda_m
  // comes from the panel's interpolant. Its error, about (h/2)^8/8! of the rate's 8th
  // derivative (2e-13 of it at h = 0.196), enters S multiplied by kappa h (the
  // propellant fraction of the panel, below 1e-3), far below S's resolution.
  // The state at tau inside the panel from the interpolants, for the samples: their
  // error is of the same order, ~2e-13 of the panel's increments.
  pulled_back_state state_at(const pulled_back_state& y, const burn_panel& p, double tau) const {
    const double half = 0.5 * (p.t2 - p.t1);
    pulled_back_state out = y;
    if (!(half > 0)) return out;
    fit_a_rate(y, p);
    const double x = std::clamp((tau - p.t1) / half - 1.0, -1.0, 1.0);
    out.a += (thrust_scale * half) * legendre_integral(p.a_rate_legendre, x);
    out.lambda_m += kappa * half * legendre_integral(p.lambda_rate_legendre, x);
    out.mass = y.mass - kappa * panel_used(p, tau);
    return out;
  }

  switching_value switching_at(const pulled_back_state& y, bool on, const burn_panel& p, double tau,
                               double primer_norm) const {
    if (!on) return {primer_norm / y.mass - y.lambda_m, y.mass};
    const double scaled_mass = y.mass - kappa * panel_used(p, tau);
    const double half = 0.5 * (p.t2 - p.t1);
    const double x = half > 0 ? std::clamp((tau - p.t1) / half - 1.0, -1.0, 1.0) : -1.0;
    const double lambda_m = y.lambda_m + kappa * half * legendre_integral(p.lambda_rate_legendre, x);
    return {primer_norm / scaled_mass - lambda_m, scaled_mass};
  }

  // The Leibniz terms of a switch at tau: d y/du += (f- - f+) dts/du, f the right-hand
  // side of the arc before (-) and after (+), dts/du = -(dcS/du) / (dcS/dtau); with nu
  // the availability there (the burn's f is nu times the full thrust's).
  void jump(double tau, const pulled_back_state& y, bool on_before, pulled_back_sensitivities& d,
            double nu = 1.0) const {
    const mat36 g = terms.primer_matrix(tau);
    const vec3 q = g * terms.w;
    const double primer_norm = q.norm();
    const double scaled_mass = y.mass;
    const double rate = terms.switching_rate(tau, scaled_mass);
    if (!(primer_norm > 0) || rate == 0) return;
    const vec3 unit = q / primer_norm;
    const row7 dts_du =
        -primer_terms::switching_gradient(d.row(idx_mass), d.row(idx_lambda_m), g, unit, primer_norm, scaled_mass) /
        rate;
    Eigen::Matrix<double, base_size, 1> burn_rate;  // f on a burn; f = 0 on a coast
    burn_rate.head<6>() = (thrust_scale / scaled_mass) * (g.transpose() * unit);
    burn_rate(idx_mass) = -kappa;
    burn_rate(idx_lambda_m) = kappa * primer_norm / (scaled_mass * scaled_mass);
    d += ((on_before ? 1.0 : -1.0) * nu) * burn_rate * dts_du;
  }

  // A burn across the span panel s, from the state y at s.t1: G from s, the product
  // weights of the whole panel; and lambda_m's rate |q| / m~^2 at the nodes (rate).
  void prepare_span(const span_panel& s, const pulled_back_state& y, burn_panel& p,
                    std::array<double, gauss_nodes.size()>& rate) const {
    p.t1 = s.t1;
    p.t2 = s.t2;
    p.shared_g = &s.nodes;
    p.partial = nullptr;
    p.product_weight = &s.weights[3];
    p.span = &s;
    p.used = s.used;
    p.used_total = s.used_to[3];
    for (std::size_t k = 0; k < gauss_nodes.size(); ++k) {
      p.q[k] = primer_at(p.g_at(k));
      p.primer_norm[k] = p.q[k].norm();
      const double scaled_mass = y.mass - kappa * p.used[k];
      rate[k] = p.primer_norm[k] / (scaled_mass * scaled_mass);
    }
  }
  // c S and m~ at the span panel's quarter point tau (its checks' times) on a burn that
  // is at (s.t1, y): lambda_m = lambda_m(t1) + kappa sum_j W_j rate_j, W the product
  // weights up to there. Elsewhere NaN: the switch search then gives up on the span
  // panel and the per-piece quadrature takes it (a switch may be near).
  switching_value span_switching_at(const span_panel& s, const pulled_back_state& y,
                                    const std::array<double, gauss_nodes.size()>& rate, double tau,
                                    double primer_norm) const {
    if (tau == s.t1) return {primer_norm / y.mass - y.lambda_m, y.mass};
    for (std::size_t q = 0; q < 4; ++q) {
      if (tau != s.checks[q + 1].tau) continue;
      double lambda_rate = 0;
      for (std::size_t k = 0; k < gauss_nodes.size(); ++k) lambda_rate += s.weights[q][k] * rate[k];
      const double scaled_mass = q == 3 ? s.mass_at_end(y.mass, kappa) : y.mass - kappa * s.used_to[q];
      return {primer_norm / scaled_mass - (y.lambda_m + kappa * lambda_rate), scaled_mass};
    }
    return {std::numeric_limits<double>::quiet_NaN(), y.mass};
  }
};

// The residual and Jacobian from the state pulled back to t = 0 at tf: X~(tf) =
// Phi(tf, 0) a(tf), and so for the rows of a in the sensitivities.
void fill_pulled_back_terminal(const planner_model& model, const transfer_problem& problem, double length,
                               const pulled_back_state& y, const pulled_back_sensitivities* d,
                               shooting_evaluation& out) {
  const mat6 phi_f = model.transition(problem.duration_s, 0.0);
  if (!d) {
    fill_terminal(phi_f * y.a, y.mass, y.lambda_m, nullptr, problem, length, out);
    return;
  }
  sensitivity_matrix terminal = *d;
  terminal.topRows<6>() = phi_f * d->topRows<6>();
  fill_terminal(phi_f * y.a, y.mass, y.lambda_m, &terminal, problem, length, out);
}

// The quadrature of the unknowns u = [w (dimension entries), lambda_m0].
burn_quadrature make_burn_quadrature(const planner_model& model, double thrust_scale, double kappa,
                                     const vecx& unknowns, int dimension) {
  burn_quadrature bq{{&model, model.mean_motion(), vec6::Zero()}, thrust_scale, kappa, dimension};
  bq.terms.w.head(dimension) = unknowns.head(dimension);
  bq.in_plane = dimension == 4 && model.primer_planes_decoupled();
  return bq;
}

// The state at t = 0: a = X0 / L, m~ = 1, lambda_m0; and d y / du, with only
// d lambda_m(0) / d lambda_m0 = 1.
pulled_back_state initial_pulled_back(const transfer_problem& problem, double length, double lambda_m0) {
  pulled_back_state y;
  y.a = problem.roe_initial_m / length;
  y.lambda_m = lambda_m0;
  return y;
}
pulled_back_sensitivities initial_sensitivities() {
  pulled_back_sensitivities d = pulled_back_sensitivities::Zero();
  d(idx_lambda_m, 6) = 1.0;
  return d;
}

// The panel length: the configured max step, and at most pi/8 rad so that the 8-point
// rule stays at rounding level whatever max_step_fraction is set to (see the top), and
// at most the model's own limit (an eccentric chief's B varies fast near perigee:
// planner_model::quadrature_panel_limit).
double panel_length(const integration_settings& settings, const planner_model& model) {
  return std::min(settings.max_step_rad, model.longest_gauss_panel_rad());
}

// The thrust at t = 0: as prescribed, else on if S > 0 there, or if S = 0 and S is growing.
bool thrust_on_at_start(const burn_quadrature& bq, double lambda_m0, const burn_structure* prescribed) {
  if (prescribed) return prescribed->on_at_start;
  const double s0 = bq.terms.primer(0.0).norm() - lambda_m0;  // m~ = 1
  return s0 > 0 || (s0 == 0 && bq.terms.switching_rate(0.0, 1.0) > 0);
}

// The requested samples of evaluate().
class quadrature_samples : public sample_sink {
 public:
  quadrature_samples(const burn_quadrature& bq, const planner_model& model, const transfer_problem& problem,
                     double length, const std::vector<double>& sample_times_s,
                     const shooting_problem::sample_observer& observer, shooting_evaluation& out)
      : sample_sink(sample_times_s, observer, out), m_bq(bq), m_model(model), m_problem(problem), m_length(length) {}

  // Samples in [tau, until] (until excluded unless inclusive), on the arc that is at
  // (tau, y) with the thrust `on`: a, m~ and lambda_m there by the quadrature from tau.
  // `on` says whether the thrust is on (S > 0 and nu > 0), s_positive whether S > 0.
  void emit(double tau, double until, bool inclusive, bool on, const pulled_back_state& y,
            const burn_panel& panel_nodes, bool s_positive) {
    const double n = m_model.mean_motion();
    while (pending()) {
      const double tau_s = std::max(next_time_s() * n, 0.0);
      if (tau_s > until || (!inclusive && tau_s == until)) break;
      const pulled_back_state ys = on && tau_s > tau ? m_bq.state_at(y, panel_nodes, tau_s) : y;
      propagated_sample ps;
      ps.t_s = next_time_s();
      ps.roe_m = m_model.transition(tau_s / n, 0.0) * ys.a * m_length;
      ps.mass_kg = ys.mass * m_problem.mass_kg;
      ps.lambda_m = ys.lambda_m;
      ps.thrust_on = on;
      if (m_problem.thrust_restricted()) {
        ps.availability = m_problem.availability->at(ps.t_s);
        ps.thrust_on = s_positive && ps.availability > 0;
      }
      set_primer(ps, m_bq.terms.primer(tau_s), m_problem);
      take(ps);
    }
  }

 private:
  const burn_quadrature& m_bq;
  const planner_model& m_model;
  const transfer_problem& m_problem;
  double m_length;
};

// The next piece of evaluate()'s propagation, from tau in panel k: to the panel's end,
// or to where the burn's mass would reach min_scaled_mass; on a burn, with the primer at
// its nodes.
struct panel_piece {
  double t1 = 0;                                             // its end
  bool exhausts = false;                                     // the burn's mass reaches min_scaled_mass at t1
  bool whole = false;                                        // the whole panel k: G from the grid
  bool panel_end = false;                                    // t1 is panel k's end (else an edge of nu cuts the panel)
  bool thrusting = false;                                    // S > 0 and nu > 0 on it
  const thrust_availability::piece* availability = nullptr;  // nu's piece (null: nu = 1)
  burn_panel nodes;
};
// `on`: S > 0 at tau. Pieces end at the panels' ends and at nu's edges.
panel_piece next_piece(const burn_quadrature& bq, const panel_grid& grid, const availability_view& nu, std::size_t k,
                       double tau, bool on, const pulled_back_state& y) {
  panel_piece piece;
  piece.t1 = grid.bounds[k + 1];
  piece.panel_end = true;
  if (nu.active()) {
    const double edge = nu.next_edge(tau);
    if (edge < piece.t1) {
      piece.t1 = edge;
      piece.panel_end = false;
    }
    piece.availability = nu.piece_from(tau);
    if (piece.availability->kind == thrust_availability::level::none) on = false;  // S > 0, no thrust
  }
  piece.thrusting = on;
  const thrust_availability::piece* partial =
      piece.availability && piece.availability->kind == thrust_availability::level::partial ? piece.availability
                                                                                            : nullptr;
  // A burn cannot run past the time its mass would reach min_scaled_mass: the panel
  // ends there, and if the burn does not end before, the evaluation fails.
  // (With nu <= 1 the full rate is an upper bound on the propellant used.)
  if (on && y.mass - bq.kappa * (piece.t1 - tau) <= min_scaled_mass) {
    piece.t1 = tau + (y.mass - min_scaled_mass) / bq.kappa;
    piece.exhausts = true;
    piece.panel_end = false;
  }
  // A whole panel takes G from the grid; the rest of a panel after a switch, fresh.
  piece.whole = tau == grid.bounds[k] && piece.t1 == grid.bounds[k + 1] && !piece.exhausts;
  if (on) {
    if (piece.whole)
      bq.prepare(grid.nodes[k], tau, piece.t1, y, piece.nodes, partial);
    else
      bq.prepare(tau, piece.t1, y, piece.nodes, partial);
  }
  return piece;
}

}  // namespace

shooting_evaluation shooting_problem::evaluate(const vecx& unknowns, bool with_jacobian,
                                               const std::vector<double>& sample_times_s,
                                               const sample_observer& observer,
                                               const burn_structure* prescribed) const {
  return with_jacobian ? quadrature_impl<true>(unknowns, sample_times_s, observer, prescribed)
                       : quadrature_impl<false>(unknowns, sample_times_s, observer, prescribed);
}

template <bool with_jacobian>
shooting_evaluation shooting_problem::quadrature_impl(const vecx& unknowns, const std::vector<double>& sample_times_s,
                                                      const sample_observer& observer,
                                                      const burn_structure* prescribed) const {
  shooting_evaluation out;
  const int nd = m_problem.dimension;
  if (!finite_unknowns(unknowns, nd, out.error)) return out;
  if (prescribed && !switch_times_inside(prescribed->switch_times_s, m_problem.duration_s, out.error)) return out;
  const double n = m_model->mean_motion();
  const double length = m_length_scale_m;
  const burn_quadrature bq = make_burn_quadrature(*m_model, m_thrust_scale, m_mass_rate_scale, unknowns, nd);
  const integration_settings::injected_fault& fault = m_settings.fault;  // none outside the mutation tests
  pulled_back_state y = initial_pulled_back(m_problem, length, unknowns(nd) + fault.lambda_m0_offset);
  pulled_back_sensitivities d = initial_sensitivities();

  bool on = thrust_on_at_start(bq, y.lambda_m, prescribed);
  std::size_t next_prescribed = 0;  // the next switch of `prescribed`
  out.thrust_on_at_start = on;

  quadrature_samples samples(bq, *m_model, m_problem, length, sample_times_s, observer, out);

  const double tau_f = m_tau_final;
  const availability_view& nu = *m_availability;
  // Cut at nu's edges: a piece between two edges is a whole panel, its G tabulated.
  const auto grid = make_panel_grid(*m_model, m_problem, tau_f, panel_length(m_settings, *m_model), nu.edges_tau);
  // A penumbra's run of partial pieces as one panel where no switch, sample, prescribed
  // switch or mass limit falls inside it (model.md sec. 5, "Penumbrae", eq. P1).
  const auto spans = m_settings.penumbra_product_quadrature ? make_penumbra_spans(*m_model, nu, grid) : nullptr;
  double tau = 0, tau_arc_start = 0, burn_start_s = on ? 0.0 : -1.0;
  std::size_t k = 0;  // the panel tau is in
  // The fault drop_burn (mutation tests only): the search follows S through that burn
  // (searching as on a burn) while the map coasts, and records neither of its switches.
  int burns_started = 0;
  bool dropping = false;
  while (tau < tau_f) {
    if (const span_panel* span = spans && !dropping ? spans->at(k, tau) : nullptr) {
      const bool switch_prescribed = prescribed && next_prescribed < prescribed->switch_times_s.size() &&
                                     n * prescribed->switch_times_s[next_prescribed] <= span->t2;
      const bool sample_inside = samples.pending() && std::max(samples.next_time_s() * n, 0.0) <= span->t2;
      const bool exhausts = on && y.mass - bq.kappa * (span->t2 - tau) <= min_scaled_mass;
      if (!(switch_prescribed || sample_inside || exhausts)) {
        burn_panel span_nodes;
        std::array<double, gauss_nodes.size()> lambda_rate{};
        if (on) bq.prepare_span(*span, y, span_nodes, lambda_rate);
        const double root = prescribed ? -1.0
                                       : locate_switch(
                                             bq.terms, tau, span->t2, tau_arc_start, on,
                                             [&](double s, double primer_norm) {
                                               return on ? bq.span_switching_at(*span, y, lambda_rate, s, primer_norm)
                                                         : switching_value{primer_norm / y.mass - y.lambda_m, y.mass};
                                             },
                                             &span->checks);
        if (root == -1.0) {  // no switch: not a root, nor NaN (a point the span has no weights for)
          if (on) bq.integrate(span_nodes, y, with_jacobian ? &d : nullptr);
          if (!(y.a.allFinite() && std::isfinite(y.lambda_m))) {
            out.error = "non-finite state on a burn (overflowing costates)";
            return out;
          }
          tau = span->t2;
          k = span->fine_end;
          continue;
        }
      }
    }
    const panel_piece piece = next_piece(bq, *grid, nu, k, tau, on, y);
    const burn_panel& panel_nodes = piece.nodes;
    const bool thrusting = piece.thrusting;  // on, and nu > 0 here
    double root = -1;
    if (prescribed) {
      const auto& times = prescribed->switch_times_s;
      if (next_prescribed < times.size() && n * times[next_prescribed] <= piece.t1) root = n * times[next_prescribed++];
    } else {
      root = locate_switch(
          bq.terms, tau, piece.t1, tau_arc_start, on || dropping,
          [&](double s, double primer_norm) { return bq.switching_at(y, thrusting, panel_nodes, s, primer_norm); },
          piece.whole ? &grid->checks[k] : nullptr);
      if (root >= 0 && out.switch_times_s.empty() && fault.first_switch_shift_s != 0) {
        const double shifted = root + n * fault.first_switch_shift_s;
        root = shifted > tau && shifted < piece.t1 ? shifted : 0.5 * (root + (shifted > root ? piece.t1 : tau));
      }
    }
    if (std::isnan(root)) {
      out.error = non_finite_switching;
      return out;
    }
    if (root >= 0 && !prescribed && !on && (dropping || burns_started++ == fault.drop_burn)) {
      // The dropped burn's start (or end): coast on through it, the search's side flipped.
      samples.emit(tau, root, false, false, y, panel_nodes, false);
      dropping = !dropping;
      tau = tau_arc_start = root;
      continue;
    }
    if (root < 0 && piece.exhausts) {
      out.error = mass_exhausted;
      return out;
    }
    const double end = root >= 0 ? root : piece.t1;
    samples.emit(tau, end, root < 0, thrusting, y, panel_nodes, on);
    if (thrusting) {
      if (root < 0)
        bq.integrate(panel_nodes, y, with_jacobian ? &d : nullptr);  // the search's nodes
      else
        bq.integrate(tau, end, y, with_jacobian ? &d : nullptr, panel_nodes.partial);
    }
    if (!(y.a.allFinite() && std::isfinite(y.lambda_m))) {
      out.error = "non-finite state on a burn (overflowing costates)";
      return out;
    }
    tau = end;
    if (root < 0) {
      if (piece.panel_end) ++k;  // else an edge of nu (an exhausting burn failed above)
      continue;
    }
    // A root of S is a switch whose time depends on the unknowns; nu's edges are not.
    // The burn's side of the jump carries nu there (none when nu = 0 on this piece).
    if constexpr (with_jacobian)
      if (!prescribed) {
        const double nu_root = piece.availability ? piece.availability->value(root / n) : 1.0;
        if (nu_root > 0) bq.jump(root, y, on, d, nu_root);
      }
    const double t_switch_s = prescribed ? prescribed->switch_times_s[next_prescribed - 1] : root / n;
    if (!record_switch(t_switch_s, on, burn_start_s, out)) return out;
    tau_arc_start = root;
  }
  samples.emit(tau, tau_f, true, on, y, burn_panel{}, on);  // any sample at tf itself (coast state)
  if (on) out.burn_time_s += m_problem.duration_s - burn_start_s;
  if (nu.active())
    out.burn_time_s = nu.clipped_burn_time(out.thrust_on_at_start, out.switch_times_s, m_problem.duration_s);

  fill_pulled_back_terminal(*m_model, m_problem, length, y, with_jacobian ? &d : nullptr, out);
  return out;
}

structured_evaluation shooting_problem::evaluate_structured(const vecx& unknowns, bool on_at_start,
                                                            const std::vector<double>& switch_times_s,
                                                            bool with_jacobian) const {
  return with_jacobian ? quadrature_structured_impl<true>(unknowns, on_at_start, switch_times_s)
                       : quadrature_structured_impl<false>(unknowns, on_at_start, switch_times_s);
}

template <bool with_jacobian>
structured_evaluation shooting_problem::quadrature_structured_impl(const vecx& unknowns, bool on_at_start,
                                                                   const std::vector<double>& switch_times_s) const {
  structured_evaluation out;
  shooting_evaluation& term = out.terminal;
  const int nd = m_problem.dimension;
  if (!start_structured(unknowns, nd, m_problem.duration_s, on_at_start, switch_times_s, with_jacobian, out))
    return out;
  const double n = m_model->mean_motion();
  const burn_quadrature bq = make_burn_quadrature(*m_model, m_thrust_scale, m_mass_rate_scale, unknowns, nd);
  pulled_back_state y = initial_pulled_back(m_problem, m_length_scale_m, unknowns(nd));
  // With the switch times fixed, m~ does not depend on u: d m~/du stays zero and there
  // are no Leibniz terms.
  pulled_back_sensitivities d = initial_sensitivities();
  bool on = on_at_start;
  const std::size_t k = switch_times_s.size();
  const auto grid =
      make_panel_grid(*m_model, m_problem, m_tau_final, panel_length(m_settings, *m_model), m_availability->edges_tau);
  const auto spans =
      m_settings.penumbra_product_quadrature ? make_penumbra_spans(*m_model, *m_availability, grid) : nullptr;
  // For the switch-time columns: the mass partials integrated so far, and each switch's
  // shift (its change of y: n nu f there, + where a burn ends, - where one starts).
  mass_partials mass_so_far;
  std::vector<switch_shift> shifts;
  mass_partials* const mass_sink = with_jacobian ? &mass_so_far : nullptr;
  double tau = 0, burn_start_s = 0;
  for (std::size_t arc = 0; arc <= k; ++arc) {
    const double tau_end = arc < k ? n * switch_times_s[arc] : m_tau_final;
    if (on) {
      if (y.mass - bq.kappa * (tau_end - tau) <= min_scaled_mass) {
        term.error = mass_exhausted;
        return out;
      }
      // The burn cut at the panels of evaluate()'s grid (which are cut at nu's edges): a
      // whole panel takes G at its nodes from the grid, the pieces at the burn's ends
      // compute it.
      const std::vector<double>& bounds = grid->bounds;
      std::size_t p = static_cast<std::size_t>(std::upper_bound(bounds.begin(), bounds.end(), tau) - bounds.begin());
      p = std::clamp<std::size_t>(p, 1, grid->panels()) - 1;
      for (double t = tau; t < tau_end;) {
        // A penumbra's run inside the burn: one panel of product weights (model.md
        // sec. 5, eq. P1), its mass partials with the same weights.
        if (const span_panel* span = spans ? spans->at(p, t) : nullptr; span && span->t2 <= tau_end) {
          burn_panel nodes;
          std::array<double, gauss_nodes.size()> lambda_rate{};
          bq.prepare_span(*span, y, nodes, lambda_rate);
          bq.integrate(nodes, y, with_jacobian ? &d : nullptr, mass_sink);
          t = span->t2;
          p = std::min(span->fine_end, grid->panels() - 1);
          continue;
        }
        const double next = std::min(bounds[p + 1], tau_end);
        const thrust_availability::piece* piece = m_availability->piece_from(t);
        if (!piece || piece->kind != thrust_availability::level::none) {
          const thrust_availability::piece* partial =
              piece && piece->kind == thrust_availability::level::partial ? piece : nullptr;
          burn_panel nodes;
          if (t == bounds[p] && next == bounds[p + 1])
            bq.prepare(grid->nodes[p], t, next, y, nodes, partial, false);
          else
            bq.prepare(t, next, y, nodes, partial, false);
          bq.integrate(nodes, y, with_jacobian ? &d : nullptr, mass_sink);
        }
        t = next;
        if (next == bounds[p + 1] && p + 1 < grid->panels()) ++p;
      }
    }
    tau = tau_end;
    if (arc == k) break;
    const double scaled_mass = y.mass;
    const mat36 g = bq.terms.primer_matrix(tau);
    const vec3 q = g * bq.terms.w;
    const double primer_norm = q.norm();
    out.switching.push_back(primer_norm / scaled_mass - y.lambda_m);
    out.switching_rate.push_back(n * bq.terms.switching_rate(tau, scaled_mass));
    if constexpr (with_jacobian) {
      const vec3 unit = primer_norm > 0 ? vec3(q / primer_norm) : vec3::Zero();
      const row7 ds =
          primer_terms::switching_gradient(d.row(idx_mass), d.row(idx_lambda_m), g, unit, primer_norm, scaled_mass);
      for (int c = 0; c <= nd; ++c) out.switching_jacobian(static_cast<Eigen::Index>(arc), c) = ds(c < nd ? c : 6);
      // The burn's right-hand side at the switch (bq.jump's burn_rate), nu times it on
      // nu's piece after the switch (the forward side: where a later switch burns or
      // stops burning); none where nu = 0 there.
      const thrust_availability::piece* piece = m_availability->piece_from(tau);
      const double nu = !piece ? 1.0 : piece->kind == thrust_availability::level::none ? 0.0 : piece->value(tau / n);
      switch_shift shift;
      shift.before = mass_so_far;
      shift.primer_norm = primer_norm;
      shift.scaled_mass = scaled_mass;
      shift.dy.head<6>() = (bq.thrust_scale / scaled_mass) * (g.transpose() * unit);
      shift.dy(idx_mass) = -bq.kappa;
      shift.dy(idx_lambda_m) = bq.kappa * primer_norm / (scaled_mass * scaled_mass);
      shift.dy *= (on ? 1.0 : -1.0) * nu * n;
      shifts.push_back(shift);
    }
    toggle_thrust(switch_times_s[arc], on, burn_start_s, term.burn_time_s);
  }
  if (on) term.burn_time_s += m_problem.duration_s - burn_start_s;
  if (m_availability->active())
    term.burn_time_s = m_availability->clipped_burn_time(on_at_start, switch_times_s, m_problem.duration_s);
  term.switch_times_s = switch_times_s;
  fill_pulled_back_terminal(*m_model, m_problem, m_length_scale_m, y, with_jacobian ? &d : nullptr, term);
  if constexpr (with_jacobian) {
    // Moving t_i changes y there by dy; the mass change dm~ then changes a and lambda_m
    // by dm~ times the mass partials integrated from t_i on (to tf, or to a later switch
    // t_j, where c S = |q| / m~ - lambda_m changes by -|q| dm~ / m~^2 - dlambda_m).
    const auto ki = static_cast<Eigen::Index>(k);
    out.terminal_time_jacobian = matx::Zero(nd + 1, ki);
    out.switching_time_jacobian = matx::Zero(ki, ki);
    if (term.ok) {
      const mat6 phi_f = m_model->transition(m_problem.duration_s, 0.0);
      for (std::size_t i = 0; i < k; ++i) {
        const switch_shift& si = shifts[i];
        const double dm = si.dy(idx_mass);
        const vec6 da = si.dy.head<6>() + dm * (mass_so_far.a - si.before.a);
        const double dlambda = si.dy(idx_lambda_m) + dm * (mass_so_far.lambda_m - si.before.lambda_m);
        const auto col = static_cast<Eigen::Index>(i);
        out.terminal_time_jacobian.col(col).head(nd) = (m_length_scale_m * (phi_f * da)).head(nd);
        out.terminal_time_jacobian(nd, col) = dlambda;
        out.switching_time_jacobian(col, col) = out.switching_rate[i];
        for (std::size_t j = i + 1; j < k; ++j) {
          const switch_shift& sj = shifts[j];
          const double dlambda_j = si.dy(idx_lambda_m) + dm * (sj.before.lambda_m - si.before.lambda_m);
          out.switching_time_jacobian(static_cast<Eigen::Index>(j), col) =
              -sj.primer_norm * dm / (sj.scaled_mass * sj.scaled_mass) - dlambda_j;
        }
      }
    }
  }
  return out;
}

}  // namespace roeopt
