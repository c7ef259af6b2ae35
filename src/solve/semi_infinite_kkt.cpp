#include "solve/semi_infinite_kkt.hpp"

#include <algorithm>
#include <cmath>

#include "core/types.hpp"

namespace roeopt {

// Newton on the optimality conditions (of the impulsive transfer: model.md sec. 6):
//   sum_k a_k G_k^T p_k = c            (primal feasibility with dv_k = a_k p_k)
//   |p_k|^2 = 1                         (impulses where the primer bound is tight)
//   p_k . p_k' = 0  for free interior k (the bound is a maximum in time, s, there)
// unknowns x, a_k, s_k. Steps by complete orthogonal decomposition, so a primal that
// is not unique (more tight points than needed) still gives the minimum-norm step.
bool kkt_newton(const cone_family& family, const cone_vector& c, cone_vector& x, std::vector<tight_point>& points,
                int max_iter, int& iterations) {
  const int dim = family.cols();
  const int k_count = static_cast<int>(points.size());
  auto residual = [&](const cone_vector& xv, const std::vector<tight_point>& cv) {
    vecx f = vecx::Zero(dim + k_count + k_count);
    int row = dim + k_count;
    cone_vector sum = -c;
    for (int k = 0; k < k_count; ++k) {
      const cone_matrix g = family.g(cv[k].s);
      const cone_point p = g * xv;
      sum += cv[k].a * (g.transpose() * p);
      f(dim + k) = p.squaredNorm() - 1.0;
      if (cv[k].s_free) f(row++) = p.dot(family.dg(cv[k].s) * xv);
    }
    f.head(dim) = sum;
    return vecx(f.head(row));
  };
  for (int it = 0; it < max_iter; ++it) {
    const vecx f = residual(x, points);
    if (f.lpNorm<Eigen::Infinity>() < 1e-14) return true;
    int free_count = 0;
    for (const auto& cd : points) free_count += cd.s_free ? 1 : 0;
    const int unknowns = dim + k_count + free_count;
    matx jac = matx::Zero(f.size(), unknowns);
    int free_col = dim + k_count, free_row = dim + k_count;
    for (int k = 0; k < k_count; ++k) {
      const cone_matrix g = family.g(points[k].s), g1 = family.dg(points[k].s), g2 = family.ddg(points[k].s);
      const cone_point p = g * x, p1 = g1 * x, p2 = g2 * x;
      const double a = points[k].a;
      jac.block(0, 0, dim, dim) += a * (g.transpose() * g);
      jac.block(0, dim + k, dim, 1) = g.transpose() * p;
      jac.block(dim + k, 0, 1, dim) = 2.0 * p.transpose() * g;
      if (points[k].s_free) {
        jac.block(0, free_col, dim, 1) = a * (g1.transpose() * p + g.transpose() * p1);
        jac(dim + k, free_col) = 2.0 * p.dot(p1);
        jac.block(free_row, 0, 1, dim) = p1.transpose() * g + p.transpose() * g1;
        jac(free_row, free_col) = p1.squaredNorm() + p.dot(p2);
        ++free_col;
        ++free_row;
      }
    }
    const vecx step = -jac.completeOrthogonalDecomposition().solve(f);
    std::vector<std::array<double, 2>> segments;
    segments.reserve(points.size());
    for (const auto& cd : points) segments.push_back(family.segment_of(cd.s));
    if (!step.allFinite()) return false;
    const double f0 = f.norm();
    double alpha = 1.0;
    bool accepted = false;
    for (int ls = 0; ls < 40; ++ls) {
      cone_vector xt = x + alpha * step.head(dim);
      std::vector<tight_point> ct = points;
      int col = dim + k_count;
      for (int k = 0; k < k_count; ++k) {
        ct[k].a += alpha * step(dim + k);
        if (ct[k].s_free) ct[k].s = std::clamp(ct[k].s + alpha * step(col++), segments[k][0], segments[k][1]);
      }
      const double f1 = residual(xt, ct).norm();
      if (f1 < (1.0 - 1e-4 * alpha) * f0 || (alpha < 1e-3 && f1 < f0)) {
        x = xt;
        points = ct;
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    ++iterations;
    if (!accepted) return f.lpNorm<Eigen::Infinity>() < 1e-12;
    // A point driven onto an end of its segment stays there: the maximum is then one-sided.
    for (std::size_t k = 0; k < points.size(); ++k)
      if (points[k].s_free && (points[k].s <= segments[k][0] || points[k].s >= segments[k][1]))
        points[k].s_free = false;
  }
  return residual(x, points).lpNorm<Eigen::Infinity>() < 1e-12;
}

// The active-set corrections of exchange_active_set (explained in semi_infinite_kkt.hpp).
bool merge_coincident(std::vector<tight_point>& points) {
  std::sort(points.begin(), points.end(), [](const tight_point& l, const tight_point& r) { return l.s < r.s; });
  std::vector<tight_point> merged;
  for (const auto& cd : points) {
    if (!merged.empty() && std::abs(cd.s - merged.back().s) < 1e-9)
      merged.back().a += cd.a;
    else
      merged.push_back(cd);
  }
  const bool had_merge = merged.size() != points.size();
  points = merged;
  return had_merge;
}

bool drop_most_negative(std::vector<tight_point>& points) {
  double sum = 0;
  for (const auto& cd : points) sum += std::abs(cd.a);
  auto most_negative = std::min_element(points.begin(), points.end(),
                                        [](const tight_point& l, const tight_point& r) { return l.a < r.a; });
  if (most_negative != points.end() && most_negative->a < -1e-12 * sum) {
    points.erase(most_negative);
    return true;
  }
  return false;
}

}  // namespace roeopt
