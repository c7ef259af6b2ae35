#pragma once
// Shared by the benchmarks: the median of a set of timings.
#include <algorithm>
#include <vector>

namespace roeopt::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace roeopt::bench
