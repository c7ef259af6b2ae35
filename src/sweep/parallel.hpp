#pragma once
// A parallel loop for work that is not a solve (e.g. expanding and validating every
// point's config before a sweep starts), kept here so that OpenMP stays in src/sweep.
#include <cstdint>
#include <functional>

namespace roeopt::sweep {

// Calls body(i) for i in [0, count) on `threads` threads (0: OpenMP's default). If any
// call throws, the exception of the lowest such i is rethrown after the loop, so the
// error a user sees does not depend on the thread count. body must be thread-safe.
void parallel_for(std::int64_t count, int threads, const std::function<void(std::int64_t)>& body);

}  // namespace roeopt::sweep
