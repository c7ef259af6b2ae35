#include "solve/impulsive_dual.hpp"

#include <algorithm>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <limits>

#include "core/constants.hpp"

namespace roeopt::impulsive_dual {

std::array<double, 2> scaled_dual::segment_of(double phi) const {
  std::array<double, 2> nearest = m_segments.empty() ? std::array<double, 2>{0.0, 0.0} : m_segments.front();
  double distance = std::numeric_limits<double>::infinity();
  for (const auto& segment : m_segments) {
    const double d = phi < segment[0] ? segment[0] - phi : phi > segment[1] ? phi - segment[1] : 0.0;
    if (d < distance) {
      distance = d;
      nearest = segment;
    }
  }
  return nearest;
}

bool scaled_dual::available(double phi) const {
  return std::any_of(m_segments.begin(), m_segments.end(),
                     [phi](const std::array<double, 2>& segment) { return phi >= segment[0] && phi <= segment[1]; });
}

namespace {

// The local maxima on one segment [lo, hi]: the grid's spacing is at most that of
// points_per_rev over a revolution, so a short segment (a lit gap between two shadows)
// is searched as finely as a long one.
void segment_maxima(const scaled_dual& model, const nvec& x, int points_per_rev, double tol_phi, double lo, double hi,
                    std::vector<primer_maximum>& out) {
  auto slope = [&](double phi) { return model.half_slope(x, phi); };
  if (!(hi > lo)) {  // a single point: a maximum of the norm on it
    out.push_back({lo, std::sqrt(model.primer_sq(x, lo)), 0.0, true});
    return;
  }
  const int cells = std::max(8, static_cast<int>(std::ceil((hi - lo) / constants::two_pi * points_per_rev)));
  const double h = (hi - lo) / cells;
  double a = lo, fa = slope(lo);
  if (fa <= 0) out.push_back({lo, std::sqrt(model.primer_sq(x, lo)), 0.0, true});
  for (int i = 1; i <= cells; ++i) {
    const double b = i == cells ? hi : lo + i * h;
    const double fb = slope(b);
    if (fa > 0 && fb <= 0) {
      double root = b;
      double width = 0;
      if (fb < 0) {
        boost::uintmax_t max_iter = 200;
        const auto r = boost::math::tools::toms748_solve(
            slope, a, b, fa, fb, [tol_phi](double l, double u) { return std::abs(u - l) <= tol_phi; }, max_iter);
        root = 0.5 * (r.first + r.second);
        width = r.second - r.first;
      }
      if (i < cells || fb < 0) out.push_back({root, std::sqrt(model.primer_sq(x, root)), width, false});
    }
    a = b;
    fa = fb;
  }
  if (fa >= 0) out.push_back({hi, std::sqrt(model.primer_sq(x, hi)), 0.0, true});
}

}  // namespace

std::vector<primer_maximum> local_maxima(const scaled_dual& model, const nvec& x, int points_per_rev, double tol_phi) {
  std::vector<primer_maximum> out;
  for (const auto& segment : model.segments())
    segment_maxima(model, x, points_per_rev, tol_phi, segment[0], segment[1], out);
  return out;
}

double largest(const std::vector<primer_maximum>& maxima) {
  double v = 0;
  for (const auto& m : maxima) v = std::max(v, m.value);
  return v;
}

}  // namespace roeopt::impulsive_dual
