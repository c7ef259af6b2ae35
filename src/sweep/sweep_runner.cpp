#include "sweep/sweep_runner.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <iterator>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

namespace roeopt::sweep {

namespace {

void count_status(run_counts& counts, point_status status) {
  switch (status) {
    case point_status::converged: ++counts.converged; break;
    case point_status::infeasible: ++counts.infeasible; break;
    case point_status::failed: ++counts.failed; break;
  }
}

}  // namespace

sweep_runner::sweep_runner(const continuation_plan& plan, id_range range)
    : m_plan(plan), m_range(range), m_points(static_cast<std::size_t>(plan.grid().size())) {
  if (range.begin < 0 || range.end > plan.grid().size() || range.begin > range.end)
    throw std::invalid_argument("sweep runner: point range outside the grid");
}

void sweep_runner::add_known(const point_row& row) {
  if (row.point_id < 0 || row.point_id >= m_plan.grid().size())
    throw std::invalid_argument("sweep runner: row with point id " + std::to_string(row.point_id) +
                                " outside the grid");
  auto& point = m_points[static_cast<std::size_t>(row.point_id)];
  point.state = node::known;
  point.status = row.status;
  point.usable = usable_for_warm_start(row) ? 1 : 0;
  m_guess.erase(row.point_id);  // a seed of an earlier row of this id is stale
}

void sweep_runner::prepare() {
  const std::int64_t total_points = m_plan.grid().size();
  for (auto& point : m_points) {
    if (point.state == node::wanted) point.state = node::unknown;
    point.open = 0;
  }
  // Which points this run must solve: the range's points without a row, plus their
  // ancestors up to the nearest one that can seed a warm start, so that a point's
  // warm start (nearest usable ancestor) is the same as in one uninterrupted,
  // unsharded run.
  std::vector<bool> walked(static_cast<std::size_t>(total_points), false);
  for (std::int64_t id = m_range.begin; id < m_range.end; ++id) {
    const auto i = static_cast<std::size_t>(id);
    if (m_points[i].state == node::known) continue;
    m_points[i].state = node::wanted;
    walked[i] = true;
    for (std::int64_t p = m_plan.parent(id); p >= 0; p = m_plan.parent(p)) {
      const auto pi = static_cast<std::size_t>(p);
      if (walked[pi]) break;
      walked[pi] = true;
      if (m_points[pi].state == node::known) {
        if (m_points[pi].usable) break;
        continue;  // a known failure is kept; look further up for a warm start
      }
      m_points[pi].state = node::wanted;
    }
  }
  walked.clear();
  walked.shrink_to_fit();
  // A point's warm start reads only the costates of its ancestors (the nearest usable
  // one and the collinear ones behind it), so a point's costates are needed exactly
  // while its subtree holds a point still to be solved. Each wanted point opens itself;
  // a point that opens opens its parent once.
  for (std::int64_t id = 0; id < total_points; ++id) {
    if (m_points[static_cast<std::size_t>(id)].state != node::wanted) continue;
    for (std::int64_t x = id; x >= 0; x = m_plan.parent(x))
      if (m_points[static_cast<std::size_t>(x)].open++ > 0) break;
  }
}

std::vector<std::int64_t> sweep_runner::seeds_needed() {
  prepare();
  std::vector<std::int64_t> ids;
  for (std::int64_t id = 0; id < m_plan.grid().size(); ++id) {
    if (is_seed(m_points[static_cast<std::size_t>(id)])) ids.push_back(id);
  }
  return ids;
}

void sweep_runner::add_seed(const point_row& row) {
  if (row.point_id < 0 || row.point_id >= m_plan.grid().size() ||
      m_points[static_cast<std::size_t>(row.point_id)].state != node::known)
    throw std::invalid_argument("sweep runner: seed for point " + std::to_string(row.point_id) +
                                ", which was not given to add_known");
  if (!usable_for_warm_start(row))
    throw std::invalid_argument("sweep runner: point " + std::to_string(row.point_id) + " cannot seed a warm start");
  m_guess[row.point_id] = guess_of(row);
}

void sweep_runner::close(std::int64_t id) {
  for (std::int64_t x = id; x >= 0; x = m_plan.parent(x)) {
    if (--m_points[static_cast<std::size_t>(x)].open > 0) return;
    m_guess.erase(x);
  }
}

void sweep_runner::check_seeds() {
  // Hold exactly the costates of the open usable points; the known ones among them
  // are the seeds.
  for (auto it = m_guess.begin(); it != m_guess.end();) {
    it = holds_costates(m_points[static_cast<std::size_t>(it->first)]) ? std::next(it) : m_guess.erase(it);
  }
  for (std::int64_t id = 0; id < m_plan.grid().size(); ++id) {
    if (is_seed(m_points[static_cast<std::size_t>(id)]) && m_guess.count(id) == 0)
      throw std::logic_error("sweep runner: no seed for known point " + std::to_string(id) +
                             " (add_seed every id of seeds_needed())");
  }
}

run_counts sweep_runner::counts_of_known() const {
  run_counts counts;
  counts.total = m_range.size();
  for (std::int64_t id = m_range.begin; id < m_range.end; ++id) {
    const auto i = static_cast<std::size_t>(id);
    if (m_points[i].state != node::known) continue;
    ++counts.done;
    count_status(counts, m_points[i].status);
  }
  return counts;
}

sweep_runner::warm_start sweep_runner::warm_start_for(std::int64_t id) const {
  const auto usable = [&](std::int64_t p) { return m_points[static_cast<std::size_t>(p)].usable != 0; };
  warm_start w;
  for (std::int64_t p = m_plan.parent(id); p >= 0; p = m_plan.parent(p)) {
    if (usable(p)) {
      w.from = p;
      w.parent = m_guess.at(p);  // open while `id` is to be solved, so never freed yet
      break;
    }
  }
  if (!w.from) return w;
  // Polynomial continuation: when the warm-start parent and its own ancestors lie on
  // one line with equal spacing (equal id steps), start from the extrapolation through
  // them, of order up to `max_order` (order 1: 2 g1 - g2; order k: the binomial
  // weights sum_j (-1)^(j+1) C(k+1, j) g_j). solve() falls back to a cold start if
  // Newton fails from it. It depends only on ancestors, so results stay independent
  // of the thread count. Mean Newton iterations of the converged warm points of
  // sweeps/rephasing-map.yaml, by order: 1: 3.13, 2: 3.00, 3: 2.40, 4: 2.31, 6: 2.26;
  // above 3 the tail of 4-6 iterations grows (overshoot where the burn structure
  // changes), so 3 it is.
  const int max_order = 3;
  std::vector<std::int64_t> line{*w.from};
  // One ancestor more than the extrapolation needs: the order's backtest (below).
  while (static_cast<int>(line.size()) <= max_order + 1) {
    const std::int64_t previous = m_plan.parent(line.back());
    const std::int64_t step = line.size() == 1 ? id - *w.from : line[line.size() - 2] - line.back();
    if (previous < 0 || !usable(previous) || line.back() - previous != step) break;
    line.push_back(previous);
  }
  const auto guess_at = [&](std::size_t k) -> const costate_guess& { return m_guess.at(line[k]); };
  // The extrapolation of order k from line[first], line[first + 1], ...
  const auto extrapolation = [&](std::size_t first, int k) {
    costate_guess e;
    e.lambda_m0 = 0.0;    // a sum of weighted guesses from here
    double binomial = 1;  // C(k + 1, j)
    for (int j = 1; j <= k + 1; ++j) {
      binomial = binomial * (k + 2 - j) / j;
      const double weight = (j % 2 == 1 ? 1.0 : -1.0) * binomial;
      const costate_guess& g = guess_at(first + static_cast<std::size_t>(j - 1));
      e.lambda0 += weight * g.lambda0;
      e.lambda_m0 += weight * g.lambda_m0;
      e.reach_minimiser += weight * g.reach_minimiser;
    }
    return e;
  };
  const int natural_order = std::min(static_cast<int>(line.size()) - 1, max_order);
  if (natural_order < 1) return w;
  int order = natural_order;
  // Where the parameter crosses a kink of the solution (a burn that the Earth's shadow
  // starts or stops clipping, an arc that appears), the high orders extrapolate its
  // slope change for three more points: backtested on the parent (each order's
  // prediction of the parent from its own ancestors), a lower order is taken where it
  // predicted the parent at least twice as well, or as well where every order missed
  // the parent by more than 1e-6 (the parent left a line its ancestors lay on: the
  // first point past the kink); order 1 at least, the parent being the first fallback.
  // "As well" is within 1e-3 relative: where the ancestors lie on a line of lower degree
  // (the shadow-free stretch gives one solution at every RAAN) every order predicts the
  // same point and their misses differ by rounding alone, which must not pick the order.
  // Ancestors only, so deterministic. Measured on sweeps/eclipse-raan.yaml: README,
  // "Eclipses".
  if (static_cast<int>(line.size()) == max_order + 2) {
    const costate_guess& parent = guess_at(0);
    const double scale0 = std::max(parent.lambda0.lpNorm<Eigen::Infinity>(), 1e-300);
    const double scale_m = std::max(std::abs(parent.lambda_m0), 1e-300);
    const auto backtest = [&](int k) {
      const costate_guess e = extrapolation(1, k);
      return std::max((e.lambda0 - parent.lambda0).lpNorm<Eigen::Infinity>() / scale0,
                      std::abs(e.lambda_m0 - parent.lambda_m0) / scale_m);
    };
    double best = backtest(max_order);
    for (int k = max_order - 1; k >= 1; --k)
      if (const double e = backtest(k); e < 0.5 * best || (best > 1e-6 && e <= best * (1 + 1e-3))) {
        best = e;
        order = k;
      }
  }
  costate_guess extrapolated = extrapolation(0, order);
  // The extrapolation first, and the plain parent behind it: where the burn structure
  // changes, the extrapolation overshoots and the parent is still in the basin. Behind
  // both, where the backtest lowered the order, the full-order extrapolation.
  extrapolated.fallback_starts.push_back({w.parent->lambda0, w.parent->lambda_m0});
  if (order < natural_order) {
    const costate_guess full = extrapolation(0, natural_order);
    extrapolated.fallback_starts.push_back({full.lambda0, full.lambda_m0});
  }
  // and the parent's burn structure, for the multiple-arc attempt after both
  extrapolated.thrust_on_at_start = w.parent->thrust_on_at_start;
  extrapolated.switch_times_s = w.parent->switch_times_s;
  w.predicted = std::move(extrapolated);
  return w;
}

namespace {

// The row of point `id` solved from its warm start: a failed row for any exception.
point_row solve_row(const runner_callbacks& callbacks, std::int64_t id, std::optional<std::int64_t> from,
                    const std::optional<costate_guess>& parent, const std::optional<costate_guess>& predicted) {
  const auto start = std::chrono::steady_clock::now();
  point_row row;
  try {
    const solve_result result = callbacks.solve(id, predicted ? predicted : parent);
    row = make_row(id, result, from, 0.0);
    if (row.status == point_status::converged && row.warm_start_from) {
      // [extrapolation, parent, full-order extrapolation] or parent: starts before the structure
      const int starts = predicted ? 1 + static_cast<int>(predicted->fallback_starts.size()) : 1;
      const int index = result.warm_start_index;
      row.warm_start_kind = index >= starts           ? warm_start_kind::structure
                            : predicted && index != 1 ? warm_start_kind::extrapolated
                                                      : warm_start_kind::parent;
    }
  } catch (const std::exception& e) {
    row = failed_row(id, std::string("exception: ") + e.what(), from, 0.0);
  } catch (...) {
    row = failed_row(id, "unknown exception", from, 0.0);
  }
  row.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return row;
}

}  // namespace

run_outcome sweep_runner::run(const runner_callbacks& callbacks, const runner_options& options) {
  prepare();
  check_seeds();
  std::size_t held_max = m_guess.size();
  run_counts counts = counts_of_known();  // of the rows already present

  run_outcome outcome;
  outcome.threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  std::mutex record_mutex;
  std::exception_ptr record_error;
  std::atomic<bool> abort{false};
  const auto stop_requested = [&] {
    return abort.load(std::memory_order_relaxed) ||
           (options.stop != nullptr && options.stop->load(std::memory_order_relaxed));
  };

  const auto solve_point = [&](std::int64_t id) {
    const auto i = static_cast<std::size_t>(id);
    // The usable flags of a point's ancestors were set by this thread (same chain) or
    // before the barrier of an earlier stage; their costates sit in the shared m_guess,
    // which other threads insert into and erase from: read under its lock.
    std::unique_lock<std::mutex> guess_lock(m_guess_mutex);
    const warm_start start = warm_start_for(id);
    guess_lock.unlock();
    const point_row row = solve_row(callbacks, id, start.from, start.parent, start.predicted);
    m_points[i].usable = usable_for_warm_start(row) ? 1 : 0;
    m_points[i].status = row.status;
    m_points[i].state = node::known;
    guess_lock.lock();
    if (m_points[i].usable) m_guess[id] = guess_of(row);
    held_max = std::max(held_max, m_guess.size());
    close(id);  // solved: frees its costates and its ancestors' once nothing below needs them
    guess_lock.unlock();

    const std::lock_guard<std::mutex> lock(record_mutex);
    // After a failed record (a full disk) nothing more is recorded: the points still in
    // flight then are lost to this run and solved again on --resume.
    if (record_error) return;
    if (!m_range.contains(id)) {
      ++counts.helpers;
      return;
    }
    ++counts.done;
    ++counts.solved_now;
    count_status(counts, row.status);
    // The failure is stored under the same lock that saw it: were it stored after the
    // lock is released, the other thread could record one more point in between.
    try {
      if (callbacks.record) callbacks.record(row);
      if (callbacks.progress) callbacks.progress(counts);
    } catch (...) {
      record_error = std::current_exception();
      abort.store(true);
    }
  };

  const auto& stages = m_plan.stages();
#pragma omp parallel num_threads(outcome.threads)
  {
    for (const auto& stage : stages) {
      const auto chains = static_cast<std::int64_t>(stage.size());
#pragma omp for schedule(dynamic, 1)
      for (std::int64_t c = 0; c < chains; ++c) {
        const chain& line = stage[static_cast<std::size_t>(c)];
        for (std::int64_t k = 0; k < line.count; ++k) {
          const std::int64_t id = line.at(k);
          if (m_points[static_cast<std::size_t>(id)].state != node::wanted) continue;
          if (stop_requested()) break;
          // Nothing may leave the parallel region: a failing `record` (a full disk)
          // stops the run and is rethrown after it.
          try {
            solve_point(id);
          } catch (...) {
            const std::lock_guard<std::mutex> lock(record_mutex);
            if (!record_error) record_error = std::current_exception();
            abort.store(true);
          }
        }
      }
    }
  }

  if (record_error) std::rethrow_exception(record_error);
  outcome.counts = counts;
  outcome.costates_held_max = static_cast<std::int64_t>(held_max);
  outcome.interrupted = counts.done < counts.total;
  return outcome;
}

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
