#pragma once
// What the two propagations of the shooting map share (ocp/shooting.cpp, the Odeint
// integration of the state, mass and variational equations; ocp/burn_quadrature.cpp,
// the semi-analytic quadratures over the burn arcs): the primer and switching-function
// terms, the location of a switch inside an interval, the packing of the terminal state
// and the mass guard. Internal to the ocp layer.
//
// Everything is non-dimensional: tau = n t, X~ = X / L, m~ = m / m0, and the primer
// over (m0 / c) is q(tau) = G(tau) w with G = n B(t)^T Phi(0, t)^T (3 x 6, eq. 121),
// w the scaled ROE costates (shooting.hpp).
#include <algorithm>
#include <array>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "core/gauss_legendre.hpp"
#include "core/types.hpp"
#include "dynamics/planner_model.hpp"
#include "ocp/problem.hpp"
#include "ocp/shooting.hpp"
#include "dynamics/thrust_availability.hpp"

namespace roeopt::shooting_detail {

// The sensitivity layout both propagations fill: rows [X~ (6), m~, lambda_m], columns
// the unknowns [w (6), lambda_m0] (all six ROE costates; a planar problem uses a subset).
constexpr int base_size = 8;
constexpr int param_size = 7;
constexpr int idx_mass = 6;
constexpr int idx_lambda_m = 7;
using sensitivity_matrix = Eigen::Matrix<double, base_size, param_size, Eigen::RowMajor>;
using row7 = Eigen::Matrix<double, 1, param_size>;

// An iterate whose burns need more propellant than the deputy has: the scaled mass m~
// falls towards zero, where the acceleration T/m and lambda_m's rate T|p|/m^2 diverge.
// Below 1e-6 of m0, which no real deputy reaches, the evaluation fails with this
// message, never a NaN (measured with the Odeint propagation: a burn that empties the
// tank ends at m~ = 4e-10 with its switches chattering).
constexpr double min_scaled_mass = 1e-6;
inline const char* const mass_exhausted = "the deputy's mass reaches zero: the burns need more propellant than it has";
// A chattering iterate (S grazing zero over a long flat stretch) is stopped as an
// evaluation failure.
constexpr std::size_t max_switches = 500;
inline const char* const too_many_switches = "more than 500 switches (chattering iterate)";
inline const char* const non_finite_switching = "non-finite switching function (overflowing costates)";

// The 8-point Gauss-Legendre rule (core/gauss_legendre.hpp): the burn arcs' quadratures
// and the certificate's.
using ::roeopt::gauss_nodes;
using ::roeopt::gauss_weights;

// The primer terms of one set of costates.
struct primer_terms {
  const planner_model* model;
  double n;
  vec6 w;

