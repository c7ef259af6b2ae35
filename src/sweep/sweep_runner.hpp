#pragma once
// The parallel runner: walks the continuation plan's stages, sharing the chains of
// each stage among OpenMP threads (dynamic schedule, one chain at a time: chains
// differ a lot in cost, e.g. a half-line running into the reach limit is cheap).
// sweep_runner.cpp is the only unit compiled with OpenMP (CMakeLists.txt).
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <vector>

#include "sweep/point_row.hpp"
#include "sweep/sweep_grid.hpp"

namespace roeopt::sweep {

struct run_counts {
  std::int64_t total = 0;  // points of the run's range
  std::int64_t done = 0;   // of those, with a row (from earlier runs included)
  std::int64_t converged = 0, infeasible = 0, failed = 0;
  std::int64_t solved_now = 0;  // rows produced by this run (recorded points only)
  std::int64_t helpers = 0;     // ancestors outside the range solved only for their warm start
};

struct runner_callbacks {
  // Solves point `id`, from `guess` when given. Called concurrently from several
  // threads: must be thread-safe. Its exceptions become failed rows.
  std::function<solve_result(std::int64_t id, const std::optional<costate_guess>& guess)> solve;
  // A new row of the run's range. Called from one thread at a time. An exception
  // stops the run (no further points start, and the rows of points still in flight are
  // not recorded: record is never called again) and is rethrown by run().
  std::function<void(const point_row& row)> record;
  // After each recorded row, under the same serialisation as `record`. Optional.
  std::function<void(const run_counts& counts)> progress;
};

struct runner_options {
  int threads = 0;                          // 0: OpenMP's default (OMP_NUM_THREADS or all cores)
  const std::atomic<bool>* stop = nullptr;  // checked before each point (e.g. set by SIGINT)
};

struct run_outcome {
  run_counts counts;
  bool interrupted = false;  // stopped before every point of the range had a row
  int threads = 0;           // threads actually used
  // Most points whose costates were held at once (seeds included): the warm-start
  // memory, ~150 bytes each.
  std::int64_t costates_held_max = 0;
};

class sweep_runner {
 public:
  // Rows are produced for the ids of `range`; other points are solved only when a
  // point of the range needs them as warm-start ancestors.
  sweep_runner(const continuation_plan& plan, id_range range);

  // Rows from an earlier run (journal or result file) are not solved again, and they
  // seed the warm starts of their descendants exactly as in one run. Two steps, so that
  // only the costates this run can read are held: add_known(row) for every such row
  // (keeps its status and whether it can seed a warm start), then add_seed(row) for the
  // row of each id of seeds_needed(). A later add_known of the same id (a retried
  // failure) replaces the earlier one.
  void add_known(const point_row& row);
  // The known points, ascending, whose costates this run may read: those that can seed
  // a warm start and have a point to solve below them in the plan. Valid until the next
  // add_known.
  std::vector<std::int64_t> seeds_needed();
  // The costates of a point of seeds_needed(); throws std::invalid_argument for a row
  // that was not given to add_known or cannot seed a warm start.
  void add_seed(const point_row& row);

  // Throws std::logic_error, before solving anything, if a seed is missing.
  run_outcome run(const runner_callbacks& callbacks, const runner_options& options);

 private:
  enum class node : std::uint8_t { unknown, known, wanted };
  // 4 bytes a point: the only per-point memory of a run.
  struct point_state {
    node state = node::unknown;
    std::uint8_t usable = 0;                     // converged with burns (usable_for_warm_start)
    point_status status = point_status::failed;  // of known points
    // While > 0 a point's costates may still be read: 1 while the point itself is still
    // to be solved, plus 1 per child in the plan whose subtree still has such a point.
    // At most 2 per grid dimension of size >= 2 (at most 27 of those in max_grid_points),
    // plus 1.
    std::uint8_t open = 0;
  };
  // Whose costates may still be read (usable and open), and the known ones among them:
  // the seeds a resumed run must be given.
  static bool holds_costates(const point_state& p) { return p.usable && p.open > 0; }
  static bool is_seed(const point_state& p) { return p.state == node::known && holds_costates(p); }
  // Marks what this run solves and counts `open`; idempotent.
  void prepare();
  // One reason fewer for `id` to stay open; a point that closes frees its costates and
  // passes the closing on to its parent. Under m_guess_mutex.
  void close(std::int64_t id);
  // Keeps the costates of the points whose costates may be read; throws
  // std::logic_error if a seed is missing.
  void check_seeds();
  // The counts of the range's points that already have a row.
  run_counts counts_of_known() const;
  // A point's warm start: its nearest usable ancestor `from` (none: a cold start) with
  // its costates, and the extrapolation along the line through it, if any, with the
  // parent as its fallback. Under m_guess_mutex.
  struct warm_start {
    std::optional<std::int64_t> from;
    std::optional<costate_guess> parent, predicted;
  };
  warm_start warm_start_for(std::int64_t id) const;

  const continuation_plan& m_plan;
  id_range m_range;
  std::vector<point_state> m_points;
  // Costates of the usable points that are open: of the order of one grid line per
  // thread plus the lines being grown from (e.g. the spine of a 2-D map), not the grid.
  // Readers (each point's warm start, from its ancestors) and writers lock m_guess_mutex.
  std::unordered_map<std::int64_t, costate_guess> m_guess;
  std::mutex m_guess_mutex;
};

// A parallel loop for work that is not a solve (e.g. expanding and validating every
// point's config before a sweep starts): here, so that OpenMP stays in this unit.
// Calls body(i) for i in [0, count) on `threads` threads (0: OpenMP's default). If any
// call throws, the exception of the lowest such i is rethrown after the loop, so the
// error a user sees does not depend on the thread count. body must be thread-safe.
void parallel_for(std::int64_t count, int threads, const std::function<void(std::int64_t)>& body);

}  // namespace roeopt::sweep
