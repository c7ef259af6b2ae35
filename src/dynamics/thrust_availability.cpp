#include "dynamics/thrust_availability.hpp"

#include "core/gauss_legendre.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roeopt {
namespace {

// The shooting's 8-point Gauss-Legendre rule (core/gauss_legendre.hpp).
constexpr const std::array<double, 8>& nodes = gauss_nodes;
constexpr const std::array<double, 8>& weights = gauss_weights;

std::array<double, 8> legendre_values(double x) {
  std::array<double, 8> p{};
  p[0] = 1;
  p[1] = x;
  for (std::size_t j = 1; j + 1 < 8; ++j) {
    const double jd = static_cast<double>(j);
    p[j + 1] = ((2 * jd + 1) * x * p[j] - jd * p[j - 1]) / (jd + 1);
  }
  return p;
}

// Coefficients c_j = (2j + 1)/2 sum_k w_k P_j(x_k) f(x_k): the interpolant at the nodes.
std::array<double, 8> legendre_fit(const std::array<double, 8>& values) {
  std::array<double, 8> c{};
  for (std::size_t k = 0; k < 8; ++k) {
    const auto p = legendre_values(nodes[k]);
    for (std::size_t j = 0; j < 8; ++j)
      c[j] += (2.0 * static_cast<double>(j) + 1.0) / 2.0 * weights[k] * p[j] * values[k];
  }
  return c;
}

// Fits the profile on [t0, t1], whose end values f0 and f1 the caller has (the parent's
// ends and its split point: shared, not re-evaluated), and splits until the series is
// within fit_tolerance at the checks (the ends and the nodes' midpoints). The lit fraction
// has a (t - t_edge)^(3/2) onset at each end of a penumbra, so a failing piece is mostly
// wrong at one end: it is then split a quarter of the way from that end, grading the
// pieces by 4 rather than 2 toward the edge (a 10-s penumbra takes 10 pieces instead of
// 16); when neither end is twice as wrong as the other, at the middle. Pieces narrower
// than min_width_s (the span / 2^12, the depth-12 bisection's leaf) are kept as they are.
void fit_recursive(const std::function<double(double)>& profile, double t0, double t1, double f0, double f1,
                   double min_width_s, std::vector<thrust_availability::piece>& out) {
  const double half = 0.5 * (t1 - t0), mid = 0.5 * (t0 + t1);
  std::array<double, 8> values{};
  for (std::size_t k = 0; k < 8; ++k) values[k] = profile(mid + half * nodes[k]);
  thrust_availability::piece p;
  p.t0_s = t0;
  p.t1_s = t1;
  p.kind = thrust_availability::level::partial;
  p.legendre = legendre_fit(values);
  // The checks' errors on the left half (x < 0: t0 and the first three midpoints), the
  // right half (t1 and the last three) and at the centre midpoint (k = 3, which is `mid`
  // itself: the nodes are symmetric, so nodes[3] + nodes[4] is exactly 0).
  double left = std::abs(p.value(t0) - f0), right = std::abs(p.value(t1) - f1);
  for (std::size_t k = 0; k + 1 < 8; ++k) {
    if (k == 3) continue;
    const double t = mid + half * 0.5 * (nodes[k] + nodes[k + 1]);
    double& side = k < 3 ? left : right;
    side = std::max(side, std::abs(p.value(t) - profile(t)));
  }
  const bool splittable = t1 - t0 > min_width_s;
  const double split = left > 2 * right ? t0 + 0.25 * (t1 - t0) : right > 2 * left ? t1 - 0.25 * (t1 - t0) : mid;
  // The centre check decides only whether a piece whose sides pass is split; a split at
  // the middle takes its value as the split point's. A piece split at a quarter for a
  // failing side needs neither, nor does a piece too narrow to split: one evaluation
  // fewer each, the same pieces.
  const bool sides_fail = std::max(left, right) > thrust_availability::fit_tolerance;
  double f_split = 0;
  bool split_here = splittable && sides_fail;
  if (splittable && !(split_here && split != mid)) {
    f_split = profile(mid);
    if (!split_here) split_here = std::abs(p.value(mid) - f_split) > thrust_availability::fit_tolerance;
  }
  if (split_here) {
    if (split != mid) f_split = profile(split);
    fit_recursive(profile, t0, split, f0, f_split, min_width_s, out);
    fit_recursive(profile, split, t1, f_split, f1, min_width_s, out);
    return;
  }
  out.push_back(p);
}

// series_range's tables, formed once: P_j's monomial coefficients in x (Bonnet's
// recurrence; small dyadic rationals, exact) and the binomial coefficients C(i, k).
constexpr std::size_t series_terms = 8;  // coefficients of the degree-7 series
struct bernstein_tables {
  std::array<std::array<double, series_terms>, series_terms> legendre_monomials{}, binomial{};
  bernstein_tables() {
    constexpr std::size_t n = series_terms;
    legendre_monomials[0][0] = 1;
    legendre_monomials[1][1] = 1;
    for (std::size_t j = 1; j + 1 < n; ++j) {
      const double jd = static_cast<double>(j);
      for (std::size_t i = 0; i < n; ++i) {
        double v = -jd * legendre_monomials[j - 1][i];
        if (i > 0) v += (2 * jd + 1) * legendre_monomials[j][i - 1];
        legendre_monomials[j + 1][i] = v / (jd + 1);
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      binomial[i][0] = binomial[i][i] = 1;
      for (std::size_t k = 1; k < i; ++k) binomial[i][k] = binomial[i - 1][k - 1] + binomial[i - 1][k];
    }
  }
};
const bernstein_tables& series_tables() {
  static const bernstein_tables tables;
  return tables;
}

bool same_constant(const thrust_availability::piece& a, const thrust_availability::piece& b) {
  return a.kind == b.kind && a.kind != thrust_availability::level::partial;
}

}  // namespace

double thrust_availability::piece::value(double t_s) const { return std::clamp(series(t_s), 0.0, 1.0); }

double thrust_availability::piece::series(double t_s) const {
  switch (kind) {
    case level::full: return 1.0;
    case level::none: return 0.0;
    case level::partial: break;
  }
  const double x = t1_s > t0_s ? std::clamp(2.0 * (t_s - t0_s) / (t1_s - t0_s) - 1.0, -1.0, 1.0) : 0.0;
  const auto p = legendre_values(x);
  double v = 0;
  for (std::size_t j = 0; j < 8; ++j) v += legendre[j] * p[j];
  return v;
}

double thrust_availability::piece::integral(double a_s, double b_s) const {
  if (kind == level::none || !(b_s > a_s)) return 0.0;
  if (kind == level::full) return b_s - a_s;
  return antiderivative(b_s) - antiderivative(a_s);
}

double thrust_availability::piece::antiderivative(double t) const {
  // The series' antiderivative, sum_j c_j (P_{j+1} - P_{j-1}) / (2j + 1) (x + 1 for j = 0):
  // closed form, the clamp of value() aside (the series stays within fit_tolerance of [0, 1]).
  const double half = 0.5 * (t1_s - t0_s);
  const double x = half > 0 ? std::clamp((t - t0_s) / half - 1.0, -1.0, 1.0) : 0.0;
  double p_prev = 1, p = x, sum = legendre[0] * (x + 1);
  for (std::size_t j = 1; j < 8; ++j) {
    const double jd = static_cast<double>(j);
    const double next = ((2.0 * jd + 1.0) * x * p - jd * p_prev) / (jd + 1.0);
    sum += legendre[j] * ((next - p_prev) / (2.0 * jd + 1.0));
    p_prev = p;
    p = next;
  }
  return half * sum;
}

std::array<double, 2> thrust_availability::piece::series_range(double a_s, double b_s) const {
  if (kind == level::full) return {1.0, 1.0};
  if (kind == level::none) return {0.0, 0.0};
  constexpr std::size_t n = series_terms;
  const auto& legendre_monomials = series_tables().legendre_monomials;
  const auto& binomial = series_tables().binomial;
  const double width = t1_s - t0_s;
  const double xa = width > 0 ? std::clamp(2.0 * (a_s - t0_s) / width - 1.0, -1.0, 1.0) : 0.0;
  const double xb = width > 0 ? std::clamp(2.0 * (b_s - t0_s) / width - 1.0, -1.0, 1.0) : 0.0;
  const double d = xb - xa;
  // The series in u in [0, 1], x = xa + d u, as monomials in u, then as Bernstein
  // coefficients b_k = sum_{i <= k} C(k, i) / C(7, i) a_i; every step done again on the
  // terms' magnitudes gives `size`, the largest any intermediate sum can be.
  std::array<double, n> monomial{}, monomial_size{};
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i) {
      monomial[i] += legendre[j] * legendre_monomials[j][i];
      monomial_size[i] += std::abs(legendre[j] * legendre_monomials[j][i]);
    }
  std::array<double, n> shifted{}, shifted_size{};
  // xa^m and d^m, m = 0..7: each power once (the same std::pow as term by term).
  std::array<double, n> xa_power{}, d_power{};
  for (std::size_t m = 0; m < n; ++m) {
    xa_power[m] = std::pow(xa, static_cast<double>(m));
    d_power[m] = std::pow(d, static_cast<double>(m));
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k <= i; ++k) {
      const double factor = binomial[i][k] * xa_power[i - k] * d_power[k];
      shifted[k] += monomial[i] * factor;
      shifted_size[k] += monomial_size[i] * std::abs(factor);
    }
  double lower = INFINITY, upper = -INFINITY, size = 0;
  for (std::size_t k = 0; k < n; ++k) {
    double bernstein = 0, bernstein_size = 0;
    for (std::size_t i = 0; i <= k; ++i) {
      const double factor = binomial[k][i] / binomial[n - 1][i];
      bernstein += factor * shifted[i];
      bernstein_size += factor * shifted_size[i];
    }
    lower = std::min(lower, bernstein);
    upper = std::max(upper, bernstein);
    size = std::max(size, bernstein_size);
  }
  // Each coefficient is a chain of at most ~3 x 8 roundings (the monomials, the shift with
  // its powers, the Bernstein sum), each at most eps of `size`: 64 eps of it covers them.
  const double rounding = 64 * std::numeric_limits<double>::epsilon() * size;
  return {lower - rounding, upper + rounding};
}