  // G (3 x 6): q = G w.
  mat36 primer_matrix(double tau) const { return n * model->primer_map(tau / n); }
  vec3 primer(double tau) const { return primer_matrix(tau) * w; }
  // q . dq/dtau, whose sign is that of d|q|/dtau (one sine/cosine evaluation).
  double primer_growth(double tau) const {
    mat36 map, rate;
    model->primer_maps(tau / n, map, rate);
    return (n * map * w).dot(rate * w);
  }
  // q and dq/dtau from one sine/cosine evaluation.
  void primer_and_rate(double tau, vec3& q, vec3& q_rate) const {
    mat36 map, rate;
    model->primer_maps(tau / n, map, rate);
    q = n * map * w;
    q_rate = rate * w;
  }
  // primer_growth, and |dq/dtau|, from one sine/cosine evaluation.
  void primer_growth_and_speed(double tau, double& growth, double& speed) const {
    mat36 map, rate;
    model->primer_maps(tau / n, map, rate);
    const vec3 q_rate = rate * w;
    growth = (n * map * w).dot(q_rate);
    speed = q_rate.norm();
  }
  // d(cS)/dtau = (q^ . dq/dtau) / m~ on burn and coast arcs alike: the mass and
  // mass-costate terms cancel on a burn arc (dm/dt = -T/c, dlambda_m/dt = T|p|/m^2).
  double switching_rate(double tau, double scaled_mass) const {
    mat36 map, rate;
    model->primer_maps(tau / n, map, rate);
    const vec3 q = n * map * w;
    const double primer_norm = q.norm();
    if (primer_norm == 0) return 0;
    return q.dot(rate * w) / (primer_norm * scaled_mass);
  }
  // d(cS)/du at a point from the sensitivities of m~ and lambda_m there (rows of
  // d y / du): dcS/dm~ = -|q|/m~^2, dcS/dlambda_m = -1 and dcS/dw = q^T G / (|q| m~).
  // It serves the switch-time sensitivity of a jump, the smoothed throttle's and the
  // structured S(t_i).
  template <class MassRow, class CostateRow>
  static row7 switching_gradient(const MassRow& mass_sensitivity, const CostateRow& costate_sensitivity, const mat36& g,
                                 const vec3& unit_primer, double primer_norm, double scaled_mass) {
    row7 gradient = (-primer_norm / (scaled_mass * scaled_mass)) * mass_sensitivity - costate_sensitivity;
    gradient.head<6>() += unit_primer.transpose() * g / scaled_mass;
    return gradient;
  }
};

// G and dG/dtau at one time (q = G w, dq/dtau = rate w): what the primer terms need
// of the model there, whatever the costates.
struct primer_point {
  double tau = 0;
  mat36 g, rate;
};

// The fixed panels of a transfer, [k h, (k + 1) h] (the last one clipped at tf) cut at
// the given breaks (the thrust availability's edges: fixed switch points), with the
// model's G and dG/dtau at each panel's quarter points (0, 1/4, 1/2, 3/4, 1) and G at
// its 8 Gauss nodes. These depend on the model, the duration and the breaks only, not
// on the costates, so one table serves every evaluation of a solve and every point of a
// sweep with the same chief, duration and shadow (make_panel_grid caches it per thread):
// an evaluation then needs the model only where a switch is being located. A panel cut
// at a break has the nodes a propagation cutting it there would compute (the same
// expressions of its ends), so the cached values are those it would get.
// A cut grid holds its rows by address: an uncut panel's are the plain grid's (held, not
// copied: case B's shadow cuts 4 of its 64 plain panels, into 12-51 panels of its own, and
// a sweep over a shadow's axis builds cut grids for each shadow), a cut one's its own.
template <class Row>
struct panel_rows {
  std::vector<const Row*> rows;  // per panel
  const Row& operator[](std::size_t k) const { return *rows[k]; }
  std::size_t size() const { return rows.size(); }
};
struct panel_grid {
  double panel = 0;                                     // h [rad]
  std::vector<double> bounds;                           // k h and the breaks, sorted, then tf
  panel_rows<std::array<primer_point, 5>> checks;       // per panel
  panel_rows<std::array<mat36, 8>> nodes;               // per panel
  std::shared_ptr<const panel_grid> plain;              // the uncut grid whose rows these share, if cut
  std::vector<std::array<primer_point, 5>> own_checks;  // the rows computed for this grid
  std::vector<std::array<mat36, 8>> own_nodes;
  std::size_t panels() const { return checks.size(); }
  panel_grid() = default;
  panel_grid(const panel_grid&) = delete;  // the rows point into own_checks and own_nodes
  panel_grid& operator=(const panel_grid&) = delete;
};
// The grid of `model` over [0, tau_final] with panels of `panel` rad cut at breaks_tau
// (sorted, in (0, tau_final); others are ignored); the key is what the model and its G
// depend on (its kind, chief, duration and planarity) and the breaks.
std::shared_ptr<const panel_grid> make_panel_grid(const planner_model& model, const transfer_problem& problem,
                                                  double tau_final, double panel,
                                                  const std::vector<double>& breaks_tau = {});

// A penumbra's panels for the product quadrature of the semi-analytic map (model.md
// sec. 5, "Penumbrae", eq. P1). A penumbra is a run of partial pieces of nu (each a degree-7
// series on a piece of ~1 s, fitted to the lit fraction's (t - t0)^(3/2) onset), and a
// burn across it would otherwise take one Gauss panel a piece. A span panel is the run,
// cut where the panel grid's regular bounds k h fall inside it. On it the smooth factor
// f of a burn integrand (G, q, 1/m~: everything but nu) is replaced by its degree-7
// interpolant at the panel's 8 Gauss nodes t_j, so that
//   integral nu f dtau = sum_j w_j f(t_j),   w_j = integral nu l_j dtau,
// l_j the Lagrange basis of those nodes. Each w_j is exact from the pieces (nu l_j is
// of degree 14 on each: the 8-point rule on each piece, with nu clamped to [0, 1] at its
// nodes as the per-piece quadrature has it). The interpolation error on a panel of h
// rad is about (h/2)^8 / 8! of f's 8th derivative: 1e-23 of f at a 0.01-rad penumbra.
// The mass, m~ = m~(t1) - kappa integral nu, is exact at the nodes; the (t - t0)^(5/2)
// onset of that integral enters f only through kappa integral nu (< 1e-5 of m~ over a
// penumbra), so its interpolation error is far below rounding of the panel's sum.
struct span_panel {
  double t1 = 0, t2 = 0;               // [rad]
  std::size_t fine_begin = 0;          // the panel_grid panel that starts at t1
  std::size_t fine_end = 0;            // the one that starts at t2 (panels() at tf)
  std::array<primer_point, 5> checks;  // G and dG/dtau at the quarter points
  std::array<mat36, 8> nodes;          // G at the 8 Gauss nodes
  std::array<double, 8> used{};        // integral of nu from t1 to each node [rad]
  // weights[q][j]: integral of nu l_j from t1 to the quarter point q + 1 (q = 3: t2);
  // used_to[q] the integral of nu there: lambda_m and m~ at the switch search's points.
  std::array<std::array<double, 8>, 4> weights{};
  std::array<double, 4> used_to{};
  // The integral of nu over each panel_grid panel of the span panel, as the per-piece
  // quadrature forms it: m~ at t2 is m~(t1) less kappa times each in turn, the same
  // double as that quadrature's (the final mass, so delta-v, to its last bit).
  std::vector<double> piece_used;
  double mass_at_end(double mass_at_start, double kappa) const {
    for (double u : piece_used) mass_at_start = mass_at_start - kappa * u;
    return mass_at_start;
  }
};
struct penumbra_spans {
  std::vector<span_panel> panels;
  std::vector<int> starting_at;  // per panel_grid panel: the span panel starting there, or -1
  // The span panel that starts at panel_grid panel k when tau is its start, else null.
  const span_panel* at(std::size_t k, double tau) const {
    if (k >= starting_at.size() || starting_at[k] < 0) return nullptr;
    const span_panel& s = panels[static_cast<std::size_t>(starting_at[k])];
    return s.t1 == tau ? &s : nullptr;
  }
};
// The span panels of nu over `grid` (the panel_grid cut at nu's edges), cached per
// thread (keyed by the grid and nu's pieces); null when nu has no partial piece.
struct availability_view;
std::shared_ptr<const penumbra_spans> make_penumbra_spans(const planner_model& model, const availability_view& nu,
                                                          const std::shared_ptr<const panel_grid>& grid);

// The thrust availability nu (ocp/problem.hpp) as the propagations see it, in tau = n t:
// its pieces' edges are fixed switch points (no Leibniz term), where each propagation
// cuts its panels or steps so that nu is smooth on each. Without a restriction
// (problem.thrust_restricted() false) `nu` is null and nothing changes.
struct availability_view {
  const thrust_availability* nu = nullptr;
  double n = 1;
  std::vector<double> edges_tau;  // the interior edges, n t

