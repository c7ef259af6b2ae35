// The certificate (method.md, step 6): the convex companion's exact D(nu) and the
// flown transfer's gap, each with the proven bound on its quadrature's error
// (convex_dual.hpp: exact_value, certify_flown; gauss_error_bound.hpp), and certify(),
// which applies them to an answer of solve() (solve/certificate.hpp).
#include "solve/certificate.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>

#include "core/constants.hpp"
#include "ocp/shooting_detail.hpp"
#include "solve/gauss_error_bound.hpp"

namespace roeopt {

namespace {

// On nu's partial pieces (a penumbra) the certificate's factors carry an upper bound on
// nu over a cut of the piece: the series' Bernstein bound on the cut
// (thrust_availability::piece::series_range), proven between the fit's checks too. nu is
// monotone across one penumbra pass (the Earth's limb sweeps the Sun's disc one way), so
// a piece is cut so that nu changes by at most nu_step across a cut (at most max_cuts
// cuts): the bound then exceeds nu by about nu_step at most, about 20 cuts a penumbra
// pass (more cost the certificate's pieces for little).
constexpr double nu_step = 0.05;
constexpr int max_cuts = 16;

int cuts_of(const thrust_availability::piece& p) {
  const double change = std::abs(p.value(p.t1_s) - p.value(p.t0_s));
  return std::clamp(static_cast<int>(std::ceil(change / nu_step)), 1, max_cuts);
}

// nu's edges and the cuts inside its partial pieces: the breaks of the certificate.
std::vector<double> availability_breaks(const thrust_availability& available) {
  std::vector<double> breaks = available.edges_s();
  for (const auto& p : available.pieces())
    if (p.kind == thrust_availability::level::partial) {
      const int cuts = cuts_of(p);
      for (int k = 1; k < cuts; ++k) breaks.push_back(p.t0_s + (p.t1_s - p.t0_s) * k / cuts);
    }
  std::sort(breaks.begin(), breaks.end());
  return breaks;
}

// An upper bound on nu over the cut of `p` that holds t_s.
double largest_nu(const thrust_availability::piece& p, double t_s) {
  const int cuts = cuts_of(p);
  const double h = (p.t1_s - p.t0_s) / cuts;
  const double k = std::clamp(std::floor((t_s - p.t0_s) / h), 0.0, cuts - 1.0);
  const double a = p.t0_s + k * h, b = k + 1 == cuts ? p.t1_s : a + h;
  // value() clamps the series to [0, 1], so the clamped bound bounds it.
  return std::clamp(p.series_range(a, b)[1], 0.0, 1.0);
}

// The runs of consecutive partial pieces of nu (one penumbra pass each), [start, end].
std::vector<std::array<double, 2>> penumbra_spans(const thrust_availability& available) {
  std::vector<std::array<double, 2>> spans;
  const auto& pieces = available.pieces();
  for (const auto& [first, last] : available.partial_runs()) spans.push_back({pieces[first].t0_s, pieces[last].t1_s});
  return spans;
}

// nu's edges but those between two partial pieces: a penumbra span is one piece of the
// certificate and of the reach support (span_bound), no longer cut.
std::vector<double> span_breaks(const thrust_availability& available) {
  std::vector<double> breaks;
  const auto& pieces = available.pieces();
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i)
    if (pieces[i].kind != thrust_availability::level::partial ||
        pieces[i + 1].kind != thrust_availability::level::partial)
      breaks.push_back(pieces[i].t1_s);
  return breaks;
}

// The span of `spans` that holds t_s (nullptr if none).
const std::array<double, 2>* span_at(const std::vector<std::array<double, 2>>& spans, double t_s) {
  for (const auto& span : spans)
    if (span[0] <= t_s && t_s <= span[1]) return &span;
  return nullptr;
}

// The pieces' integrals of integrate_pieces, summed, with their error bounds: each piece
// [a, b] (in tau = n t) by 8-point Gauss-Legendre, on one side of s = 1 (`above`).
template <class PieceFactors>
class piece_quadrature {
 public:
  piece_quadrature(const planner_model& model, const shooting_detail::primer_terms& terms,
                   const shooting_detail::panel_grid& grid, const vec6& lambda, const PieceFactors& factors,
                   double band, double root_tolerance_s, const thrust_availability* available)
      : m_model(model),
        m_terms(terms),
        m_grid(grid),
        m_lambda(lambda),
        m_lambda_norm(lambda.norm()),
        m_factors(factors),
        m_band(band),
        m_root_tolerance_s(root_tolerance_s),
        m_n(terms.n),
        m_available(available) {
    if (!available) return;
    m_spans = penumbra_spans(*available);
    for (double cut : availability_breaks(*available)) m_cuts_tau.push_back(m_n * cut);
  }

