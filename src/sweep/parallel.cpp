#include "sweep/parallel.hpp"

#include <omp.h>

#include <atomic>
#include <exception>
#include <limits>
#include <mutex>

namespace roeopt::sweep {

void parallel_for(std::int64_t count, int threads, const std::function<void(std::int64_t)>& body) {
  std::mutex error_mutex;
  std::exception_ptr error;
  std::int64_t error_index = std::numeric_limits<std::int64_t>::max();
  // Once an error is known, indices beyond it cannot change the outcome: skip them.
  std::atomic<std::int64_t> first_error{std::numeric_limits<std::int64_t>::max()};
  const int used = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 64) num_threads(used)
  for (std::int64_t i = 0; i < count; ++i) {
    if (i > first_error.load(std::memory_order_relaxed)) continue;
    try {
      body(i);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (i < error_index) {
        error_index = i;
        error = std::current_exception();
        first_error.store(i);
      }
    }
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace roeopt::sweep