  availability_view() = default;
  availability_view(const transfer_problem& problem, double mean_motion) : n(mean_motion) {
    if (!problem.thrust_restricted()) return;
    nu = problem.availability.get();
    for (double e : nu->edges_s()) edges_tau.push_back(n * e);
  }
  bool active() const { return nu != nullptr; }
  // The first edge after tau, or +infinity.
  double next_edge(double tau) const {
    const auto it = std::upper_bound(edges_tau.begin(), edges_tau.end(), tau);
    return it == edges_tau.end() ? std::numeric_limits<double>::infinity() : *it;
  }
  // The piece that [tau, next_edge(tau)) lies in (the later one at an edge); null when
  // always full.
  const thrust_availability::piece* piece_from(double tau) const {
    if (!nu) return nullptr;
    const auto it = std::upper_bound(edges_tau.begin(), edges_tau.end(), tau);
    return &nu->pieces()[static_cast<std::size_t>(it - edges_tau.begin())];
  }
  // nu at tau on `piece` (1 without a restriction).
  static double value(const thrust_availability::piece* piece, double tau, double n) {
    return piece ? piece->value(tau / n) : 1.0;
  }
  // The measure of {S > 0} (on from 0 if on_at_start, toggled at each switch) where nu > 0:
  // the thrust arcs' time once nu clips them [s].
  double clipped_burn_time(bool on_at_start, const std::vector<double>& switch_times_s, double duration_s) const {
    std::vector<std::array<double, 2>> arcs;
    bool on = on_at_start;
    double start = 0;
    for (double t : switch_times_s) {
      if (on) arcs.push_back({start, t});
      on = !on;
      start = t;
    }
    if (on) arcs.push_back({start, duration_s});
    double sum = 0;
    for (const auto& a : nu->clip(arcs)) sum += a[1] - a[0];
    return sum;
  }
};

// The value of c S = |q| / m~ - lambda_m (eq. 124 times c) at a time, with the mass there.
struct switching_value {
  double s;
  double mass;
};

// The resolution of the switch search [rad of tau = n t]: 1/8192 revolution (0.7 s in
// LEO). Where the search cannot prove the shape of S on an interval this short, it
// looks at S at the interval's ends and at the extremum of |q| inside, if any; an arc
// (a burn, or a coast inside a burn) shorter than this can be missed there, never a
// longer one whose S leaves zero by more than its rounding (the proof below). Reported
// as min_detectable_burn_s.
constexpr double switch_search_resolution_rad = constants::two_pi / 8192;
// S's rounding relative to |q| / m~, within which S of the wrong sign is not a switch
// (switch_search::clearly_wrong): an arc may sit that far on the wrong side of zero.
constexpr double switch_rounding = 1e-14;

// The first switch of the current arc inside [t0, t1], or -1 if S keeps the arc's sign
// (S > 0 on a burn, < 0 on a coast) throughout, or NaN if S is not finite there (or a
// root bracket did not converge). switching_at(tau, |q(tau)|) returns S and m~ at tau
// inside the interval; tau_arc_start is where the arc began (S = 0 there).
//
// The proof. On either arc dS/dtau = g / (|q| m~) with g = q . dq/dtau (the mass and
// mass-costate terms cancel, see switching_rate), so S is monotone wherever g keeps its
// sign. The model bounds the curvature: |d2q/dtau2| <= M2 on [t0, t1], M2 =
// planner_model::primer_accel_bound / n (proven per model, planner_model.cpp). On a
// piece [a, b] of width h, a function with slope at most L and ends f(a), f(b) has
// |f| <= (|f(a)| + |f(b)| + L h) / 2 and |f| >= (|f(a)| + |f(b)| - L h) / 2 throughout;
// so |dq/dtau| <= Q1 = (|q'(a)| + |q'(b)| + M2 h) / 2, |q| <= Q0 = (|q(a)| + |q(b)| + Q1
// h) / 2, |q| >= (|q(a)| + |q(b)| - Q1 h) / 2, and |dg/dtau| = ||q'|^2 + q . q''| <= G1 =
// Q1^2 + Q0 M2. Each piece is then, in this order:
//  - certain: S has the arc's sign at both ends and |S(a)| + |S(b)| > h max|dS/dtau|
//    (S would have to travel to zero and back); the rate is bounded by Q1 / m~ and,
//    sharper near an extremum of |q|, by max|g| / (min|q| m~), with the smaller end mass
//    (m~ only falls), times a margin of 2 for the propagations' own S between their
//    nodes (Odeint's dense output, the quadrature's mass polynomial). No switch inside.
//  - monotone: g has one sign at both ends and |g(a)| + |g(b)| > h G1, so g keeps it and
//    S is monotone: a switch inside iff S(b) has the wrong sign, exactly one, bracketed
//    by [a, b] for TOMS 748. ("The wrong sign" here and below: beyond S's rounding,
//    clearly_wrong; a tangency within rounding of zero is not a switch.)
//  - unresolved: h <= switch_search_resolution_rad. S is evaluated at b and, where g
//    changes sign over [a, b], at that extremum of |q| (TOMS 748 on g); the first
//    wrong-signed value brackets a switch with the last right-signed one.
//  - otherwise it is split in halves, the left one first.
// So every point the search passes is either inside a certain or monotone piece (S has
// the arc's sign there, proven) or inside an unresolved piece: an arc that S opens and
// closes inside one unresolved piece is shorter than the resolution; any longer arc
// reaches the end b of the unresolved piece its first switch is in, where S is
// evaluated. The first switch is exact (unique in its bracket) but in an unresolved
// piece, where it is within the resolution of the first one.
//
// The interval is tested whole, in halves and in quarters with the panel grid's points
// (no model evaluation there); deeper points evaluate the model. A fixed sampling of
// sign changes of g is not enough: a dip and a hump of |q| between two samples cancel
// out, and a burn at the hump is missed (measured: da = 0, D = 11.5 m of the 750-km map,
// whose optimum has a 2-s burn 11 s before a dip of |q| near tf; and the constructed
// primers of shooting_test's "hidden burn" cases, dip and hump 3 s apart).
template <class SwitchingAt>
class switch_search {
 public:
  // rounding_floor: whether S within switch_rounding of zero is not a switch (the
  // shooting); the certificate takes every crossing and handles a flat primer's noise
  // roots by its band (solve/certificate.cpp).
  switch_search(const primer_terms& terms, bool on, const SwitchingAt& switching_at, bool rounding_floor = true)
      : m_terms(terms), m_on(on), m_switching_at(switching_at), m_rounding_floor(rounding_floor) {}