  // `cached` when [a, b] is panel k whole (its nodes' G tabulated); root_ends: how many
  // of a, b are computed roots. Inside a penumbra span, [a, b] is bounded as one piece
  // (span_bound) unless an end is a root of s = 1 (the integrand's sign then changes
  // there, within the root's tolerance): then by Gauss on nu's pieces and cuts.
  void add(double a, double b, bool above, bool cached, std::size_t k, int root_ends) {
    const double n = m_n;
    if (m_available) {
      const std::array<double, 2>* span = span_at(m_spans, 0.5 * (a + b) / n);
      if (span && n * (*span)[0] <= a && b <= n * (*span)[1]) {
        if (root_ends == 0) return add_span(a, b, above);
        double lo = a;
        for (double cut : m_cuts_tau)
          if (cut > lo && cut < b) {
            add_gauss(lo, cut, above, false, k, root_ends);
            lo = cut;
          }
        return add_gauss(lo, b, above, false, k, root_ends);
      }
    }
    add_gauss(a, b, above, cached, k, root_ends);
  }

  const Eigen::Vector2d& value() const { return m_value; }
  // With the recursive summation's rounding: within (pieces + 8) ulps of their magnitudes.
  Eigen::Vector2d error_bound() const {
    return m_error_bound + Eigen::Vector2d::Constant(static_cast<double>(m_pieces + 8) *
                                                     std::numeric_limits<double>::epsilon() * m_magnitude);
  }

 private:
  // [a, b] inside a penumbra span with no root end: the integrand is nu phi (s - 1)
  // above, nu phi (1 - s) below, phi the factors' constant without nu on each of nu's
  // pieces' parts (factors with the part as the range: on a burn phi moves with the mass,
  // umax - T/m by 1e-3 of itself over a penumbra), and penumbra_span_bounds bounds both
  // above; the band's allowance as add_gauss's, with phi over the whole of [a, b].
  void add_span(double a, double b, bool above) {
    const double n = m_n;
    const std::array<double, 2> range{a / n, b / n};
    const double mid_s = 0.5 * (a + b) / n;
    const std::array<piece_factor, 2> phi = m_factors(above, mid_s, &range);
    const std::array<piece_factor, 2> other = m_factors(!above, mid_s, &range);
    if (phi[0].zero() && phi[1].zero() && (m_band == 0 || (other[0].zero() && other[1].zero()))) return;
    const std::array<double, 2> integral = penumbra_span_bounds(
        m_model, m_lambda, *m_available, range[0], range[1], above ? 1 : -1, [&](double lo_s, double hi_s) {
          const std::array<double, 2> part{lo_s, hi_s};
          const std::array<piece_factor, 2> f = m_factors(above, 0.5 * (lo_s + hi_s), &part);
          return std::array<double, 2>{f[0].constant, f[1].constant};  // constants on a span
        });
    Eigen::Vector2d value;
    for (int i = 0; i < 2; ++i) {
      value(i) = integral[i];
      m_error_bound(i) += m_band * (range[1] - range[0]) * (2 * phi[i].constant + other[i].constant);
    }
    m_value += value;
    m_magnitude += value.cwiseAbs().sum();
    ++m_pieces;
  }

