#include "io/sweep_table.hpp"
#include "io/result_fields.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <variant>

#include "io/grid_view.hpp"
#include "io/hdf5_file.hpp"
#include "io/row_codes.hpp"
#include "io/sweep_journal.hpp"
#include "io/text_util.hpp"
#include "roeopt_version.hpp"
#include "sweep/sweep_grid.hpp"

namespace roeopt {

using namespace row_codes;
using sweep::point_row;

namespace {

// 2: the truth columns (issue 9).
constexpr std::int64_t schema_version = 3;  // 3: warm_start_kind

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string text;
  for (std::size_t k = 0; k < shape.size(); ++k) {
    if (k > 0) text += 'x';
    text += std::to_string(shape[k]);
  }
  return text;
}

std::vector<std::size_t> parse_shape(const std::string& text, const std::string& path) {
  std::vector<std::size_t> shape;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, 'x')) {
    // Digits only (stoull would take "-1" as 2^64 - 1), and no more than a grid can have:
    // sweep_grid then checks the product before it is formed.
    if (part.empty() || part.size() > 12 || part.find_first_not_of("0123456789") != std::string::npos ||
        shape.size() >= sweep::max_grid_dimensions)
      throw sweep_file_error(sweep_error_kind::corrupt,
                             path + ": bad grid_shape attribute '" + text.substr(0, 80) + "'");
    shape.push_back(static_cast<std::size_t>(std::stoull(part)));
  }
  if (shape.empty()) throw sweep_file_error(sweep_error_kind::corrupt, path + ": empty grid_shape attribute");
  return shape;
}

// A number attribute that must be an integer in [low, high]: a hostile file can store
// NaN or 1e300, whose conversion to an integer would be undefined.
std::int64_t integer_in(double value, std::int64_t low, std::int64_t high, const std::string& what) {
  if (!(value >= static_cast<double>(low) && value <= static_cast<double>(high)) || value != std::floor(value))
    throw sweep_file_error(sweep_error_kind::corrupt, what + " is " + std::to_string(value) + ", not an integer in [" +
                                                          std::to_string(low) + ", " + std::to_string(high) + "]");
  return static_cast<std::int64_t>(value);
}

// "K/N" with 1 <= K <= N <= total.
std::pair<int, int> parse_shard(const std::string& text, std::int64_t total, const std::string& path) {
  const auto slash = text.find('/');
  const auto digits = [](const std::string& part) {
    return !part.empty() && part.size() <= 9 && part.find_first_not_of("0123456789") == std::string::npos;
  };
  if (slash != std::string::npos && digits(text.substr(0, slash)) && digits(text.substr(slash + 1))) {
    const int k = std::stoi(text.substr(0, slash)), n = std::stoi(text.substr(slash + 1));
    if (k >= 1 && k <= n && n <= total) return {k, n};
  }
  throw sweep_file_error(sweep_error_kind::corrupt, path + ": bad shard attribute '" + text.substr(0, 80) + "'");
}

using element_type = hdf5_writer::element_type;

template <class T>
constexpr element_type element_type_of() {
  if constexpr (std::is_same_v<T, double>) return element_type::float64;
  if constexpr (std::is_same_v<T, std::int8_t>) return element_type::int8;
  if constexpr (std::is_same_v<T, std::int32_t>) return element_type::int32;
  if constexpr (std::is_same_v<T, std::int64_t>) return element_type::int64;
  if constexpr (std::is_same_v<T, std::string>) return element_type::utf8_string;
}

// One /points dataset: how it is created, and how a block of rows fills its part.
struct points_column {
  std::string name;  // under /points
  element_type type = element_type::float64;
  std::size_t width = 0;  // 0: one value a row (1-D); else N x width
  std::string units;
  std::vector<std::pair<std::string, std::variant<std::string, std::int64_t>>> attributes;  // besides units
  // Writes the values of `block`, the table's rows from `first_row` on.
  std::function<void(hdf5_writer& out, const std::string& dataset, std::size_t first_row,
                     const std::vector<point_row>& block)>
      write;
};