  // NaN where S is not finite (an iterate with overflowing costates). With `grid`
  // (the 5 quarter points of [t0, t1], panel_grid::checks) the model is not evaluated
  // at those points.
  double first_root(double t0, double t1, double tau_arc_start,
                    const std::array<primer_point, 5>* grid = nullptr) const {
    m_grid = grid;
    try {
      const point a = at(t0, tau_arc_start, 0), b = at(t1, -1.0, 4);
      if (!(finite(a) && finite(b))) return NAN;
      const double n = m_terms.n;
      m_accel = m_terms.model->primer_accel_bound(m_terms.w, a.tau / n, b.tau / n) / n;
      if (!std::isfinite(m_accel)) return NAN;
      return scan(a, b, 0, 0, 4);
    } catch (const std::exception&) {  // a bracket TOMS 748 refuses: never thrown on finite values
      return NAN;
    }
  }

 private:
  struct point {
    double tau, s, mass, growth, speed, norm;
  };
  // The point at tau, which is the grid's quarter point `index` (0..4) when there is a
  // grid and index >= 0.
  point at(double tau, double tau_arc_start, int index) const {
    point p;
    vec3 q, q_rate;
    if (m_grid && index >= 0) {
      const primer_point& g = (*m_grid)[static_cast<std::size_t>(index)];
      tau = g.tau;
      q = g.g * m_terms.w;
      q_rate = g.rate * m_terms.w;
    } else {
      m_terms.primer_and_rate(tau, q, q_rate);
    }
    p.tau = tau;
    p.norm = q.norm();
    const switching_value v = m_switching_at(tau, p.norm);
    p.s = tau == tau_arc_start ? 0.0 : v.s;  // S = 0 at a switch
    p.mass = v.mass;
    p.growth = q.dot(q_rate);
    p.speed = q_rate.norm();
    return p;
  }
  double s_at(double tau) const { return m_switching_at(tau, m_terms.primer(tau).norm()).s; }
  bool consistent(double s) const { return m_on ? s > 0 : s < 0; }
  // S of the wrong sign beyond its rounding: 1e-14 of |q| / m~ (S is a difference of two
  // terms of that size, which the propagations give to ~1e-15 of it). Where S only grazes
  // zero (a tangency: |S| at rounding level over a stretch, a flat primer), the rounding
  // would otherwise make a chatter of arcs of zero length; a switch is declared only where
  // S clearly leaves the arc's sign (the root itself is then TOMS 748's, on S).
  bool clearly_wrong(double s, double scale, bool on) const {
    const double floor = m_rounding_floor ? switch_rounding * scale : 0.0;
    return on ? s < -floor : s > floor;
  }
  bool clearly_wrong(const point& p) const { return clearly_wrong(p.s, p.norm / p.mass, m_on); }
  static bool finite(const point& p) {
    return std::isfinite(p.s) && std::isfinite(p.growth) && std::isfinite(p.speed) && std::isfinite(p.mass);
  }
  // Q1, the bound on |dq/dtau| over [a, b] (proof above).
  double speed_bound(const point& a, const point& b) const {
    return 0.5 * (a.speed + b.speed + m_accel * (b.tau - a.tau));
  }
  // G1, the bound on |dg/dtau| over [a, b].
  double growth_rate_bound(const point& a, const point& b, double q1) const {
    const double q0 = 0.5 * (a.norm + b.norm + q1 * (b.tau - a.tau));
    return q1 * q1 + q0 * m_accel;
  }
  bool certain(const point& a, const point& b) const {
    if (!((a.s == 0 || consistent(a.s)) && consistent(b.s))) return false;
    const double h = b.tau - a.tau;
    const double q1 = speed_bound(a, b);
    double slope = q1;
    const double q_min = 0.5 * (a.norm + b.norm - q1 * h);
    if (q_min > 0) {
      const double g_max = 0.5 * (std::abs(a.growth) + std::abs(b.growth) + growth_rate_bound(a, b, q1) * h);
      slope = std::min(slope, g_max / q_min);
    }
    const double rate_bound = 2 * slope / std::min(a.mass, b.mass);
    return std::abs(a.s) + std::abs(b.s) > h * rate_bound;
  }
  bool monotone(const point& a, const point& b) const {
    if (!((a.growth > 0 && b.growth > 0) || (a.growth < 0 && b.growth < 0))) return false;
    const double h = b.tau - a.tau;
    return std::abs(a.growth) + std::abs(b.growth) > h * growth_rate_bound(a, b, speed_bound(a, b));
  }
  // [a, b] spans the quarter points ia..ib of the interval (used with a grid, for the
  // first two levels).
  double scan(const point& a, const point& b, int level, int ia, int ib) const {
    if (certain(a, b)) return -1;
    if (monotone(a, b)) return clearly_wrong(b) ? root_between(a.tau, a.s, b.tau, b.s) : -1;
    if (b.tau - a.tau <= switch_search_resolution_rad) return search_unresolved(a, b);
    const int im = level < 2 ? (ia + ib) / 2 : -1;
    const point m = at(0.5 * (a.tau + b.tau), -1.0, im);
    if (!finite(m)) return NAN;
    const double r = scan(a, m, level + 1, ia, im);
    return r >= 0 || std::isnan(r) ? r : scan(m, b, level + 1, im, ib);
  }
  // In an unresolved piece that starts the arc (S(a) = 0), S may sit within its rounding
  // of zero for a while after a (a tangency: the arc began at an extremum of |q|), and a
  // bracket on a would converge into that noise: the bracket starts instead at the
  // nearest point, of a + (x - a) 2^-j going outwards, where S clearly has the arc's
  // sign. None before x: the arc is empty, and the switch is a itself.
  double root_after_start(const point& a, double x, double s_x) const {
    if (a.s != 0) return root_between(a.tau, a.s, x, s_x);
    for (int j = 52; j >= 1; --j) {
      const double t = a.tau + std::ldexp(x - a.tau, -j);
      if (!(t > a.tau)) continue;
      const double q_norm = m_terms.primer(t).norm();
      const switching_value v = m_switching_at(t, q_norm);
      if (std::isnan(v.s)) return NAN;
      if (clearly_wrong(v.s, q_norm / v.mass, m_on)) return root_between(a.tau, 0.0, t, v.s);
      if (clearly_wrong(v.s, q_norm / v.mass, !m_on)) return root_between(t, v.s, x, s_x);
    }
    return root_between(a.tau, a.s, x, s_x);
  }
  double search_unresolved(const point& a, const point& b) const {
    // hi > lo: at the end of the transfer an interval can be clipped to a few ulps.
    if ((a.growth < 0) != (b.growth < 0) && b.tau > a.tau) {
      auto g = [&](double tau) { return m_terms.primer_growth(tau); };
      boost::math::tools::eps_tolerance<double> tol(40);
      std::uintmax_t iters = 60;
      // Any point of the bracket serves (it only adds a check point), converged or not.
      const auto r = boost::math::tools::toms748_solve(g, a.tau, b.tau, a.growth, b.growth, tol, iters);
      const double extremum = 0.5 * (r.first + r.second);
      const double q_norm = m_terms.primer(extremum).norm();
      const switching_value v = m_switching_at(extremum, q_norm);
      if (std::isnan(v.s)) return NAN;  // a runaway iterate: the caller fails the evaluation
      if (clearly_wrong(v.s, q_norm / v.mass, m_on)) return root_after_start(a, extremum, v.s);
    }
    return clearly_wrong(b) ? root_after_start(a, b.tau, b.s) : -1;
  }
  // The switch in [lo, hi], S(lo) of the arc's sign (or zero, at the arc's start) and
  // S(hi) not. NaN if TOMS 748 used up its iterations without reaching its tolerance
  // (the certificate's root tolerance assumes it: solve/certificate.cpp).
  double root_between(double lo, double s_lo, double hi, double s_hi) const {
    if (s_lo == 0.0 || !consistent(s_lo)) {
      // S starts at zero: the root is the arc start itself only if S leaves with the
      // wrong sign at once, which cannot happen after a proper switch; bracket on lo.
      s_lo = m_on ? std::numeric_limits<double>::min() : -std::numeric_limits<double>::min();
    }
    if (!(hi > lo)) return hi;  // coinciding check points (an interval clipped at tf)
    boost::math::tools::eps_tolerance<double> tol(50);
    constexpr std::uintmax_t max_iters = 100;
    std::uintmax_t iters = max_iters;
    auto fs = [&](double tau) { return s_at(tau); };
    const auto r = boost::math::tools::toms748_solve(fs, lo, hi, s_lo, s_hi, tol, iters);
    if (iters >= max_iters && !tol(r.first, r.second)) return NAN;
    return 0.5 * (r.first + r.second);
  }