  void add_gauss(double a, double b, bool above, bool cached, std::size_t k, int root_ends) {
    using namespace shooting_detail;
    const double n = m_n, band = m_band;
    const double half = 0.5 * (b - a), mid = 0.5 * (b + a);
    const double mid_s = mid / n;
    const std::array<piece_factor, 2> phi = m_factors(above, mid_s, nullptr);
    const std::array<piece_factor, 2> other = m_factors(!above, mid_s, nullptr);
    if (phi[0].zero() && phi[1].zero() && (band == 0 || (other[0].zero() && other[1].zero()))) return;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (std::size_t j = 0; j < gauss_nodes.size(); ++j) {
      const double tau_j = mid + half * gauss_nodes[j];
      const vec3 q = cached ? vec3(m_grid.nodes[k][j] * m_terms.w) : m_terms.primer(tau_j);
      const double s = q.norm(), excess = std::max(above ? s - 1.0 : 1.0 - s, 0.0);
      for (int i = 0; i < 2; ++i)
        if (!phi[i].zero()) sum(i) += gauss_weights[j] * std::max(phi[i].value(tau_j / n, mid_s), 0.0) * excess;
    }
    const Eigen::Vector2d value = (half / n) * sum;  // dt = dtau / n
    m_value += value;
    m_magnitude += value.cwiseAbs().sum();
    ++m_pieces;
    const planner_model::primer_expansion expansion = m_model.expand_primer(m_lambda, mid_s);
    const gauss_piece piece{a / n, b / n, root_ends, m_root_tolerance_s};
    // The band's allowance: the clipped excess differs from the analytic phi (s - 1)
    // by at most band phi, in the quadrature and in the integral (2 band phi L), and the
    // other side's term, dropped, is at most band phi_other (L the piece's length; phi is
    // constant or T / m(t), monotone, so its largest value on the piece is at an end).
    const auto largest = [&](const piece_factor& f) {
      return f.zero() ? 0.0 : std::max({f.value(a / n, mid_s), f.value(b / n, mid_s), 0.0});
    };
    // The primer's part of the bound once for both integrands (the same doubles as two
    // one-step gauss_error_bound calls).
    const gauss_primer_bounds primer =
        gauss_primer_terms(m_model, expansion, m_lambda_norm, piece.start_s, piece.end_s);
    for (int i = 0; i < 2; ++i)
      m_error_bound(i) +=
          gauss_error_bound(primer, piece, phi[i]) + band * ((b - a) / n) * (2 * largest(phi[i]) + largest(other[i]));
  }

  const planner_model& m_model;
  const shooting_detail::primer_terms& m_terms;
  const shooting_detail::panel_grid& m_grid;
  const vec6& m_lambda;
  const double m_lambda_norm;
  const PieceFactors& m_factors;
  const double m_band, m_root_tolerance_s, m_n;
  Eigen::Vector2d m_value = Eigen::Vector2d::Zero(), m_error_bound = Eigen::Vector2d::Zero();
  double m_magnitude = 0;  // sum of |piece values|, for the summation's rounding
  std::size_t m_pieces = 0;
  const thrust_availability* m_available;      // nu where the thrust is restricted, else nullptr
  std::vector<std::array<double, 2>> m_spans;  // its penumbra spans [s]
  std::vector<double> m_cuts_tau;              // its edges and cuts (availability_breaks), in tau
};

}  // namespace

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
  // The grid cut at nu's breaks (span_breaks, a subset of breaks_s): the pieces between
  // them are whole panels, their G tabulated, a penumbra span one piece.
  std::vector<double> availability_breaks_tau;
  if (m_problem.thrust_restricted())
    for (double b : span_breaks(*m_problem.availability)) availability_breaks_tau.push_back(n * b);
  const auto grid =
      make_panel_grid(*m_model, m_problem, tau_f, std::min(constants::two_pi / 32, m_model->quadrature_panel_limit()),
                      availability_breaks_tau);
  std::size_t next_break = 0;  // the first break after tau
  double tau = 0, tau_arc_start = -1;
  piece_integrals out;
  piece_quadrature<PieceFactors> sum(*m_model, terms, *grid, lambda, factors, band, root_tolerance_s,
                                     m_problem.thrust_restricted() ? m_problem.availability.get() : nullptr);
  above = terms.primer(0.0).norm() > 1 + band;
  const auto gauss = [&](double a, double b, bool cached, std::size_t k, int root_ends) {
    sum.add(a, b, above, cached, k, root_ends);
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
        locate_switch(terms, tau, t1, tau_arc_start, above, excess_at, whole ? &grid->checks[k] : nullptr, false);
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
  out.value = sum.value();
  out.error_bound = sum.error_bound();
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
  // With a restricted thrust, D(nu) = nu^T d - umax integral nu(t) max(0, s - 1): the
  // pieces split at nu's edges, none where nu = 0, and on a penumbra span nu's moments'
  // upper bound (span_bound; `range` given: the factor without nu), or, next to a root of
  // s = 1, an upper bound on nu over each cut (largest_nu): both lower D, still a bound.
  const thrust_availability* available = m_problem.thrust_restricted() ? m_problem.availability.get() : nullptr;
  const std::vector<double> edges = available ? span_breaks(*available) : std::vector<double>{};
  const auto factors = [available](bool above, double mid_s, const std::array<double, 2>* range) {
    double weight = 1.0;  // an upper bound on nu over the piece
    if (available && !range) {
      const auto& piece = available->pieces()[available->piece_index(mid_s)];
      weight = piece.kind == thrust_availability::level::none      ? 0.0
               : piece.kind == thrust_availability::level::partial ? largest_nu(piece, mid_s)
                                                                   : 1.0;
    }
    return std::array<piece_factor, 2>{constant_factor(above ? weight : 0.0), piece_factor{}};
  };
  const piece_integrals integral = integrate_pieces(nu, edges, factors);
  return lower_bound_from(nu, umax, integral.value(0), integral.error_bound(0));
}