// A column of one value per row, value_of(row) of type T.
template <class T, class ValueOf>
points_column one_value_column(std::string name, std::string units, ValueOf value_of) {
  points_column column{std::move(name), element_type_of<T>(), 0, std::move(units), {}, {}};
  column.write = [value_of](hdf5_writer& out, const std::string& dataset, std::size_t first_row,
                            const std::vector<point_row>& block) {
    std::vector<T> values;
    values.reserve(block.size());
    for (const auto& row : block) values.push_back(value_of(row));
    out.write_rows(dataset, first_row, values);
  };
  return column;
}

// An N x width column of doubles; fill(row, values) sets the row's `width` values.
template <class Fill>
points_column row_vector_column(std::string name, std::string units, std::size_t width, Fill fill) {
  points_column column{std::move(name), element_type::float64, width, std::move(units), {}, {}};
  column.write = [width, fill](hdf5_writer& out, const std::string& dataset, std::size_t first_row,
                               const std::vector<point_row>& block) {
    std::vector<double> values(block.size() * width);
    for (std::size_t r = 0; r < block.size(); ++r) fill(block[r], values.data() + r * width);
    out.write_rows(dataset, first_row, values);
  };
  return column;
}

// The same for a quantity the solve result also reports: its units are the result
// field's of the same name (io/result_fields.hpp).
template <class T, class ValueOf>
points_column result_column(const char* name, ValueOf value_of) {
  return one_value_column<T>(name, result_units(name), value_of);
}
template <class Fill>
points_column result_vector_column(const char* name, std::size_t width, Fill fill) {
  return row_vector_column(name, result_units(name), width, fill);
}

// The /points columns in creation order: the one list of them (sweep_table.hpp), for
// both the in-memory and the journal-streaming writer. `switch_width` is the padded
// width K of switch_times_s.
std::vector<points_column> points_columns(const table_header& header, std::size_t switch_width) {
  std::vector<points_column> columns;
  const auto add = [&](points_column column) { columns.push_back(std::move(column)); };
  add(one_value_column<std::int64_t>("point_id", "1", [](const point_row& r) { return r.point_id; }));
  const sweep::sweep_grid grid(header.shape);
  for (const auto& axis : header.axes)
    add(one_value_column<double>(axis.name, axis.units,
                                 [grid, values = axis.values, dimension = axis.dimension](const point_row& r) {
                                   return values.at(grid.index_of(r.point_id, dimension));
                                 }));
  add(one_value_column<std::int8_t>("status", "1",
                                    [](const point_row& r) { return code_of(point_status_by_code, r.status); }));
  columns.back().attributes.emplace_back("codes", codes_of(point_status_by_code));
  add(result_column<double>("delta_v_mps", [](const point_row& r) { return stored(r.delta_v_mps); }));
  add(result_column<double>("propellant_kg", [](const point_row& r) { return stored(r.propellant_kg); }));
  add(result_column<double>("final_mass_kg", [](const point_row& r) { return stored(r.final_mass_kg); }));
  add(result_column<double>("burn_time_s", [](const point_row& r) { return stored(r.burn_time_s); }));
  add(result_column<std::int32_t>("burn_arcs", [](const point_row& r) { return stored(r.burn_arcs); }));
  columns.back().attributes.emplace_back("missing_value", missing_integer);
  add(one_value_column<std::int8_t>("thrust_on_at_start", "1",
                                    [](const point_row& r) { return stored(r.thrust_on_at_start); }));
  columns.back().attributes.emplace_back("missing_value", missing_integer);
  add(result_column<double>("terminal_error_m", [](const point_row& r) { return stored(r.terminal_error_m); }));
  add(one_value_column<double>("min_thrust_N", result_units("min_thrust_N"),
                               [](const point_row& r) { return stored(r.min_thrust_N); }));
  add(result_column<double>("optimality_gap", [](const point_row& r) { return stored(r.optimality_gap); }));
  add(result_column<std::int32_t>("iterations", [](const point_row& r) { return r.iterations; }));
  add(one_value_column<std::int64_t>("warm_start_from", "1",
                                     [](const point_row& r) { return stored(r.warm_start_from); }));
  columns.back().attributes.emplace_back("cold_start", missing_integer);
  add(one_value_column<std::int8_t>(
      "warm_start_kind", "1", [](const point_row& r) { return code_of(warm_start_kind_by_code, r.warm_start_kind); }));
  columns.back().attributes.emplace_back("codes", codes_of(warm_start_kind_by_code));
  add(one_value_column<std::int8_t>("solve_path", "1",
                                    [](const point_row& r) { return code_of(solve_path_by_code, r.solve_path); }));
  columns.back().attributes.emplace_back("codes", codes_of(solve_path_by_code));
  add(result_column<double>("solve_time_s", [](const point_row& r) { return r.solve_time_s; }));
  add(result_vector_column("lambda0", 6, [](const point_row& r, double* out) {
    const auto lambda0 = stored(r.lambda0);
    std::copy(lambda0.begin(), lambda0.end(), out);
  }));
  add(result_column<double>("lambda_m0", [](const point_row& r) { return stored(r.lambda_m0); }));
  add(result_vector_column("reach_direction", 6, [](const point_row& r, double* out) {
    std::copy(r.reach_minimiser.begin(), r.reach_minimiser.end(), out);
  }));
  add(result_vector_column("switch_times_s", switch_width, [switch_width](const point_row& r, double* out) {
    std::fill(out, out + switch_width, NAN);
    std::copy(r.switch_times_s.begin(), r.switch_times_s.end(), out);
  }));
  add(one_value_column<std::int32_t>(
      "switch_count", "1", [](const point_row& r) { return static_cast<std::int32_t>(r.switch_times_s.size()); }));
  add(one_value_column<std::string>("message", "1", [](const point_row& r) { return r.message; }));
  // The truth check (issue 9): NaN / -1 where the sweep did not fly its answers.
  add(one_value_column<double>("truth_terminal_error_m", "m",
                               [](const point_row& r) { return stored(r.truth_terminal_error_m); }));
  add(one_value_column<std::int32_t>("truth_refine_iterations", "1",
                                     [](const point_row& r) { return stored(r.truth_refine_iterations); }));
  columns.back().attributes.emplace_back("missing_value", missing_integer);
  add(one_value_column<double>("truth_delta_v_change_mps", "m/s",
                               [](const point_row& r) { return stored(r.truth_delta_v_change_mps); }));
  return columns;
}

