#include "solve/nnls.hpp"

#include <algorithm>
#include <vector>

namespace roeopt {

// Lawson-Hanson non-negative least squares, min |A a - b| with a >= 0 (few columns).
vecx nnls(const matx& a_mat, const vecx& b) {
  const int k = static_cast<int>(a_mat.cols());
  vecx a = vecx::Zero(k);
  std::vector<bool> passive(k, false);
  const double tol = 1e-13 * std::max(1.0, a_mat.norm() * b.norm());
  for (int outer = 0; outer < 3 * k + 10; ++outer) {
    const vecx w = a_mat.transpose() * (b - a_mat * a);
    int best = -1;
    for (int j = 0; j < k; ++j)
      if (!passive[j] && w(j) > tol && (best < 0 || w(j) > w(best))) best = j;
    if (best < 0) break;
    passive[best] = true;
    for (int inner = 0; inner < 3 * k + 10; ++inner) {
      std::vector<int> idx;
      for (int j = 0; j < k; ++j)
        if (passive[j]) idx.push_back(j);
      matx sub(a_mat.rows(), static_cast<Eigen::Index>(idx.size()));
      for (std::size_t j = 0; j < idx.size(); ++j) sub.col(static_cast<Eigen::Index>(j)) = a_mat.col(idx[j]);
      const vecx z_sub = sub.completeOrthogonalDecomposition().solve(b);
      vecx z = vecx::Zero(k);
      for (std::size_t j = 0; j < idx.size(); ++j) z(idx[j]) = z_sub(static_cast<Eigen::Index>(j));
      bool all_positive = true;
      for (int j : idx) all_positive = all_positive && z(j) > 0;
      if (all_positive) {
        a = z;
        break;
      }
      double step = 1.0;
      for (int j : idx)
        if (z(j) <= 0) step = std::min(step, a(j) / (a(j) - z(j)));
      a += step * (z - a);
      for (int j : idx)
        if (a(j) <= 1e-15) {
          passive[j] = false;
          a(j) = 0;
        }
    }
  }
  return a;
}

}  // namespace roeopt
