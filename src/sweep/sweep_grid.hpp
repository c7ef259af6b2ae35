#pragma once
// The grid of a sweep and its fixed warm-start tree. Points are numbered before any
// solve, row-major with the last dimension fastest, and these ids never change: they
// are the row index of the result table, the key of the journal and of shards.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace roeopt::sweep {

// The most points a sweep may have, the same bound as the sweep file's (sweep_config.cpp):
// a run holds 4 bytes of state and its journal index 32 bytes per point, and 1e8 points
// at ~1 ms each are already a day on 2 cores. Every product of sizes is checked against
// it before it is formed, so ids and row offsets fit int64 with room to spare.
inline constexpr std::int64_t max_grid_points = 100'000'000;
inline constexpr std::size_t max_grid_dimensions = 32;
// The most shards a sweep splits into: with max_grid_points (< 2^27) it keeps the
// products of shard_range below 2^63.
inline constexpr int max_shards = 1 << 22;

// The Cartesian product of `sizes` (one entry per dimension; a zip block of several
// parameters is one dimension).
class sweep_grid {
 public:
  // Throws std::invalid_argument for no dimension, an empty one, or more than
  // max_grid_points points.
  explicit sweep_grid(std::vector<std::size_t> sizes);

  std::size_t dimensions() const { return m_sizes.size(); }
  std::int64_t size() const { return m_size; }
  const std::vector<std::size_t>& sizes() const { return m_sizes; }
  // Id step of one index step along dimension `dim`.
  std::int64_t stride(std::size_t dim) const { return m_strides[dim]; }

  std::vector<std::size_t> index_of(std::int64_t id) const;
  std::size_t index_of(std::int64_t id, std::size_t dim) const;
  std::int64_t id_of(const std::vector<std::size_t>& index) const;

 private:
  std::vector<std::size_t> m_sizes;
  std::vector<std::int64_t> m_strides;
  std::int64_t m_size = 0;
};

// A run of points solved in order by one thread: ids first, first + step, ...;
// each point's warm-start parent is the one before it (the first's parent lies in an
// earlier stage).
struct chain {
  std::int64_t first = 0;
  std::int64_t step = 0;
  std::int64_t count = 0;
  std::int64_t at(std::int64_t k) const { return first + k * step; }
};

// The warm-start tree: a spanning tree of the grid rooted at the centre point c
// (c_k = (n_k - 1) / 2). The parent of a point i is found from the highest dimension k
// with i_k != c_k, by stepping i_k one towards c_k. So dimension 0 through the centre
// is the spine, and each line along a later dimension grows outward from points
// already solved; in 2-D: a spine along the first axis, then every line along the
// last axis from the spine in both directions. Neighbours differ in one parameter by
// one grid step, which keeps Newton's starting point close.
//
// Because the parent of a point is a fixed function of its id, and its result depends
// only on its parent's result, the sweep's results do not depend on thread count,
// scheduling or on how the points are sharded.
class continuation_plan {
 public:
  explicit continuation_plan(const sweep_grid& grid);

  const sweep_grid& grid() const { return m_grid; }
  std::int64_t root() const { return m_root; }
  // The warm-start parent of `id`, -1 for the root.
  std::int64_t parent(std::int64_t id) const;
  // Stage s may start when every stage before it is finished; the chains of a stage
  // are independent of each other (this is what the threads share out).
  // Stage 0 is the root alone; stage k + 1 holds the half-lines along dimension k.
  const std::vector<std::vector<chain>>& stages() const { return m_stages; }

 private:
  sweep_grid m_grid;
  std::vector<std::size_t> m_centre;
  std::int64_t m_root = 0;
  std::vector<std::vector<chain>> m_stages;
};

// Shard K of N (1-based K) of `total` points: the contiguous id block
// [(K-1) total / N, K total / N). Contiguous blocks are bands of the first axis, so a
// shard holds whole lines and its warm starts stay inside it except for the few spine
// points between its band and the centre, which the shard recomputes (not records).
struct id_range {
  std::int64_t begin = 0, end = 0;
  std::int64_t size() const { return end - begin; }
  bool contains(std::int64_t id) const { return id >= begin && id < end; }
};
// Whether K/N names a shard of a grid of `total` points: 1 <= K <= N <= total and
// N <= max_shards. The one rule behind --shard, the journal's header and shard_range.
bool is_valid_shard(std::int64_t total, int shard_index, int shard_count);
// Throws std::invalid_argument unless is_valid_shard and total <= max_grid_points.
id_range shard_range(std::int64_t total, int shard_index, int shard_count);

}  // namespace roeopt::sweep