std::size_t convex_companion::support_memo::key_hash::operator()(const std::pair<double, double>& k) const {
  const auto a = std::bit_cast<std::uint64_t>(k.first), b = std::bit_cast<std::uint64_t>(k.second);
  return static_cast<std::size_t>(a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2)));
}

double convex_companion::reach_support_upper_bound(const vec6& nu, double thrust_N, support_memo* memo_in) const {
  // The exact support h(T) = integral nu(t) a(t) |M(t)^T nu| dt, a(t) = m0 / m_on(t) with
  // m_on(t) = m0 - (T/c) integral_0^t nu (the always-on mass), bounded above: with
  // s = k |M^T nu| (k = 1 / its largest value on the reach nodes),
  //   phi s = phi (s - 1) + phi
  // for a factor phi >= nu a: m0 / m_on(t) itself where nu = 1 (m_on linear there, the
  // certificate's T / m(t) form), none where nu = 0; on a penumbra span's piece [a, b],
  // nu a <= nu m0 / m_on(b) (m_on decreases), and integral nu s there is bounded by nu's
  // moments (span_bound, model.md sec. 6, eq. S1). Elsewhere phi (s - 1) by
  // 8-point Gauss on the shooting's panels with the proven error bound of each piece
  // (gauss_error_bound), a piece halved while that helps (below; near a zero of M^T nu
  // only the real-line bound applies, first order in the piece's length); phi in
  // closed form. The sum plus the bounds is >= h(T)
  // (method.md, step 1: the lower end).
  //
  // Everything but phi depends on nu alone and is kept in the memo across calls at other
  // thrusts (support_memo): the node values, the error bounds' primer terms and nu's
  // integrals are the doubles this call would compute, and phi, the sums and the bounds
  // are formed from them at this T by the same expressions in the same order, so the
  // bound returned is the same double with or without the memo, and stays a proven bound.
  const double m0 = m_problem.mass_kg, flow = thrust_N / m_problem.exhaust_velocity_mps;
  const quadrature& q = *m_reach;
  support_memo local;
  support_memo& memo = memo_in ? *memo_in : local;
  if (memo.ready && !(memo.nu.array() == nu.array()).all()) memo = support_memo{};
  const double tf = m_problem.duration_s;
  const thrust_availability* available = m_problem.thrust_restricted() ? m_problem.availability.get() : nullptr;
  const auto used = [available](double t_s) { return available ? available->integral(0.0, t_s) : t_s; };
  if (!memo.ready) {
    memo.nu = nu;
    double peak = 0;
    for (std::size_t j = 0; j < q.t.size(); ++j) peak = std::max(peak, (q.m[j].transpose() * nu).norm());
    memo.peak = peak;
    memo.used_tf_s = used(tf);
    if (peak > 0 && std::isfinite(peak)) {
      // lambda with primer_map(t) lambda = k M(t)^T nu (M(t) = Phi(tf, t) B(t)).
      vec6 nu6 = vec6::Zero();
      nu6.head(m_nx) = nu.head(m_nx);
      memo.lambda = m_model->transition(tf, 0.0).transpose() * (nu6 / peak);
      memo.lambda_norm = memo.lambda.norm();
      // The pieces: the shooting's panels (1/32 revolution), split at nu's edges but
      // inside its penumbra spans.
      const double revolution_s = constants::two_pi / m_model->mean_motion();
      std::vector<double> bounds = available ? span_breaks(*available) : std::vector<double>{};
      const int panels = std::max(1, static_cast<int>(std::ceil(32 * tf / revolution_s)));
      for (int i = 0; i <= panels; ++i) bounds.push_back(tf * i / panels);
      std::sort(bounds.begin(), bounds.end());
      bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
      memo.bounds = std::move(bounds);
      if (available)
        for (const auto& p : available->pieces()) memo.nu_piece_used_end_s.push_back(used(p.t1_s));
    }
    memo.ready = true;
  }
  const double peak = memo.peak;
  if (!(peak > 0 && std::isfinite(peak)) || !(flow > 0)) return NAN;
  if (!(m0 - flow * memo.used_tf_s > 0)) return NAN;
  const vec6& lambda = memo.lambda;
  const double lambda_norm = memo.lambda_norm;
  // The piece [a, b]'s nu-only terms, formed on first use.
  const auto piece_at = [&](double a, double b) -> support_memo::piece& {
    const auto [it, inserted] = memo.pieces.try_emplace({a, b});
    support_memo::piece& e = it->second;
    if (inserted) {
      const double mid_s = 0.5 * (a + b);
      const thrust_availability::piece* p = available ? &available->pieces()[available->piece_index(mid_s)] : nullptr;
      if (p && p->kind == thrust_availability::level::none) {
        e.kind = 0;
      } else if (p && p->kind == thrust_availability::level::partial) {
        e.kind = 1;
        e.span_integral = penumbra_span_bound(*m_model, lambda, *available, a, b, 0);
        e.used_s = used(b);
      } else {
        e.kind = 2;
        e.used_s = used(mid_s);
      }
    }
    return e;
  };
  const auto factor = [&](const support_memo::piece& e) {
    piece_factor phi;
    if (e.kind == 0) return phi;
    if (e.kind == 1) return constant_factor(m0 / (m0 - flow * e.used_s));  // times nu
    phi.thrust_coefficient = 1;  // phi = m0 / m_on(t), m_on(t) = m(mid) - flow (t - mid)
    phi.thrust_N = m0;
    phi.mass_mid_kg = m0 - flow * e.used_s;
    phi.flow_kg_s = flow;
    return phi;
  };
  double value = 0, bound = 0, magnitude = 0;
  std::size_t pieces = 0;
  bool finite = true;
  // A piece's Gauss value of phi (s - 1) and its error bound (phi at its own middle).
  struct piece_sum {
    double value, error;
  };
  const auto gauss = [&](double a, double b) {
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    support_memo::piece& e = piece_at(a, b);
    if (!e.has_nodes) {
      for (std::size_t j = 0; j < gauss_nodes.size(); ++j)
        e.excess[j] = (m_model->primer_map(mid + half * gauss_nodes[j]) * lambda).norm() - 1;
      e.primer = gauss_primer_terms(*m_model, m_model->expand_primer(lambda, mid), lambda_norm, a, b);
      e.has_nodes = true;
    }
    const piece_factor phi = factor(e);
    double sum = 0;
    for (std::size_t j = 0; j < gauss_nodes.size(); ++j) {
      const double t = mid + half * gauss_nodes[j];
      sum += gauss_weights[j] * phi.value(t, mid) * e.excess[j];
    }
    const double error = gauss_error_bound(e.primer, gauss_piece{a, b, 0, 0.0}, phi);
    if (!std::isfinite(sum) || !std::isfinite(error)) finite = false;
    return piece_sum{half * sum, error};
  };
  // Halved while its bound exceeds 1e-11 of phi over it and halving at least halves
  // the bound (it does not where the rounding allowance, proportional to the length,
  // dominates), 40 levels at most.
  const auto add = [&](auto&& self, double a, double b, const piece_sum& whole, int depth) -> void {
    const double mid = 0.5 * (a + b);
    if (finite && depth < 40 && whole.error > 1e-11 * (b - a) * factor(piece_at(a, b)).value(mid, mid)) {
      const piece_sum left = gauss(a, mid), right = gauss(mid, b);
      if (finite && left.error + right.error < 0.5 * whole.error) {
        self(self, a, mid, left, depth + 1);
        self(self, mid, b, right, depth + 1);
        return;
      }
    }
    value += whole.value;
    magnitude += std::abs(whole.value);
    bound += whole.error;
    ++pieces;
  };
  const std::vector<double>& bounds = memo.bounds;
  for (std::size_t i = 0; i + 1 < bounds.size() && finite; ++i) {
    const double a = bounds[i], b = bounds[i + 1];
    if (!(b > a)) continue;
    const support_memo::piece& e = piece_at(a, b);
    if (e.kind == 1) {  // integral of phi s, whole
      const double span_value = factor(e).constant * e.span_integral;
      if (!std::isfinite(span_value)) finite = false;
      value += span_value;
      magnitude += std::abs(span_value);
      ++pieces;
    } else if (!factor(e).zero()) {
      add(add, a, b, gauss(a, b), 0);
    }
  }
  if (!finite) return NAN;
  // integral of phi: (m0 / flow) ln(m_on(a) / m_on(b)) on a full piece (on a partial one
  // it is in the span's bound above).
  const auto full_integral = [&](double a, double b, double used_b_s) {
    return (m0 / flow) * std::log1p(flow * (b - a) / (m0 - flow * used_b_s));
  };
  double phi_integral = 0;
  if (!available) {
    phi_integral = full_integral(0.0, tf, memo.used_tf_s);
  } else {
    const auto& nu_pieces = available->pieces();
    for (std::size_t i = 0; i < nu_pieces.size(); ++i) {
      const auto& p = nu_pieces[i];
      const double used_end_s = memo.nu_piece_used_end_s[i];
      if (p.kind == thrust_availability::level::full) phi_integral += full_integral(p.t0_s, p.t1_s, used_end_s);
    }
  }
  // The sums' rounding: (pieces + 8) ulps of their magnitudes (log1p's included).
  const double eps = std::numeric_limits<double>::epsilon();
  const double rounding = static_cast<double>(pieces + 8) * eps * (magnitude + phi_integral);
  return (value + bound + phi_integral + rounding) * peak * (1 + 4 * eps);
}

