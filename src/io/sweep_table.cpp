#include "io/sweep_table.hpp"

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
#include "io/row_fields.hpp"
#include "io/sweep_journal.hpp"
#include "io/text_util.hpp"
#include "roeopt_version.hpp"
#include "sweep/sweep_grid.hpp"

namespace roeopt {

using sweep::point_row;

namespace {

// 2: the truth columns.
// 3: warm_start_kind; 4: the passive-safety columns; 5: delta_v_without_eclipse_mps.
constexpr std::int64_t schema_version = 5;
// The oldest schema read: a schema-3 table lacks the columns of row fields added since
// (row_field::since_schema), which read as missing.
constexpr std::int64_t oldest_schema_version = 3;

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

// A field's stored value in `row` (io/row_fields.hpp).
stored_value stored_in(const row_field& field, const point_row& row) {
  stored_value value;
  field.store(row, value);
  return value;
}

// The /points columns of one field: one, or for a list its padded N x K values and their
// count.
void add_field_columns(std::vector<points_column>& columns, const row_field& field, std::size_t switch_width) {
  const auto* f = &field;  // the table outlives every column
  const auto integer = [f](const point_row& r) { return stored_in(*f, r).integer; };
  switch (field.kind) {
    case stored_kind::int8:
      columns.push_back(one_value_column<std::int8_t>(
          field.name, field.units, [integer](const point_row& r) { return static_cast<std::int8_t>(integer(r)); }));
      break;
    case stored_kind::int32:
      columns.push_back(one_value_column<std::int32_t>(
          field.name, field.units, [integer](const point_row& r) { return static_cast<std::int32_t>(integer(r)); }));
      break;
    case stored_kind::int64: columns.push_back(one_value_column<std::int64_t>(field.name, field.units, integer)); break;
    case stored_kind::float64:
      columns.push_back(one_value_column<double>(field.name, field.units,
                                                 [f](const point_row& r) { return stored_in(*f, r).number; }));
      break;
    case stored_kind::float64x6:
      columns.push_back(row_vector_column(field.name, field.units, 6, [f](const point_row& r, double* out) {
        const auto six = stored_in(*f, r).six;
        std::copy(six.begin(), six.end(), out);
      }));
      break;
    case stored_kind::float64_list:
      columns.push_back(
          row_vector_column(field.name, field.units, switch_width, [f, switch_width](const point_row& r, double* out) {
            const auto list = stored_in(*f, r).list;
            std::fill(out, out + switch_width, NAN);
            std::copy(list.begin(), list.end(), out);
          }));
      columns.push_back(one_value_column<std::int32_t>(field.count_column, "1", [f](const point_row& r) {
        return static_cast<std::int32_t>(stored_in(*f, r).list.size());
      }));
      break;
    case stored_kind::text:
      columns.push_back(one_value_column<std::string>(field.name, field.units,
                                                      [f](const point_row& r) { return stored_in(*f, r).text; }));
      break;
  }
  // A list's two columns take no attributes (row_fields gives it none).
  if (field.kind != stored_kind::float64_list) columns.back().attributes = field.attributes;
}

// The /points columns in creation order (sweep_table.hpp), for both the in-memory and the
// journal-streaming writer: point_id, the axes, then every row field. `switch_width` is
// the padded width K of the list field.
std::vector<points_column> points_columns(const table_header& header, std::size_t switch_width) {
  std::vector<points_column> columns;
  columns.push_back(one_value_column<std::int64_t>("point_id", "1", [](const point_row& r) { return r.point_id; }));
  const sweep::sweep_grid grid(header.shape);
  for (const auto& axis : header.axes)
    columns.push_back(one_value_column<double>(
        axis.name, axis.units, [grid, values = axis.values, dimension = axis.dimension](const point_row& r) {
          return values.at(grid.index_of(r.point_id, dimension));
        }));
  for (const auto& field : row_fields()) add_field_columns(columns, field, switch_width);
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
  if (!(*version >= static_cast<double>(oldest_schema_version) && *version <= static_cast<double>(schema_version) &&
        *version == std::floor(*version)))
    throw sweep_file_error(path + ": sweep table schema_version " + std::to_string(*version) + ", this roeopt reads " +
                           std::to_string(oldest_schema_version) + " to " + std::to_string(schema_version));
  table_header header;
  header.schema_version = static_cast<int>(*version);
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

// One field's /points column(s) as read, before they are checked row by row: flat,
// row-major for N x 6 and N x K.
struct field_column {
  std::vector<std::int64_t> integers;
  std::vector<double> numbers;
  std::vector<std::string> texts;
  std::vector<std::int64_t> counts;  // float64_list: its count column
  std::size_t width = 0;             // float64x6: 6; float64_list: K
};

// The column(s) of `field`, each checked for its shape before it is read. A list's K is
// the file's, so it is bounded before the N x K column is read.
field_column read_field(const points_column_reader& read, const row_field& field) {
  const auto& in = read.in;
  const auto& path = read.path;
  const std::string dataset = std::string("/points/") + field.name;
  field_column column;
  switch (field.kind) {
    case stored_kind::int8:
    case stored_kind::int32:
    case stored_kind::int64: column.integers = read.integers(field.name); break;
    case stored_kind::float64: column.numbers = read.doubles(field.name); break;
    case stored_kind::float64x6:
      read.expect_shape(field.name, 6);
      column.width = 6;
      column.numbers = in.read_doubles(dataset);
      if (column.numbers.size() != 6 * read.n) throw sweep_file_error(path + ": " + dataset + " is not N x 6");
      break;
    case stored_kind::float64_list: {
      column.counts = read.integers(field.count_column);
      const auto shape = in.shape(dataset);
      if (shape.size() != 2 || shape[1] > max_switches_per_row)
        throw sweep_file_error(sweep_error_kind::corrupt, path + ": " + dataset + " is not N x K with K <= " +
                                                              std::to_string(max_switches_per_row));
      read.expect_shape(field.name, shape[1]);
      column.width = shape[1];
      column.numbers = in.read_doubles(dataset);
      if (column.numbers.size() != read.n * column.width)
        throw sweep_file_error(path + ": " + dataset + " is not N x K");
      break;
    }
    case stored_kind::text:
      read.expect_shape(field.name, 0);
      column.texts = in.read_strings(dataset);
      if (column.texts.size() != read.n)
        throw sweep_file_error(path + ": " + dataset + " is not aligned with point_id");
      break;
  }
  return column;
}

// Row r of a field's column as its stored value; a list's count is checked against K.
void stored_at(const row_field& field, const field_column& column, std::size_t r, stored_value& value) {
  switch (field.kind) {
    case stored_kind::int8:
    case stored_kind::int32:
    case stored_kind::int64: value.integer = column.integers[r]; break;
    case stored_kind::float64: value.number = column.numbers[r]; break;
    case stored_kind::float64x6:
      std::copy_n(column.numbers.begin() + static_cast<std::ptrdiff_t>(6 * r), 6, value.six.begin());
      break;
    case stored_kind::float64_list: {
      const auto count = column.counts[r];
      if (count < 0 || static_cast<std::size_t>(count) > column.width)
        throw stored_value_error(std::string("bad ") + field.count_column);
      const auto first = column.numbers.begin() + static_cast<std::ptrdiff_t>(column.width * r);
      value.list.assign(first, first + static_cast<std::ptrdiff_t>(count));
      break;
    }
    case stored_kind::text: value.text = column.texts[r]; break;
  }
}

// Every row of the table: its point ids (in range, sorted, unique), then every field of
// every row, each code and count checked (a file can hold any integers). No more rows
// than the grid has points, so n x 6 and n x K stay far from overflow.
std::vector<point_row> read_rows(const hdf5_reader& in, std::int64_t total_points, int version,
                                 const std::string& path) {
  const auto id_shape = in.shape("/points/point_id");
  if (id_shape.size() != 1 || id_shape[0] > static_cast<std::size_t>(total_points))
    throw sweep_file_error(sweep_error_kind::corrupt, path + ": /points/point_id is not a column of at most " +
                                                          std::to_string(total_points) + " rows");
  const std::size_t n = id_shape[0];
  const points_column_reader read{in, path, n};
  const auto ids = in.read_integers("/points/point_id");
  const auto& fields = row_fields();
  std::vector<field_column> columns;
  columns.reserve(fields.size());
  for (const auto& field : fields)
    columns.push_back(field.since_schema <= version ? read_field(read, field) : field_column{});
  std::vector<point_row> rows(n);
  stored_value value;
  for (std::size_t r = 0; r < n; ++r) {
    const auto at_row = [&](const std::string& what) {
      std::string message = path;
      message += ": ";
      message += what;
      message += " at row ";
      message += std::to_string(r);
      return sweep_file_error(message);
    };
    auto& row = rows[r];
    row.point_id = ids[r];
    if (row.point_id < 0 || row.point_id >= total_points || (r > 0 && row.point_id <= ids[r - 1]))
      throw at_row("point ids out of range or not sorted");
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (fields[k].since_schema > version) continue;  // not in this table: missing (the row's default)
      try {
        stored_at(fields[k], columns[k], r, value);
        fields[k].load(row, value);
      } catch (const stored_value_error& e) {
        throw at_row(e.what());
      }
    }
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
    table.rows = read_rows(in, table.header.total_points, table.header.schema_version, path);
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