thrust_availability::thrust_availability(double duration_s) : m_duration_s(duration_s) {
  m_pieces.push_back({0.0, duration_s, level::full, {}});
  set_cumulative();
}

thrust_availability::thrust_availability(double duration_s, std::vector<piece> pieces) : m_duration_s(duration_s) {
  if (pieces.empty()) throw std::invalid_argument("thrust_availability: no pieces");
  double t = 0;
  for (const piece& p : pieces) {
    if (!(p.t0_s == t && p.t1_s >= p.t0_s))
      throw std::invalid_argument("thrust_availability: pieces must cover [0, tf] in order, from t = " +
                                  std::to_string(t));
    t = p.t1_s;
    if (p.t1_s == p.t0_s) continue;  // empty: dropped
    if (!m_pieces.empty() && same_constant(m_pieces.back(), p))
      m_pieces.back().t1_s = p.t1_s;
    else
      m_pieces.push_back(p);
  }
  if (t != duration_s || m_pieces.empty()) throw std::invalid_argument("thrust_availability: pieces must end at tf");
  set_cumulative();
}

void thrust_availability::set_cumulative() {
  m_cumulative.assign(m_pieces.size() + 1, 0.0);
  for (std::size_t i = 0; i < m_pieces.size(); ++i)
    m_cumulative[i + 1] = m_cumulative[i] + m_pieces[i].integral(m_pieces[i].t0_s, m_pieces[i].t1_s);
}

