#include "sweep/sweep_grid.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace roeopt::sweep {

sweep_grid::sweep_grid(std::vector<std::size_t> sizes) : m_sizes(std::move(sizes)) {
  if (m_sizes.empty()) throw std::invalid_argument("a sweep grid needs at least one dimension");
  if (m_sizes.size() > max_grid_dimensions)
    throw std::invalid_argument("sweep grid has more than " + std::to_string(max_grid_dimensions) + " dimensions");
  m_strides.assign(m_sizes.size(), 1);
  std::int64_t total = 1;
  for (std::size_t k = m_sizes.size(); k-- > 0;) {
    if (m_sizes[k] == 0) throw std::invalid_argument("sweep grid dimension " + std::to_string(k) + " is empty");
    m_strides[k] = total;
    if (m_sizes[k] > static_cast<std::size_t>(max_grid_points / total))
      throw std::invalid_argument("sweep grid has more than " + std::to_string(max_grid_points) +
                                  " points (the limit)");
    total *= static_cast<std::int64_t>(m_sizes[k]);
  }
  m_size = total;
}

std::vector<std::size_t> sweep_grid::index_of(std::int64_t id) const {
  std::vector<std::size_t> index(m_sizes.size());
  for (std::size_t k = 0; k < m_sizes.size(); ++k) index[k] = index_of(id, k);
  return index;
}

std::size_t sweep_grid::index_of(std::int64_t id, std::size_t dim) const {
  if (id < 0 || id >= m_size) throw std::out_of_range("sweep point id " + std::to_string(id) + " out of range");
  return static_cast<std::size_t>((id / m_strides[dim]) % static_cast<std::int64_t>(m_sizes[dim]));
}

std::int64_t sweep_grid::id_of(const std::vector<std::size_t>& index) const {
  if (index.size() != m_sizes.size()) throw std::invalid_argument("sweep grid index has the wrong rank");
  std::int64_t id = 0;
  for (std::size_t k = 0; k < m_sizes.size(); ++k) {
    if (index[k] >= m_sizes[k]) throw std::out_of_range("sweep grid index out of range");
    id += static_cast<std::int64_t>(index[k]) * m_strides[k];
  }
  return id;
}

continuation_plan::continuation_plan(const sweep_grid& grid) : m_grid(grid) {
  const std::size_t dims = grid.dimensions();
  m_centre.resize(dims);
  for (std::size_t k = 0; k < dims; ++k) m_centre[k] = (grid.sizes()[k] - 1) / 2;
  m_root = grid.id_of(m_centre);

  m_stages.push_back({chain{m_root, 0, 1}});
  // Stage k + 1: for every combination of the indices before k (those after k sit at
  // the centre), the two half-lines along k leaving the point at the centre of k.
  std::int64_t lines = 1;  // product of the sizes before k
  for (std::size_t k = 0; k < dims; ++k) {
    std::vector<chain> stage;
    const auto n = static_cast<std::int64_t>(grid.sizes()[k]);
    const auto c = static_cast<std::int64_t>(m_centre[k]);
    std::vector<std::size_t> index = m_centre;
    for (std::int64_t line = 0; line < lines; ++line) {
      std::int64_t rest = line;
      for (std::size_t j = k; j-- > 0;) {
        index[j] = static_cast<std::size_t>(rest % static_cast<std::int64_t>(grid.sizes()[j]));
        rest /= static_cast<std::int64_t>(grid.sizes()[j]);
      }
      const std::int64_t base = grid.id_of(index);
      const std::int64_t step = grid.stride(k);
      if (n - 1 - c > 0) stage.push_back(chain{base + step, step, n - 1 - c});
      if (c > 0) stage.push_back(chain{base - step, -step, c});
    }
    if (!stage.empty()) m_stages.push_back(std::move(stage));
    lines *= n;
  }
}

std::int64_t continuation_plan::parent(std::int64_t id) const {
  for (std::size_t k = m_grid.dimensions(); k-- > 0;) {
    const std::size_t i = m_grid.index_of(id, k);
    if (i > m_centre[k]) return id - m_grid.stride(k);
    if (i < m_centre[k]) return id + m_grid.stride(k);
  }
  return -1;
}

bool is_valid_shard(std::int64_t total, int shard_index, int shard_count) {
  return shard_index >= 1 && shard_index <= shard_count && shard_count <= total && shard_count <= max_shards;
}

id_range shard_range(std::int64_t total, int shard_index, int shard_count) {
  // total <= max_grid_points (1e8 < 2^27) and N <= max_shards (2^22) keep the products
  // below 2^63.
  if (total > max_grid_points) throw std::invalid_argument("shard_range of an impossible grid size");
  if (!is_valid_shard(total, shard_index, shard_count))
    throw std::invalid_argument(
        "shard " + std::to_string(shard_index) + "/" + std::to_string(shard_count) + " of " + std::to_string(total) +
        " points is not K/N with 1 <= K <= N <= " + std::to_string(std::min<std::int64_t>(total, max_shards)));
  const auto n = static_cast<std::int64_t>(shard_count);
  return {(shard_index - 1) * total / n, shard_index * total / n};
}

}  // namespace roeopt::sweep