// Rows [first, first + block.size()) of the table, sorted by point id.
using row_block_reader = std::function<void(std::size_t first, std::vector<point_row>& block)>;

// Rows handed to HDF5 at a time: what the writers hold in memory. Equal to the chunk
// length of the 1-D columns (hdf5_writer chunks ~4096 elements), so that each of their
// chunks is written whole; the chunks of N x K columns that straddle two blocks are
// joined in the dataset's chunk cache (hdf5_writer::create_rows).
constexpr std::size_t rows_per_block = 4096;

// Writes the table file: /points from `read_block`, called for consecutive blocks,
// then /axes, /config and the root attributes. Atomic (hdf5_writer).
void write_table_file(const std::string& path, const table_header& header, std::size_t row_count,
                      std::size_t max_switch_count, const row_block_reader& read_block) {
  if (row_count == 0) throw sweep_file_error("refusing to write an empty sweep table to '" + path + "'");
  // At least one column: HDF5 tools dislike zero-width datasets.
  const std::size_t switch_width = std::max<std::size_t>(max_switch_count, 1);
  try {
    hdf5_writer out(path);
    const auto columns = points_columns(header, switch_width);
    for (const auto& column : columns) {
      const std::string dataset = "/points/" + column.name;
      std::vector<std::size_t> shape{row_count};
      if (column.width > 0) shape.push_back(column.width);
      out.create_rows(dataset, column.type, shape, column.units);
      for (const auto& attribute : column.attributes)
        std::visit([&](const auto& value) { out.set_attribute(dataset, attribute.first, value); }, attribute.second);
    }
    std::vector<point_row> block;
    std::int64_t last_id = -1;
    for (std::size_t first = 0; first < row_count; first += rows_per_block) {
      block.resize(std::min(rows_per_block, row_count - first));
      read_block(first, block);
      for (const auto& row : block) {
        if (row.point_id <= last_id)
          throw sweep_file_error("sweep table rows are not sorted and unique (point " + std::to_string(row.point_id) +
                                 ")");
        last_id = row.point_id;
      }
      for (const auto& column : columns) column.write(out, "/points/" + column.name, first, block);
    }

    for (std::size_t a = 0; a < header.axes.size(); ++a) {
      const auto& axis = header.axes[a];
      out.write_doubles("/axes/" + axis.name, axis.values, axis.units);
      out.set_attribute("/axes/" + axis.name, "dimension", static_cast<std::int64_t>(axis.dimension));
      out.set_attribute("/axes/" + axis.name, "position", static_cast<std::int64_t>(a));
    }
    out.set_attribute("/axes", "shape", shape_text(header.shape));
    out.write_string("/config/sweep_yaml", header.sweep_yaml);
    out.write_string("/config/base_yaml", header.base_yaml);

    out.set_attribute("/", "schema_version", schema_version);
    out.set_attribute("/", "roeopt_version",
                      header.roeopt_version.empty() ? std::string(roeopt::version_string) : header.roeopt_version);
    out.set_attribute("/", "git_commit",
                      header.git_commit.empty() ? std::string(roeopt::git_commit) : header.git_commit);
    out.set_attribute("/", "created_utc", header.created_utc.empty() ? utc_timestamp() : header.created_utc);
    out.set_attribute("/", "threads", static_cast<std::int64_t>(header.threads));
    out.set_attribute("/", "sweep_hash", header.sweep_hash);
    out.set_attribute("/", "total_points", header.total_points);
    out.set_attribute("/", "grid_shape", shape_text(header.shape));
    out.set_attribute("/", "shard", std::to_string(header.shard_index) + "/" + std::to_string(header.shard_count));
    out.set_attribute("/", "rows", static_cast<std::int64_t>(row_count));
    // The xarray/netCDF view, of a complete table only (rows sorted and unique: id = row).
    if (header.shard_count == 1 && static_cast<std::int64_t>(row_count) == header.total_points)
      write_grid_view(out.native_file(), header, path);
    out.commit();
  } catch (const hdf5_error& e) {
    throw sweep_file_error(e.what());
  }
}

}  // namespace