std::vector<thrust_availability::piece> thrust_availability::fit_partial(const std::function<double(double)>& profile,
                                                                         double t0_s, double t1_s) {
  std::vector<piece> out;
  if (t1_s > t0_s) fit_recursive(profile, t0_s, t1_s, profile(t0_s), profile(t1_s), (t1_s - t0_s) / 4096.0, out);
  return out;
}

std::size_t thrust_availability::piece_index(double t_s) const {
  // The first piece whose end is beyond t (the later one at an edge).
  const auto it =
      std::upper_bound(m_pieces.begin(), m_pieces.end(), t_s, [](double t, const piece& p) { return t < p.t1_s; });
  return it == m_pieces.end() ? m_pieces.size() - 1 : static_cast<std::size_t>(it - m_pieces.begin());
}

double thrust_availability::at(double t_s) const {
  return m_pieces[piece_index(std::clamp(t_s, 0.0, m_duration_s))].value(t_s);
}

std::size_t thrust_availability::piece_index(double t_s, std::size_t hint) const {
  // piece_index(t) is i exactly when t0(i) <= t < t1(i), without the lower test for the
  // first piece and the upper one for the last: the pieces are contiguous (t0(i) is
  // t1(i - 1), the constructor's check) and their ends increase. Written with `<` only,
  // as the search compares, so that a NaN lands in the last piece as there.
  const std::size_t last = m_pieces.size() - 1;
  const auto holds = [&](std::size_t i) {
    return (i == 0 || !(t_s < m_pieces[i].t0_s)) && (i == last || t_s < m_pieces[i].t1_s);
  };
  if (hint <= last) {
    if (holds(hint)) return hint;
    if (hint < last && holds(hint + 1)) return hint + 1;
    if (hint > 0 && holds(hint - 1)) return hint - 1;
  }
  return piece_index(t_s);
}