flown_certificate convex_companion::certify_flown(const vecx& nu, double umax, const flown_thrust& flown) const {
  // Delta-v - D(nu; d_flown) = integral of |u| - nu^T M u + umax max(0, s - 1), with
  // d_flown = integral of M u dt the change the flown control makes (weak duality,
  // model.md sec. 6). With u along the primer of costates proportional to nu, nu^T M u
  // = |u| s, so the integrand is |u| (1 - s) + umax max(0, s - 1): on a burn (|u| =
  // T/m <= umax) (T/m)(1 - s) where s <= 1 and (umax - T/m)(s - 1) where s > 1, on a
  // coast umax max(0, s - 1). Each node's value is >= 0, and so is the sum. The same
  // pass integrates max(0, s - 1) for D(nu) against the requested target.
  //
  // With a restricted thrust the relaxed problem bounds |u| by nu umax, the flown thrust
  // is nu T on burns, and every term of the integrand carries nu: 0 where nu = 0; on a
  // partial piece (a penumbra) each term is bounded by its value at nu = 1 with the
  // piece's lightest or heaviest mass (nu T/m <= T/m_lo; nu (umax - T/m) <= umax - T/m_hi,
  // umax = T/mf >= T/m), nu itself then bounded by the moments' bound on a penumbra span
  // (span_bound; `range` given) or by its largest value on each cut (largest_nu, next to
  // a root of s = 1): a larger gap and a smaller dual value, both still bounds.
  const std::vector<double>& switches = flown.switch_times_s;
  const thrust_availability* available = m_problem.thrust_restricted() ? m_problem.availability.get() : nullptr;
  const auto used = [available](double a, double b) { return available ? available->integral(a, b) : b - a; };
  std::vector<double> breaks = switches;
  if (available) {
    for (double e : span_breaks(*available)) breaks.push_back(e);
    std::sort(breaks.begin(), breaks.end());
  }
  // burned_before[k]: thrusting time (of full thrust: the integral of nu) before switch k.
  std::vector<double> burned_before(switches.size() + 1, 0.0);
  bool on = flown.on_at_start;
  double last = 0;
  for (std::size_t k = 0; k < switches.size(); ++k) {
    burned_before[k + 1] = burned_before[k] + (on ? used(last, switches[k]) : 0.0);
    last = switches[k];
    on = !on;
  }
  const double flow = flown.thrust_N / m_problem.exhaust_velocity_mps;  // [kg/s]
  const auto factors = [&](bool above, double mid_s, const std::array<double, 2>* range) {
    // Which flown arc the piece lies in: the pieces are split at every switch.
    const auto arc =
        static_cast<std::size_t>(std::upper_bound(switches.begin(), switches.end(), mid_s) - switches.begin());
    const bool burning = flown.on_at_start == (arc % 2 == 0);
    const thrust_availability::piece* piece = available ? &available->pieces()[available->piece_index(mid_s)] : nullptr;
    if (piece && piece->kind == thrust_availability::level::none)
      return std::array<piece_factor, 2>{piece_factor{}, piece_factor{}};
    const bool partial = piece && piece->kind == thrust_availability::level::partial;
    // nu <= weight on the piece, or the factor without nu on a span's range
    const double weight = partial && !range ? largest_nu(*piece, mid_s) : 1.0;
    const piece_factor excess = constant_factor(above ? weight : 0.0);
    if (!burning) return std::array<piece_factor, 2>{constant_factor(above ? weight * umax : 0.0), excess};
    const double arc_start = arc == 0 ? 0.0 : switches[arc - 1];
    if (partial) {
      const double from_s = range ? (*range)[0] : piece->t0_s, to_s = range ? (*range)[1] : piece->t1_s;
      const double heaviest_kg =
          m_problem.mass_kg - flow * (burned_before[arc] + used(arc_start, std::max(arc_start, from_s)));
      const double lightest_kg = m_problem.mass_kg - flow * (burned_before[arc] + used(arc_start, to_s));
      return std::array<piece_factor, 2>{
          constant_factor(weight * (above ? umax - flown.thrust_N / heaviest_kg : flown.thrust_N / lightest_kg)),
          excess};
    }
    piece_factor gap;  // above: umax - T/m(t); below: T/m(t)
    gap.constant = above ? umax : 0.0;
    gap.thrust_coefficient = above ? -1.0 : 1.0;
    gap.thrust_N = flown.thrust_N;
    gap.flow_kg_s = flow;
    gap.mass_mid_kg = m_problem.mass_kg - flow * (burned_before[arc] + used(arc_start, mid_s));
    return std::array<piece_factor, 2>{gap, excess};
  };
  const piece_integrals integrals = integrate_pieces(nu, breaks, factors);
  flown_certificate out;
  out.gap_mps = integrals.value(0) + integrals.error_bound(0);
  const dual_lower_bound bound = lower_bound_from(nu, umax, integrals.value(1), integrals.error_bound(1));
  out.dual_value_mps = bound.value_mps;
  out.quadrature_error_mps = bound.quadrature_error_mps;
  return out;
}