  const primer_terms& m_terms;
  bool m_on;
  const SwitchingAt& m_switching_at;
  bool m_rounding_floor;
  mutable double m_accel = 0;  // M2 over the interval
  mutable const std::array<primer_point, 5>* m_grid = nullptr;
};

template <class SwitchingAt>
double locate_switch(const primer_terms& terms, double t0, double t1, double tau_arc_start, bool on,
                     const SwitchingAt& switching_at, const std::array<primer_point, 5>* grid = nullptr,
                     bool rounding_floor = true) {
  return switch_search<SwitchingAt>(terms, on, switching_at, rounding_floor).first_root(t0, t1, tau_arc_start, grid);
}

// The unknowns' size is a programming error (thrown); non-finite values are an
// iterate's failure (false, with `error` set).
inline bool finite_unknowns(const vecx& unknowns, int dimension, std::string& error) {
  if (unknowns.size() != dimension + 1) throw std::invalid_argument("shooting: wrong number of unknowns");
  if (unknowns.allFinite()) return true;
  error = "non-finite shooting unknowns";
  return false;
}

// A prescribed structure's switch times (evaluate_structured): increasing inside
// (0, tf), else false with `error` set.
inline bool switch_times_inside(const std::vector<double>& times_s, double duration_s, std::string& error) {
  for (std::size_t i = 0; i < times_s.size(); ++i) {
    const double lo = i == 0 ? 0.0 : times_s[i - 1];
    if (!(times_s[i] > lo && times_s[i] < duration_s)) {
      error = "switch times not increasing inside (0, tf)";
      return false;
    }
  }
  return true;
}

// What both structured propagations (evaluate_structured and its Odeint cross-check,
// evaluate_structured_integrated) check and set before their arcs: finite unknowns and
// switch times increasing inside (0, tf), else false with out.terminal.error set; then
// the terminal's thrust_on_at_start and, with the Jacobian, d cS(t_i)/du zero
// (k x unknowns) until each switch fills its row.
inline bool start_structured(const vecx& unknowns, int dimension, double duration_s, bool on_at_start,
                             const std::vector<double>& switch_times_s, bool with_jacobian,
                             structured_evaluation& out) {
  if (!finite_unknowns(unknowns, dimension, out.terminal.error)) return false;
  if (!switch_times_inside(switch_times_s, duration_s, out.terminal.error)) return false;
  out.terminal.thrust_on_at_start = on_at_start;
  if (with_jacobian)
    out.switching_jacobian = matx::Zero(static_cast<Eigen::Index>(switch_times_s.size()), dimension + 1);
  return true;
}

// The thrust changes at t_switch_s: a burn that ends there adds to burn_time_s, and a
// burn that starts there is timed from it.
inline void toggle_thrust(double t_switch_s, bool& on, double& burn_start_s, double& burn_time_s) {
  if (on) burn_time_s += t_switch_s - burn_start_s;
  on = !on;
  if (on) burn_start_s = t_switch_s;
}

// A switch of evaluate() or evaluate_integrated() at t_switch_s: recorded in
// out.switch_times_s and the thrust toggled; false, with out.error set, past max_switches.
inline bool record_switch(double t_switch_s, bool& on, double& burn_start_s, shooting_evaluation& out) {
  out.switch_times_s.push_back(t_switch_s);
  if (out.switch_times_s.size() > max_switches) {
    out.error = too_many_switches;
    return false;
  }
  toggle_thrust(t_switch_s, on, burn_start_s, out.burn_time_s);
  return true;
}

// Where the samples of evaluate() and evaluate_integrated() go, in the order of the
// requested times: to the observer, or else into out.samples.
class sample_sink {
 public:
  sample_sink(const std::vector<double>& sample_times_s, const shooting_problem::sample_observer& observer,
              shooting_evaluation& out)
      : m_times(sample_times_s), m_observer(observer), m_out(out) {
    if (!observer) out.samples.reserve(sample_times_s.size());
  }
  // Whether a requested sample is left, and its time [s].
  bool pending() const { return m_next < m_times.size(); }
  double next_time_s() const { return m_times[m_next]; }
  // The sample at next_time_s(); the next one is pending then.
  void take(const propagated_sample& sample) {
    if (m_observer)
      m_observer(sample);
    else
      m_out.samples.push_back(sample);
    ++m_next;
  }
  // The sample's thrust direction (the primer's, where it is nonzero) and primer
  // p = (m0/c) q from q = B^T lambda / m~: the tail both propagations' samples share.
  static void set_primer(propagated_sample& sample, const vec3& q, const transfer_problem& problem) {
    const double primer_norm = q.norm();
    if (primer_norm > 0) sample.thrust_direction = q / primer_norm;
    sample.primer = (problem.mass_kg / problem.exhaust_velocity_mps) * q;  // p = (m0/c) q
  }

