#pragma once
// The parallel runner: walks the continuation plan's stages, sharing the chains of
// each stage among OpenMP threads (dynamic schedule, one chain at a time: chains
// differ a lot in cost, e.g. a half-line running into the reach limit is cheap).
// This file and its .cpp are the only place OpenMP appears.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "sweep/point_row.hpp"
#include "sweep/sweep_grid.hpp"

namespace roeopt::sweep {

struct run_counts {
  std::int64_t total = 0;       // points of the run's range
  std::int64_t done = 0;        // of those, with a row (from earlier runs included)
  std::int64_t converged = 0, infeasible = 0, failed = 0;
  std::int64_t solved_now = 0;  // rows produced by this run (recorded points only)
  std::int64_t helpers = 0;     // ancestors outside the range solved only for their warm start
};

struct runner_callbacks {
  // Solves point `id`, from `guess` when given. Called concurrently from several
  // threads: must be thread-safe. Its exceptions become failed rows.
  std::function<solve_result(std::int64_t id, const std::optional<costate_guess>& guess)> solve;
  // A new row of the run's range. Called from one thread at a time. An exception
  // stops the run (no further points start) and is rethrown by run().
  std::function<void(const point_row& row)> record;
  // After each recorded row, under the same serialisation as `record`. Optional.
  std::function<void(const run_counts& counts)> progress;
};

struct runner_options {
  int threads = 0;                           // 0: OpenMP's default (OMP_NUM_THREADS or all cores)
  const std::atomic<bool>* stop = nullptr;   // checked before each point (e.g. set by SIGINT)
};

struct run_outcome {
  run_counts counts;
  bool interrupted = false;  // stopped before every point of the range had a row
  int threads = 0;           // threads actually used
};

class sweep_runner {
 public:
  // Rows are produced for the ids of `range`; other points are solved only when a
  // point of the range needs them as warm-start ancestors.
  sweep_runner(const continuation_plan& plan, id_range range);

  // A row from an earlier run (journal or result file): not solved again, and it
  // seeds the warm starts of its descendants exactly as it would have in one run.
  void add_known(const point_row& row);

  run_outcome run(const runner_callbacks& callbacks, const runner_options& options);

 private:
  enum class node : std::uint8_t { unknown, known, wanted };
  const continuation_plan& m_plan;
  id_range m_range;
  std::vector<node> m_state;
  std::vector<std::uint8_t> m_usable;      // converged with burns (usable_for_warm_start)
  std::vector<point_status> m_status;      // of known points
  std::vector<costate_guess> m_guess;      // filled where m_usable
};

}  // namespace roeopt::sweep