void certify(const transfer_problem& problem, const convex_companion& companion, const shooting_problem& shooting,
             const shooting_costates& costates, const dual_solution& dual, solve_result& r) {
  // Certified lower bound: with |u| <= T/mf the problem is a relaxation of the exact
  // one (m(t) >= mf), so any nu gives D(nu) <= optimal delta-v. nu candidates: the
  // converged costates (nu = c lambda(tf) / mf) and the companion's optimum.
  const double umax_relaxed = problem.thrust_N / r.final_mass_kg;
  vecx nu = (problem.exhaust_velocity_mps / r.final_mass_kg) *
            (shooting.model().transition(problem.duration_s, 0.0).transpose().inverse() * costates.lambda0)
                .head(problem.dimension);
  // The gap of the transfer flown, against the cheapest transfer to where it lands (it
  // misses the target by up to the Newton tolerance): Delta-v - D(nu; d_flown) as the
  // integral of a non-negative function, never negative. Against the requested target
  // instead, Delta-v - dual_bound differs from it by nu^T (terminal error), which near
  // the free drift (Delta-v ~ 4e-4 m/s, 1e-6 m off) is -1.6e-6 of Delta-v: a negative
  // "gap" that said nothing about optimality.
  const flown_certificate certificate =
      companion.certify_flown(nu, umax_relaxed, {r.thrust_on_at_start, r.switch_times_s, problem.thrust_N});
  r.dual_bound_mps = certificate.dual_value_mps;
  r.dual_bound_error_mps = certificate.quadrature_error_mps;
  if (dual.ok) {
    const dual_lower_bound companion_bound = companion.exact_value(dual.nu, umax_relaxed);
    if (companion_bound.value_mps > r.dual_bound_mps) {
      r.dual_bound_mps = companion_bound.value_mps;
      r.dual_bound_error_mps = companion_bound.quadrature_error_mps;
    }
  }
  r.optimality_gap = certificate.gap_mps / r.delta_v_mps;
}

}  // namespace roeopt