double thrust_availability::at(double t_s, std::size_t& hint) const {
  hint = piece_index(std::clamp(t_s, 0.0, m_duration_s), hint);
  return m_pieces[hint].value(t_s);
}

std::vector<double> thrust_availability::edges_s() const {
  std::vector<double> edges;
  for (std::size_t i = 1; i < m_pieces.size(); ++i) edges.push_back(m_pieces[i].t0_s);
  return edges;
}

double thrust_availability::integral(double t0_s, double t1_s) const {
  if (!(t1_s > t0_s)) return 0.0;
  // From the pieces' prefix sums: O(log n) whatever the span.
  const auto cumulative = [&](double t) {
    const std::size_t i = piece_index(t);
    const piece& p = m_pieces[i];
    return m_cumulative[i] + p.integral(p.t0_s, std::clamp(t, p.t0_s, p.t1_s));
  };
  return cumulative(t1_s) - cumulative(t0_s);
}

thrust_availability thrust_availability::combined(const thrust_availability& other) const {
  if (other.m_duration_s != m_duration_s)
    throw std::invalid_argument("thrust_availability::combined: different durations");
  std::vector<double> cuts = {0.0, m_duration_s};
  for (double e : edges_s()) cuts.push_back(e);
  for (double e : other.edges_s()) cuts.push_back(e);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  std::vector<piece> out;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = cuts[i], b = cuts[i + 1], mid = 0.5 * (a + b);
    const piece& p = m_pieces[piece_index(mid)];
    const piece& q = other.m_pieces[other.piece_index(mid)];
    if (p.kind == level::none || q.kind == level::none) {
      out.push_back({a, b, level::none, {}});
    } else if (p.kind == level::full && q.kind == level::full) {
      out.push_back({a, b, level::full, {}});
    } else {
      const auto product = [&p, &q](double t) { return p.value(t) * q.value(t); };
      for (const piece& f : fit_partial(product, a, b)) out.push_back(f);
    }
  }
  return thrust_availability(m_duration_s, std::move(out));
}

std::vector<std::array<std::size_t, 2>> thrust_availability::partial_runs() const {
  std::vector<std::array<std::size_t, 2>> runs;
  for (std::size_t i = 0; i < m_pieces.size(); ++i) {
    if (m_pieces[i].kind != level::partial) continue;
    if (!runs.empty() && runs.back()[1] + 1 == i)
      runs.back()[1] = i;
    else
      runs.push_back({i, i});
  }
  return runs;
}

std::vector<std::array<double, 2>> thrust_availability::available_intervals() const {
  std::vector<std::array<double, 2>> out;
  for (const piece& p : m_pieces) {
    if (p.kind == level::none) continue;
    if (!out.empty() && out.back()[1] == p.t0_s)
      out.back()[1] = p.t1_s;
    else
      out.push_back({p.t0_s, p.t1_s});
  }
  return out;
}

std::vector<std::array<double, 2>> thrust_availability::unavailable_intervals() const {
  std::vector<std::array<double, 2>> out;
  for (const piece& p : m_pieces)
    if (p.kind == level::none) out.push_back({p.t0_s, p.t1_s});  // none pieces never touch (merged)
  return out;
}

std::vector<std::array<double, 2>> thrust_availability::clip(
    const std::vector<std::array<double, 2>>& intervals) const {
  std::vector<std::array<double, 2>> out;
  const auto windows = available_intervals();
  for (const auto& interval : intervals)
    for (const auto& window : windows) {
      const double a = std::max(interval[0], window[0]), b = std::min(interval[1], window[1]);
      if (b > a) out.push_back({a, b});
    }
  return out;
}

}  // namespace roeopt