 private:
  const std::vector<double>& m_times;
  const shooting_problem::sample_observer& m_observer;
  shooting_evaluation& m_out;
  std::size_t m_next = 0;  // the next requested sample
};

// Residual [X(tf) - Xf, lambda_m(tf) - 1] and, with the sensitivities (rows as above),
// the Jacobian, from the non-dimensional state at tf; out.ok unless something is not
// finite.
inline void fill_terminal(const vec6& roe_scaled, double mass_scaled, double lambda_m,
                          const sensitivity_matrix* sensitivities, const transfer_problem& problem, double length,
                          shooting_evaluation& out) {
  const int nd = problem.dimension;
  out.residual.resize(nd + 1);
  out.roe_final_m = roe_scaled * length;
  out.mass_final_kg = mass_scaled * problem.mass_kg;
  out.lambda_m_final = lambda_m;
  out.residual.head(nd) = (out.roe_final_m - problem.roe_final_m).head(nd);
  out.residual(nd) = out.lambda_m_final - 1.0;
  if (!out.residual.allFinite()) {
    out.error = "non-finite terminal state";
    return;
  }
  if (sensitivities) {
    const sensitivity_matrix& sy = *sensitivities;
    out.jacobian.resize(nd + 1, nd + 1);
    for (int c = 0; c <= nd; ++c) {
      const int pc = c < nd ? c : 6;  // column of lambda_m0
      for (int r = 0; r < nd; ++r) out.jacobian(r, c) = sy(r, pc) * length;
      out.jacobian(nd, c) = sy(idx_lambda_m, pc);
    }
  }
  out.ok = true;
}

}  // namespace roeopt::shooting_detail
