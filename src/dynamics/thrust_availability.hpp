#pragma once
// The thrust available over a transfer as a fraction nu(t) in [0, 1] of T_max: 1 in
// sunlight, 0 in the Earth's umbra, the lit fraction of the solar disc in the penumbra
// (dynamics/eclipse.hpp), or any other known function of time (an operations window).
// With it Pontryagin's principle gives T = nu(t) T_max where S > 0 and T = 0 elsewhere
// (model.md sec. 4 with T_max replaced by nu T_max; S itself is unchanged), so every part
// of a solve weights the thrust by nu and treats the pieces' edges as switch points whose
// times are fixed (they do not depend on the costates: no Leibniz term).
//
// nu is piecewise between sorted fixed edges in [0, tf]: a piece is full (nu = 1), none
// (nu = 0) or partial, where nu is a degree-7 Legendre series on the piece, fitted to the
// profile it stands for within fit_tolerance (fit_partial subdivides until it is): a
// polynomial piece is what the shooting's 8-point Gauss rule integrates to rounding once
// its panels are split at the edges (ocp/burn_quadrature.cpp).
#include <array>
#include <functional>
#include <vector>

namespace roeopt {

class thrust_availability {
 public:
  enum class level { none, partial, full };
  struct piece {
    double t0_s = 0, t1_s = 0;
    level kind = level::full;
    // nu on a partial piece: sum_j legendre[j] P_j(x), x = 2 (t - t0) / (t1 - t0) - 1.
    std::array<double, 8> legendre{};
    double value(double t_s) const;
    // The series itself at t, unclamped (value() clamps it to [0, 1]): what the integrals,
    // the product weights and the proven bounds take; 1 or 0 on full and none pieces.
    double series(double t_s) const;
    // integral of nu from a to b inside the piece [s]: exact on full and none pieces, the
    // series' closed-form antiderivative on partial ones.
    double integral(double a_s, double b_s) const;
    // On a partial piece, the series' antiderivative at t (0 at t0): integral(a, b) is
    // antiderivative(b) - antiderivative(a) for a < b, so a caller integrating from one
    // start to many ends forms the start's once.
    double antiderivative(double t_s) const;
    // Proven bounds {lower, upper} on the series itself (unclamped: value() clamps it to
    // [0, 1]) over [a_s, b_s] inside the piece: the extremes of its Bernstein coefficients
    // on that interval (a polynomial lies within the hull of its Bernstein coefficients),
    // widened by their rounding. Full and none pieces give their constant. The fit meets
    // fit_tolerance only at its checks, so between them only this bounds the series.
    std::array<double, 2> series_range(double a_s, double b_s) const;
  };
  // The largest error of a partial piece's series against its profile at the checks
  // fit_partial makes (the 8 nodes' midpoints and the ends): 1e-6 of T_max, 1e-5 s of
  // thrust over a 10-s penumbra, far below the lit-fraction model's own accuracy.
  static constexpr double fit_tolerance = 1e-6;

  // Always full over [0, duration_s].
  explicit thrust_availability(double duration_s);
  // From pieces covering [0, duration_s] in order, each starting where the previous
  // ended (throws std::invalid_argument otherwise); adjacent full or none pieces merge.
  thrust_availability(double duration_s, std::vector<piece> pieces);

  // Partial pieces over [t0_s, t1_s] whose series follow `profile` (values in [0, 1])
  // within fit_tolerance: split until they do (graded toward the end that is worse), down
  // to pieces of the span / 2^12.
  static std::vector<piece> fit_partial(const std::function<double(double)>& profile, double t0_s, double t1_s);

  double duration_s() const { return m_duration_s; }
  const std::vector<piece>& pieces() const { return m_pieces; }
  // nu(t) for t in [0, tf] (clamped there), in [0, 1]; at an edge, the later piece's value.
  double at(double t_s) const;
  // The piece t is in (the later one at an edge).
  std::size_t piece_index(double t_s) const;
  // The same piece, found from a guess: `hint` (say the index an earlier call returned)
  // and its two neighbours are tried before the search, so that a caller stepping
  // through time (a propagation's right-hand side) pays a comparison or two, not a
  // binary search. Equal to piece_index(t_s) for every t and every hint.
  std::size_t piece_index(double t_s, std::size_t hint) const;
  // at(t_s) with its piece found from `hint`, which is then set to that piece's index.
  double at(double t_s, std::size_t& hint) const;
  // The interior edges between pieces, sorted, inside (0, tf).
  std::vector<double> edges_s() const;
  // True when nu = 1 on the whole of [0, tf] (the problem without any restriction).
  bool always_full() const { return m_pieces.size() == 1 && m_pieces.front().kind == level::full; }
  // The product of two availabilities over the same duration (shadows times operations
  // windows); partial products are refitted by fit_partial.
  thrust_availability combined(const thrust_availability& other) const;
  // integral of nu from t0 to t1 [s] (t0 <= t1 inside [0, tf]), from prefix sums of the
  // pieces' integrals (piece::integral).
  double integral(double t0_s, double t1_s) const;
  // The runs of consecutive partial pieces (one penumbra pass each) as [first, last]
  // piece indices: a run is the span the shooting integrates as one panel and the
  // certificate bounds as one piece.
  std::vector<std::array<std::size_t, 2>> partial_runs() const;
  // The maximal intervals where nu > 0, and where nu = 0, as [start, end] pairs.
  std::vector<std::array<double, 2>> available_intervals() const;
  std::vector<std::array<double, 2>> unavailable_intervals() const;
  // intervals (sorted, disjoint) intersected with {nu > 0}: the thrust arcs of a burn
  // pattern once nu clips them.
  std::vector<std::array<double, 2>> clip(const std::vector<std::array<double, 2>>& intervals) const;

 private:
  void set_cumulative();

  double m_duration_s;
  std::vector<piece> m_pieces;
  std::vector<double> m_cumulative;  // integral of nu up to each piece's start, then to tf
};

}  // namespace roeopt