void write_table(const std::string& path, const sweep_table& table) {
  std::size_t max_switch_count = 0;
  for (const auto& row : table.rows) max_switch_count = std::max(max_switch_count, row.switch_times_s.size());
  write_table_file(path, table.header, table.rows.size(), max_switch_count,
                   [&rows = table.rows](std::size_t first, std::vector<point_row>& block) {
                     std::copy_n(rows.begin() + static_cast<std::ptrdiff_t>(first), block.size(), block.begin());
                   });
}

void write_table(const std::string& path, const table_header& header, const journal_reader& journal) {
  const auto& latest = journal.latest();
  std::size_t max_switch_count = 0;
  for (const auto& entry : latest) max_switch_count = std::max<std::size_t>(max_switch_count, entry.switch_count);
  write_table_file(path, header, latest.size(), max_switch_count,
                   [&](std::size_t first, std::vector<point_row>& block) {
                     for (std::size_t r = 0; r < block.size(); ++r) block[r] = journal.read_row(latest[first + r]);
                   });
}

namespace {

// The root attributes and /config of a table file, checked: read_table_in_process's
// header but for its axes (read_axes), which are checked against the grid_shape read here.
table_header read_header(const hdf5_reader& in, const std::string& path) {
  const auto version = in.number_attribute("/", "schema_version");
  const auto hash = in.string_attribute("/", "sweep_hash");
  if (!version || !hash || !in.exists("/points/point_id"))
    throw sweep_file_error(
        path + ": an HDF5 file, but not a roeopt sweep table (no sweep_hash, schema_version or /points/point_id)");
  if (*version != static_cast<double>(schema_version))
    throw sweep_file_error(path + ": sweep table schema_version " + std::to_string(*version) + ", this roeopt reads " +
                           std::to_string(schema_version));
  table_header header;
  header.sweep_hash = *hash;
  const auto string_attribute = [&](const char* name) {
    const auto value = in.string_attribute("/", name);
    if (!value) throw sweep_file_error(path + ": missing root attribute '" + name + "'");
    return *value;
  };
  const auto number_attribute = [&](const char* name) {
    const auto value = in.number_attribute("/", name);
    if (!value) throw sweep_file_error(path + ": missing root attribute '" + name + "'");
    return *value;
  };
  header.total_points =
      integer_in(number_attribute("total_points"), 1, sweep::max_grid_points, path + ": total_points");
  header.threads = static_cast<int>(integer_in(number_attribute("threads"), 0, 1 << 20, path + ": threads"));
  header.shape = parse_shape(string_attribute("grid_shape"), path);
  header.created_utc = string_attribute("created_utc");
  header.roeopt_version = string_attribute("roeopt_version");
  header.git_commit = string_attribute("git_commit");
  std::tie(header.shard_index, header.shard_count) = parse_shard(string_attribute("shard"), header.total_points, path);
  header.sweep_yaml = in.read_string("/config/sweep_yaml");
  header.base_yaml = in.read_string("/config/base_yaml");
  const sweep::sweep_grid grid(header.shape);
  if (grid.size() != header.total_points) throw sweep_file_error(path + ": grid_shape disagrees with total_points");
  return header;
}

// The /axes of a table file of grid `shape`, in their position order (the sweep file's):
// HDF5 lists them by name.
std::vector<table_axis> read_axes(const hdf5_reader& in, const std::vector<std::size_t>& shape,
                                  const std::string& path) {
  std::vector<std::pair<std::int64_t, table_axis>> axes;
  for (const auto& name : in.list("/axes")) {
    const std::string axis_set = "/axes/" + name;
    std::string where = path;  // "PATH: /axes/NAME", the start of this axis's messages
    where += ": ";
    where += axis_set;
    table_axis axis;
    axis.name = name;
    axis.values = in.read_doubles(axis_set);
    const auto dimension = in.number_attribute(axis_set, "dimension");
    const auto position = in.number_attribute(axis_set, "position");
    if (!dimension || !position) throw sweep_file_error(where + " lacks a dimension or position attribute");
    axis.dimension = static_cast<std::size_t>(
        integer_in(*dimension, 0, static_cast<std::int64_t>(shape.size()) - 1, where + " dimension"));
    if (axis.values.size() != shape[axis.dimension])
      throw sweep_file_error(where + " has the wrong length for grid_shape");
    axis.units = in.string_attribute(axis_set, "units").value_or("1");
    axes.emplace_back(integer_in(*position, 0, 1 << 20, where + " position"), std::move(axis));
  }
  std::sort(axes.begin(), axes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<table_axis> sorted;
  sorted.reserve(axes.size());
  for (auto& [position, axis] : axes) sorted.push_back(std::move(axis));
  return sorted;
}

// Reads /points columns of n rows, each checked for its shape before it is read, so that
// a hostile file cannot make the reader allocate what its shape does not promise.
struct points_column_reader {
  const hdf5_reader& in;
  const std::string& path;
  std::size_t n;

  // width 0: a column of n values; else n x width.
  void expect_shape(const std::string& name, std::size_t width) const {
    const auto shape = in.shape("/points/" + name);
    const bool ok =
        width == 0 ? shape == std::vector<std::size_t>{n} : shape.size() == 2 && shape[0] == n && shape[1] == width;
    if (!ok)
      throw sweep_file_error(sweep_error_kind::corrupt, path + ": /points/" + name + " is not aligned with point_id");
  }
  std::vector<double> doubles(const std::string& name) const {
    expect_shape(name, 0);
    auto values = in.read_doubles("/points/" + name);
    if (values.size() != n) throw sweep_file_error(path + ": /points/" + name + " is not aligned with point_id");
    return values;
  }
  std::vector<std::int64_t> integers(const std::string& name) const {
    expect_shape(name, 0);
    auto values = in.read_integers("/points/" + name);
    if (values.size() != n) throw sweep_file_error(path + ": /points/" + name + " is not aligned with point_id");
    return values;
  }
};

// The /points columns as read, before they are checked row by row and become point_rows
// (rows_of); the N x 6 and N x width ones flat, row-major.
struct points_data {
  std::size_t n = 0;
  std::vector<std::int64_t> ids, status, arcs, on_at_start, iterations, warm, warm_kind, path_code, switch_count,
      truth_rounds;
  std::vector<double> dv, propellant, final_mass, burn_time, terminal, min_thrust, gap, time, lambda_m, truth_miss,
      truth_dv_change;
  std::vector<double> lambda, reach, switches;
  std::size_t width = 0;  // K of switch_times_s
  std::vector<std::string> messages;
};

// The N x 6, N x K and string columns of /points into `data`: K is the file's, so it is
// bounded before the N x K column is read.
void read_wide_columns(const points_column_reader& read, points_data& data) {
  const auto& in = read.in;
  const auto& path = read.path;
  const std::size_t n = data.n;
  read.expect_shape("lambda0", 6);
  read.expect_shape("reach_direction", 6);
  data.lambda = in.read_doubles("/points/lambda0");
  if (data.lambda.size() != 6 * n) throw sweep_file_error(path + ": /points/lambda0 is not N x 6");
  data.reach = in.read_doubles("/points/reach_direction");
  if (data.reach.size() != 6 * n) throw sweep_file_error(path + ": /points/reach_direction is not N x 6");
  const auto switch_shape = in.shape("/points/switch_times_s");
  if (switch_shape.size() != 2 || switch_shape[1] > max_switches_per_row)
    throw sweep_file_error(sweep_error_kind::corrupt, path + ": /points/switch_times_s is not N x K with K <= " +
                                                          std::to_string(max_switches_per_row));
  read.expect_shape("switch_times_s", switch_shape[1]);
  read.expect_shape("message", 0);
  data.switches = in.read_doubles("/points/switch_times_s");
  if (switch_shape.size() != 2 || switch_shape[0] != n || data.switches.size() != n * switch_shape[1])
    throw sweep_file_error(path + ": /points/switch_times_s is not N x K");
  data.width = switch_shape[1];
  data.messages = in.read_strings("/points/message");
  if (data.messages.size() != n) throw sweep_file_error(path + ": /points/message is not aligned with point_id");
}

// Every /points column of a table of `total_points` points. No more rows than the grid
// has points (so n x 6 and n x K stay far from overflow), and K bounded.
points_data read_points(const hdf5_reader& in, std::int64_t total_points, const std::string& path) {
  const auto id_shape = in.shape("/points/point_id");
  if (id_shape.size() != 1 || id_shape[0] > static_cast<std::size_t>(total_points))
    throw sweep_file_error(sweep_error_kind::corrupt, path + ": /points/point_id is not a column of at most " +
                                                          std::to_string(total_points) + " rows");
  points_data data;
  data.n = id_shape[0];
  const points_column_reader read{in, path, data.n};
  data.ids = in.read_integers("/points/point_id");
  data.status = read.integers("status");
  data.dv = read.doubles("delta_v_mps");
  data.propellant = read.doubles("propellant_kg");
  data.final_mass = read.doubles("final_mass_kg");
  data.burn_time = read.doubles("burn_time_s");
  data.terminal = read.doubles("terminal_error_m");
  data.min_thrust = read.doubles("min_thrust_N");
  data.gap = read.doubles("optimality_gap");
  data.time = read.doubles("solve_time_s");
  data.lambda_m = read.doubles("lambda_m0");
  data.truth_miss = read.doubles("truth_terminal_error_m");
  data.truth_dv_change = read.doubles("truth_delta_v_change_mps");
  data.arcs = read.integers("burn_arcs");
  data.on_at_start = read.integers("thrust_on_at_start");
  data.iterations = read.integers("iterations");
  data.warm = read.integers("warm_start_from");
  data.warm_kind = read.integers("warm_start_kind");
  data.path_code = read.integers("solve_path");
  data.switch_count = read.integers("switch_count");
  data.truth_rounds = read.integers("truth_refine_iterations");
  read_wide_columns(read, data);
  return data;
}

// The rows of the columns read, each code, count and id checked: a file can hold any
// integers.
std::vector<point_row> rows_of(const points_data& data, std::int64_t total_points, const std::string& path) {
  const std::size_t n = data.n, width = data.width;
  const auto& ids = data.ids;
  std::vector<point_row> rows(n);
  for (std::size_t r = 0; r < n; ++r) {
    const auto bad = [&](const std::string& what) {
      std::string message = path;
      message += ": ";
      message += what;
      message += " at row ";
      message += std::to_string(r);
      return sweep_file_error(message);
    };
    const auto checked_enum = [&](const auto& by_code, std::int64_t code, const char* column) {
      const auto value = enum_of(by_code, code);
      if (!value) throw bad(std::string("unknown ") + column + " code");
      return *value;
    };
    const auto checked_count = [&](std::int64_t stored_value, const char* column) {
      if (!is_stored_count(stored_value)) throw bad(std::string("negative ") + column + " other than -1 (missing)");
      return stored_value;
    };
    auto& row = rows[r];
    row.point_id = ids[r];
    if (row.point_id < 0 || row.point_id >= total_points || (r > 0 && row.point_id <= ids[r - 1]))
      throw bad("point ids out of range or not sorted");
    row.status = checked_enum(point_status_by_code, data.status[r], "status");
    row.message = data.messages[r];
    row.delta_v_mps = double_or_missing(data.dv[r]);
    row.propellant_kg = double_or_missing(data.propellant[r]);
    row.final_mass_kg = double_or_missing(data.final_mass[r]);
    row.burn_time_s = double_or_missing(data.burn_time[r]);
    row.burn_arcs = count_or_missing<std::int32_t>(checked_count(data.arcs[r], "burn_arcs"));
    if (!is_stored_flag(data.on_at_start[r])) throw bad("thrust_on_at_start other than 1, 0, -1");
    row.thrust_on_at_start = flag_or_missing(data.on_at_start[r]);
    row.terminal_error_m = double_or_missing(data.terminal[r]);
    row.min_thrust_N = double_or_missing(data.min_thrust[r]);
    row.optimality_gap = double_or_missing(data.gap[r]);
    row.iterations = static_cast<std::int32_t>(data.iterations[r]);
    row.warm_start_from = count_or_missing<std::int64_t>(checked_count(data.warm[r], "warm_start_from"));
    row.warm_start_kind = checked_enum(warm_start_kind_by_code, data.warm_kind[r], "warm_start_kind");
    row.solve_path = checked_enum(solve_path_by_code, data.path_code[r], "solve_path");
    row.solve_time_s = data.time[r];
    std::array<double, 6> lambda0{};
    for (std::size_t i = 0; i < 6; ++i) lambda0[i] = data.lambda[6 * r + i];
    row.lambda0 = costates_or_missing(lambda0);
    row.lambda_m0 = double_or_missing(data.lambda_m[r]);
    for (std::size_t i = 0; i < 6; ++i) row.reach_minimiser[i] = data.reach[6 * r + i];
    row.truth_terminal_error_m = double_or_missing(data.truth_miss[r]);
    row.truth_refine_iterations =
        count_or_missing<std::int32_t>(checked_count(data.truth_rounds[r], "truth_refine_iterations"));
    row.truth_delta_v_change_mps = double_or_missing(data.truth_dv_change[r]);
    const auto count = data.switch_count[r];
    if (count < 0 || static_cast<std::size_t>(count) > width) throw bad("bad switch_count");
    row.switch_times_s.assign(
        data.switches.begin() + static_cast<std::ptrdiff_t>(width * r),
        data.switches.begin() + static_cast<std::ptrdiff_t>(width * r + static_cast<std::size_t>(count)));
  }
  return rows;
}

}  // namespace

sweep_table read_table_in_process(const std::string& path) {
  if (!std::filesystem::exists(path)) throw sweep_file_error(path + ": no such file");
  sweep_table table;
  try {
    const hdf5_reader in(path);
    table.header = read_header(in, path);
    table.header.axes = read_axes(in, table.header.shape, path);
    table.rows = rows_of(read_points(in, table.header.total_points, path), table.header.total_points, path);
  } catch (const hdf5_error& e) {
    throw sweep_file_error(e.what());
  } catch (const std::out_of_range& e) {
    throw sweep_file_error(path + ": inconsistent sweep table (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {
    throw sweep_file_error(path + ": inconsistent sweep table (" + e.what() + ")");
  }
  return table;
}

}  // namespace roeopt
