#include "solve/impulsive_dual.hpp"

#include <algorithm>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>

#include "core/constants.hpp"

namespace roeopt::impulsive_dual {

// All local maxima of |G(phi) x| on [0, phi_f]: sign changes + to - of p . p' on a
// fine grid, each refined by TOMS 748 until its bracket is narrower than tol_phi.
// A sign change of a continuous function guarantees a root inside the final bracket.
std::vector<primer_maximum> local_maxima(const scaled_dual& model, const nvec& x, int points_per_rev, double tol_phi) {
  const double phi_f = model.phi_final();
  const int cells = std::max(8, static_cast<int>(std::ceil(phi_f / constants::two_pi * points_per_rev)));
  const double h = phi_f / cells;
  std::vector<primer_maximum> out;
  auto slope = [&](double phi) { return model.half_slope(x, phi); };
  double a = 0, fa = slope(0.0);
  if (fa <= 0) out.push_back({0.0, std::sqrt(model.primer_sq(x, 0.0)), 0.0, true});
  for (int i = 1; i <= cells; ++i) {
    const double b = i == cells ? phi_f : i * h;
    const double fb = slope(b);
    if (fa > 0 && fb <= 0) {
      double root = b;
      double width = 0;
      if (fb < 0) {
        boost::uintmax_t max_iter = 200;
        const auto r = boost::math::tools::toms748_solve(
            slope, a, b, fa, fb, [tol_phi](double lo, double hi) { return std::abs(hi - lo) <= tol_phi; }, max_iter);
        root = 0.5 * (r.first + r.second);
        width = r.second - r.first;
      }
      if (i < cells || fb < 0) out.push_back({root, std::sqrt(model.primer_sq(x, root)), width, false});
    }
    a = b;
    fa = fb;
  }
  if (fa >= 0) out.push_back({phi_f, std::sqrt(model.primer_sq(x, phi_f)), 0.0, true});
  return out;
}

double largest(const std::vector<primer_maximum>& maxima) {
  double v = 0;
  for (const auto& m : maxima) v = std::max(v, m.value);
  return v;
}

}  // namespace roeopt::impulsive_dual
