#include "io/sweep_table.hpp"
#include "io/text_util.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <variant>

#include "io/grid_view.hpp"
#include "io/hdf5_file.hpp"
#include "roeopt_version.hpp"
#include "sweep/sweep_grid.hpp"

namespace roeopt {

using sweep::point_row;
using sweep::point_status;

namespace {

// The solve_path codes: solve_path's enumerators in order ("0=none,1=free_drift,...").
constexpr int solve_path_count = static_cast<int>(solve_path::impulsive_seed) + 1;
bool solve_path_code_ok(long long code) { return code >= 0 && code < solve_path_count; }
std::string solve_path_codes() {
  std::string codes;
  for (int c = 0; c < solve_path_count; ++c)
    codes += (c ? "," : "") + std::to_string(c) + "=" + to_string(static_cast<solve_path>(c));
  return codes;
}


// 2: the truth columns (issue 9).
constexpr std::int64_t schema_version = 3;  // 3: warm_start_kind
// 02: rows carry the truth columns (issue 9); a 01 journal is refused as foreign.
constexpr char journal_magic[8] = {'R', 'S', 'J', 'R', 'N', 'L', '0', '3'};  // 03: warm_start_kind
constexpr std::uint32_t max_record_bytes = 64u << 20;  // a sanity bound: a torn length field reads as garbage
constexpr char record_header = 'H';
constexpr char record_row = 'R';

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
      throw sweep_file_error(sweep_error_kind::corrupt, path + ": bad grid_shape attribute '" + text.substr(0, 80) + "'");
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


std::uint32_t crc32(const char* data, std::size_t size) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ static_cast<unsigned char>(data[i])) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

class byte_writer {
 public:
  template <class T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const char*>(&value);
    m_bytes.insert(m_bytes.end(), p, p + sizeof(T));
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    m_bytes.insert(m_bytes.end(), s.begin(), s.end());
  }
  // [length][crc][payload]
  std::string framed() const {
    std::string out(8 + m_bytes.size(), '\0');
    const auto length = static_cast<std::uint32_t>(m_bytes.size());
    const std::uint32_t crc = crc32(m_bytes.data(), m_bytes.size());
    std::memcpy(out.data(), &length, 4);
    std::memcpy(out.data() + 4, &crc, 4);
    if (!m_bytes.empty()) std::memcpy(out.data() + 8, m_bytes.data(), m_bytes.size());
    return out;
  }

 private:
  std::vector<char> m_bytes;
};

class byte_reader {
 public:
  byte_reader(const char* data, std::size_t size) : m_data(data), m_size(size) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T value;
    std::memcpy(&value, m_data + m_at, sizeof(T));
    m_at += sizeof(T);
    return value;
  }
  // A string of at most `max_bytes`, whatever its length field says.
  std::string get_string(std::size_t max_bytes) {
    const auto n = get<std::uint32_t>();
    if (n > max_bytes) throw sweep_file_error("journal string of " + std::to_string(n) + " bytes (at most " +
                                              std::to_string(max_bytes) + ")");
    need(n);
    std::string s(m_data + m_at, n);
    m_at += n;
    return s;
  }
  bool at_end() const { return m_at == m_size; }

  std::size_t remaining() const { return m_size - m_at; }

 private:
  void need(std::size_t n) const {
    if (n > m_size - m_at) throw sweep_file_error("journal record shorter than its contents");
  }
  const char* m_data;
  std::size_t m_size;
  std::size_t m_at = 0;
};

std::string encode_row(const point_row& row) {
  byte_writer out;
  out.put(record_row);
  out.put(row.point_id);
  out.put(static_cast<std::int8_t>(row.status));
  out.put_string(row.message);
  for (double v : {row.delta_v_mps, row.propellant_kg, row.final_mass_kg, row.burn_time_s}) out.put(v);
  out.put(row.burn_arcs);
  out.put(row.thrust_on_at_start);
  for (double v : {row.terminal_error_m, row.min_thrust_N, row.optimality_gap}) out.put(v);
  out.put(row.iterations);
  out.put(row.warm_start_from);
  out.put(row.warm_start_kind);
  out.put(row.solve_path);
  out.put(row.solve_time_s);
  for (double v : row.lambda0) out.put(v);
  out.put(row.lambda_m0);
  for (double v : row.reach_direction) out.put(v);
  out.put(static_cast<std::uint32_t>(row.switch_times_s.size()));
  for (double v : row.switch_times_s) out.put(v);
  out.put(row.truth_terminal_error_m);
  out.put(row.truth_refine_iterations);
  out.put(row.truth_delta_v_change_mps);
  return out.framed();
}

point_row decode_row(byte_reader& in) {
  point_row row;
  row.point_id = in.get<std::int64_t>();
  const auto status = in.get<std::int8_t>();
  if (status < 0 || status > 2) throw sweep_file_error("journal row with an unknown status code");
  row.status = static_cast<point_status>(status);
  row.message = in.get_string(max_message_bytes);
  row.delta_v_mps = in.get<double>();
  row.propellant_kg = in.get<double>();
  row.final_mass_kg = in.get<double>();
  row.burn_time_s = in.get<double>();
  row.burn_arcs = in.get<std::int32_t>();
  row.thrust_on_at_start = in.get<std::int8_t>();
  row.terminal_error_m = in.get<double>();
  row.min_thrust_N = in.get<double>();
  row.optimality_gap = in.get<double>();
  row.iterations = in.get<std::int32_t>();
  row.warm_start_from = in.get<std::int64_t>();
  row.warm_start_kind = in.get<std::int8_t>();
  if (row.warm_start_kind < 0 || row.warm_start_kind > 3)
    throw sweep_file_error("journal row with an unknown warm_start_kind code");
  row.solve_path = in.get<std::int8_t>();
  if (!solve_path_code_ok(row.solve_path)) throw sweep_file_error("journal row with an unknown solve_path code");
  row.solve_time_s = in.get<double>();
  for (double& v : row.lambda0) v = in.get<double>();
  row.lambda_m0 = in.get<double>();
  for (double& v : row.reach_direction) v = in.get<double>();
  const auto switches = in.get<std::uint32_t>();
  // Checked before anything is reserved: a count the record cannot hold is not ours.
  if (switches > max_switches_per_row || switches > in.remaining() / sizeof(double))
    throw sweep_file_error("journal row with " + std::to_string(switches) + " switch times (at most " +
                           std::to_string(max_switches_per_row) + ", and what the record holds)");
  row.switch_times_s.reserve(switches);
  for (std::uint32_t k = 0; k < switches; ++k) row.switch_times_s.push_back(in.get<double>());
  row.truth_terminal_error_m = in.get<double>();
  row.truth_refine_iterations = in.get<std::int32_t>();
  row.truth_delta_v_change_mps = in.get<double>();
  if (!in.at_end()) throw sweep_file_error("journal row longer than its contents");
  return row;
}

std::string encode_header(const journal_header& header) {
  byte_writer out;
  out.put(record_header);
  out.put_string(header.sweep_hash);
  out.put(header.total_points);
  out.put(static_cast<std::int32_t>(header.shard_index));
  out.put(static_cast<std::int32_t>(header.shard_count));
  out.put_string(header.roeopt_version);
  out.put_string(header.git_commit);
  return out.framed();
}

void write_all(int fd, const std::string& bytes, const std::string& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw sweep_file_error("cannot write journal '" + path + "': " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
}

void sync_directory_of(const std::string& path) {
  auto directory = std::filesystem::path(path).parent_path();
  if (directory.empty()) directory = ".";
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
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
  std::string name;                 // under /points
  element_type type = element_type::float64;
  std::size_t width = 0;            // 0: one value a row (1-D); else N x width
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

// The /points columns in creation order: the one list of them (sweep_table.hpp), for
// both the in-memory and the journal-streaming writer. `switch_width` is the padded
// width K of switch_times_s.
std::vector<points_column> points_columns(const table_header& header, std::size_t switch_width) {
  std::vector<points_column> columns;
  const auto add = [&](points_column column) { columns.push_back(std::move(column)); };
  add(one_value_column<std::int64_t>("point_id", "1", [](const point_row& r) { return r.point_id; }));
  const sweep::sweep_grid grid(header.shape);
  for (const auto& axis : header.axes)
    add(one_value_column<double>(axis.name, axis.units, [grid, values = axis.values, dimension = axis.dimension](
                                                             const point_row& r) {
      return values.at(grid.index_of(r.point_id, dimension));
    }));
  add(one_value_column<std::int8_t>("status", "1",
                                    [](const point_row& r) { return static_cast<std::int8_t>(r.status); }));
  columns.back().attributes.emplace_back("codes", std::string("0=converged,1=infeasible,2=failed"));
  add(one_value_column<double>("delta_v_mps", "m/s", [](const point_row& r) { return r.delta_v_mps; }));
  add(one_value_column<double>("propellant_kg", "kg", [](const point_row& r) { return r.propellant_kg; }));
  add(one_value_column<double>("final_mass_kg", "kg", [](const point_row& r) { return r.final_mass_kg; }));
  add(one_value_column<double>("burn_time_s", "s", [](const point_row& r) { return r.burn_time_s; }));
  add(one_value_column<std::int32_t>("burn_arcs", "1", [](const point_row& r) { return r.burn_arcs; }));
  columns.back().attributes.emplace_back("missing_value", std::int64_t{-1});
  add(one_value_column<std::int8_t>("thrust_on_at_start", "1",
                                    [](const point_row& r) { return r.thrust_on_at_start; }));
  columns.back().attributes.emplace_back("missing_value", std::int64_t{-1});
  add(one_value_column<double>("terminal_error_m", "m", [](const point_row& r) { return r.terminal_error_m; }));
  add(one_value_column<double>("min_thrust_N", "N", [](const point_row& r) { return r.min_thrust_N; }));
  add(one_value_column<double>("optimality_gap", "1", [](const point_row& r) { return r.optimality_gap; }));
  add(one_value_column<std::int32_t>("iterations", "1", [](const point_row& r) { return r.iterations; }));
  add(one_value_column<std::int64_t>("warm_start_from", "1", [](const point_row& r) { return r.warm_start_from; }));
  columns.back().attributes.emplace_back("cold_start", std::int64_t{-1});
  add(one_value_column<std::int8_t>("warm_start_kind", "1", [](const point_row& r) { return r.warm_start_kind; }));
  columns.back().attributes.emplace_back("codes", std::string("0=cold,1=extrapolated,2=parent,3=structure"));
  add(one_value_column<std::int8_t>("solve_path", "1", [](const point_row& r) { return r.solve_path; }));
  columns.back().attributes.emplace_back("codes", solve_path_codes());
  add(one_value_column<double>("solve_time_s", "s", [](const point_row& r) { return r.solve_time_s; }));
  add(row_vector_column("lambda0", "kg/m", 6,
                        [](const point_row& r, double* out) { std::copy(r.lambda0.begin(), r.lambda0.end(), out); }));
  add(one_value_column<double>("lambda_m0", "1", [](const point_row& r) { return r.lambda_m0; }));
  add(row_vector_column("reach_direction", "1", 6, [](const point_row& r, double* out) {
    std::copy(r.reach_direction.begin(), r.reach_direction.end(), out);
  }));
  add(row_vector_column("switch_times_s", "s", switch_width, [switch_width](const point_row& r, double* out) {
    std::fill(out, out + switch_width, NAN);
    std::copy(r.switch_times_s.begin(), r.switch_times_s.end(), out);
  }));
  add(one_value_column<std::int32_t>("switch_count", "1", [](const point_row& r) {
    return static_cast<std::int32_t>(r.switch_times_s.size());
  }));
  add(one_value_column<std::string>("message", "1", [](const point_row& r) { return r.message; }));
  // The truth check (issue 9): NaN / -1 where the sweep did not fly its answers.
  add(one_value_column<double>("truth_terminal_error_m", "m", [](const point_row& r) { return r.truth_terminal_error_m; }));
  add(one_value_column<std::int32_t>("truth_refine_iterations", "1",
                                     [](const point_row& r) { return r.truth_refine_iterations; }));
  columns.back().attributes.emplace_back("missing_value", std::int64_t{-1});
  add(one_value_column<double>("truth_delta_v_change_mps", "m/s",
                               [](const point_row& r) { return r.truth_delta_v_change_mps; }));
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
    out.set_attribute("/", "git_commit", header.git_commit.empty() ? std::string(roeopt::git_commit) : header.git_commit);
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

sweep_table read_table_in_process(const std::string& path) {
  if (!std::filesystem::exists(path)) throw sweep_file_error(path + ": no such file");
  sweep_table table;
  try {
    const hdf5_reader in(path);
    const auto version = in.number_attribute("/", "schema_version");
    const auto hash = in.string_attribute("/", "sweep_hash");
    if (!version || !hash || !in.exists("/points/point_id"))
      throw sweep_file_error(path + ": an HDF5 file, but not a roeopt sweep table (no sweep_hash, schema_version or /points/point_id)");
    if (*version != static_cast<double>(schema_version))
      throw sweep_file_error(path + ": sweep table schema_version " + std::to_string(*version) +
                             ", this roeopt reads " + std::to_string(schema_version));
    auto& header = table.header;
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

    std::vector<std::pair<std::int64_t, table_axis>> axes;
    for (const auto& name : in.list("/axes")) {
      table_axis axis;
      axis.name = name;
      axis.values = in.read_doubles("/axes/" + name);
      const auto dimension = in.number_attribute("/axes/" + name, "dimension");
      const auto position = in.number_attribute("/axes/" + name, "position");
      if (!dimension || !position)
        throw sweep_file_error(path + ": /axes/" + name + " lacks a dimension or position attribute");
      axis.dimension = static_cast<std::size_t>(integer_in(*dimension, 0, static_cast<std::int64_t>(header.shape.size()) - 1,
                                                           path + ": /axes/" + name + " dimension"));
      if (axis.values.size() != header.shape[axis.dimension])
        throw sweep_file_error(path + ": /axes/" + name + " has the wrong length for grid_shape");
      axis.units = in.string_attribute("/axes/" + name, "units").value_or("1");
      axes.emplace_back(integer_in(*position, 0, 1 << 20, path + ": /axes/" + name + " position"), std::move(axis));
    }
    std::sort(axes.begin(), axes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& [position, axis] : axes) header.axes.push_back(std::move(axis));

    // Every column is checked for its shape before it is read: no more rows than the grid
    // has points (so n x 6 and n x K below stay far from overflow), and K bounded.
    const auto id_shape = in.shape("/points/point_id");
    if (id_shape.size() != 1 || id_shape[0] > static_cast<std::size_t>(header.total_points))
      throw sweep_file_error(sweep_error_kind::corrupt, path + ": /points/point_id is not a column of at most " +
                                                            std::to_string(header.total_points) + " rows");
    const std::size_t n = id_shape[0];
    const auto expect_shape = [&](const std::string& name, std::size_t width) {
      const auto shape = in.shape("/points/" + name);
      const bool ok = width == 0 ? shape == std::vector<std::size_t>{n}
                                 : shape.size() == 2 && shape[0] == n && shape[1] == width;
      if (!ok)
        throw sweep_file_error(sweep_error_kind::corrupt, path + ": /points/" + name + " is not aligned with point_id");
    };
    const auto ids = in.read_integers("/points/point_id");
    const auto column = [&](const std::string& name) {
      expect_shape(name, 0);
      const auto values = in.read_doubles("/points/" + name);
      if (values.size() != n) throw sweep_file_error(path + ": /points/" + name + " is not aligned with point_id");
      return values;
    };
    const auto integers = [&](const std::string& name) {
      expect_shape(name, 0);
      const auto values = in.read_integers("/points/" + name);
      if (values.size() != n) throw sweep_file_error(path + ": /points/" + name + " is not aligned with point_id");
      return values;
    };
    const auto status = integers("status");
    const auto dv = column("delta_v_mps"), propellant = column("propellant_kg"), final_mass = column("final_mass_kg"),
               burn_time = column("burn_time_s"), terminal = column("terminal_error_m"),
               min_thrust = column("min_thrust_N"), gap = column("optimality_gap"), time = column("solve_time_s"),
               lambda_m = column("lambda_m0"), truth_miss = column("truth_terminal_error_m"),
               truth_dv_change = column("truth_delta_v_change_mps");
    const auto arcs = integers("burn_arcs"), on_at_start = integers("thrust_on_at_start"),
               iterations = integers("iterations"), warm = integers("warm_start_from"),
               warm_kind = integers("warm_start_kind"), path_code = integers("solve_path"),
               switch_count = integers("switch_count"), truth_rounds = integers("truth_refine_iterations");
    expect_shape("lambda0", 6);
    expect_shape("reach_direction", 6);
    const auto lambda = in.read_doubles("/points/lambda0");
    if (lambda.size() != 6 * n) throw sweep_file_error(path + ": /points/lambda0 is not N x 6");
    const auto reach = in.read_doubles("/points/reach_direction");
    if (reach.size() != 6 * n) throw sweep_file_error(path + ": /points/reach_direction is not N x 6");
    const auto switch_shape = in.shape("/points/switch_times_s");
    if (switch_shape.size() != 2 || switch_shape[1] > max_switches_per_row)
      throw sweep_file_error(sweep_error_kind::corrupt, path + ": /points/switch_times_s is not N x K with K <= " +
                                                            std::to_string(max_switches_per_row));
    expect_shape("switch_times_s", switch_shape[1]);
    expect_shape("message", 0);
    const auto switches = in.read_doubles("/points/switch_times_s");
    if (switch_shape.size() != 2 || switch_shape[0] != n || switches.size() != n * switch_shape[1])
      throw sweep_file_error(path + ": /points/switch_times_s is not N x K");
    const std::size_t width = switch_shape[1];
    const auto messages = in.read_strings("/points/message");
    if (messages.size() != n) throw sweep_file_error(path + ": /points/message is not aligned with point_id");

    table.rows.resize(n);
    for (std::size_t r = 0; r < n; ++r) {
      auto& row = table.rows[r];
      row.point_id = ids[r];
      if (row.point_id < 0 || row.point_id >= header.total_points || (r > 0 && row.point_id <= ids[r - 1]))
        throw sweep_file_error(path + ": point ids out of range or not sorted at row " + std::to_string(r));
      if (status[r] < 0 || status[r] > 2) throw sweep_file_error(path + ": unknown status code at row " + std::to_string(r));
      row.status = static_cast<point_status>(status[r]);
      row.message = messages[r];
      row.delta_v_mps = dv[r];
      row.propellant_kg = propellant[r];
      row.final_mass_kg = final_mass[r];
      row.burn_time_s = burn_time[r];
      row.burn_arcs = static_cast<std::int32_t>(arcs[r]);
      row.thrust_on_at_start = static_cast<std::int8_t>(on_at_start[r]);
      row.terminal_error_m = terminal[r];
      row.min_thrust_N = min_thrust[r];
      row.optimality_gap = gap[r];
      row.iterations = static_cast<std::int32_t>(iterations[r]);
      row.warm_start_from = warm[r];
      if (warm_kind[r] < 0 || warm_kind[r] > 3)
        throw sweep_file_error(path + ": unknown warm_start_kind code at row " + std::to_string(r));
      row.warm_start_kind = static_cast<std::int8_t>(warm_kind[r]);
      if (!solve_path_code_ok(path_code[r]))
        throw sweep_file_error(path + ": unknown solve_path code at row " + std::to_string(r));
      row.solve_path = static_cast<std::int8_t>(path_code[r]);
      row.solve_time_s = time[r];
      for (std::size_t i = 0; i < 6; ++i) row.lambda0[i] = lambda[6 * r + i];
      row.lambda_m0 = lambda_m[r];
      for (std::size_t i = 0; i < 6; ++i) row.reach_direction[i] = reach[6 * r + i];
      row.truth_terminal_error_m = truth_miss[r];
      row.truth_refine_iterations = static_cast<std::int32_t>(truth_rounds[r]);
      row.truth_delta_v_change_mps = truth_dv_change[r];
      if (switch_count[r] < 0 || static_cast<std::size_t>(switch_count[r]) > width)
        throw sweep_file_error(path + ": bad switch_count at row " + std::to_string(r));
      row.switch_times_s.assign(switches.begin() + static_cast<std::ptrdiff_t>(width * r),
                                switches.begin() + static_cast<std::ptrdiff_t>(width * r + static_cast<std::size_t>(switch_count[r])));
    }
  } catch (const hdf5_error& e) {
    throw sweep_file_error(e.what());
  } catch (const std::out_of_range& e) {
    throw sweep_file_error(path + ": inconsistent sweep table (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {
    throw sweep_file_error(path + ": inconsistent sweep table (" + e.what() + ")");
  }
  return table;
}

sweep_table merge_tables(const std::vector<std::string>& paths) {
  if (paths.empty()) throw sweep_file_error("merge needs at least one shard file");
  sweep_table merged;
  std::map<std::int64_t, std::string> owner;  // point id -> file
  for (const auto& path : paths) {
    sweep_table shard = read_table(path);
    if (&path == &paths.front()) {
      merged.header = shard.header;
    } else {
      const auto& first = merged.header;
      if (shard.header.sweep_hash != first.sweep_hash || shard.header.shape != first.shape)
        throw sweep_file_error(sweep_error_kind::mismatch,
                               "refusing to merge: " + path + " is from a different sweep than " + paths.front() +
                                   " (sweep_hash " + shard.header.sweep_hash + " vs " + first.sweep_hash + ")");
      merged.header.threads = std::max(merged.header.threads, shard.header.threads);
    }
    for (auto& row : shard.rows) {
      const auto [it, fresh] = owner.emplace(row.point_id, path);
      if (!fresh)
        throw sweep_file_error(sweep_error_kind::mismatch, "refusing to merge: point " + std::to_string(row.point_id) +
                                                               " appears in both " + it->second + " and " + path);
      merged.rows.push_back(std::move(row));
    }
  }
  const std::int64_t total = merged.header.total_points;
  if (static_cast<std::int64_t>(merged.rows.size()) != total) {
    std::string first_missing;
    int listed = 0;
    for (std::int64_t id = 0; id < total && listed < 5; ++id)
      if (!owner.count(id)) first_missing += (listed++ ? ", " : "") + std::to_string(id);
    throw sweep_file_error(sweep_error_kind::mismatch,
                           "refusing to merge: " + std::to_string(total - static_cast<std::int64_t>(merged.rows.size())) +
                               " of " + std::to_string(total) + " points are missing (first: " + first_missing +
                               "); is a shard file missing?");
  }
  std::sort(merged.rows.begin(), merged.rows.end(),
            [](const point_row& a, const point_row& b) { return a.point_id < b.point_id; });
  merged.header.shard_index = 1;
  merged.header.shard_count = 1;
  merged.header.created_utc.clear();
  return merged;
}

std::string journal_path_for(const std::string& output_path) { return output_path + ".journal"; }

const char* to_string(sweep_error_kind kind) {
  switch (kind) {
    case sweep_error_kind::io: return "io";
    case sweep_error_kind::corrupt: return "corrupt";
    case sweep_error_kind::mismatch: return "mismatch";
    case sweep_error_kind::version_changed: return "version_changed";
    case sweep_error_kind::locked: return "locked";
    case sweep_error_kind::needs_resume: return "needs_resume";
  }
  return "unknown";
}

sweep_error_kind to_sweep_error_kind(const std::string& text) {
  for (auto kind : {sweep_error_kind::io, sweep_error_kind::corrupt, sweep_error_kind::mismatch,
                    sweep_error_kind::version_changed, sweep_error_kind::locked, sweep_error_kind::needs_resume})
    if (text == to_string(kind)) return kind;
  throw std::invalid_argument("unknown sweep error kind '" + text + "'");
}

std::string lock_path_for(const std::string& output_path) { return output_path + ".lock"; }

output_lock::output_lock(const std::string& output_path) : m_path(lock_path_for(output_path)) {
  // The holder removes the lock file when it is done; a process that opened the old file
  // just before would then hold a lock on a removed file while a third locks a new one.
  // So after locking, the file we hold must still be the one at m_path; if not, retry.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(m_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw sweep_file_error(sweep_error_kind::io, "cannot create the lock file '" + m_path + "': " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      std::string holder;
      if (error == EWOULDBLOCK) {
        char text[32] = {};
        const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
        holder = n > 0 ? std::string(text, static_cast<std::size_t>(n)) : std::string();
        while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
        if (holder.empty() || holder.find_first_not_of("0123456789") != std::string::npos) holder.clear();
      }
      ::close(fd);
      if (error != EWOULDBLOCK)
        throw sweep_file_error(sweep_error_kind::io, "cannot lock '" + m_path + "': " + std::strerror(error));
      throw sweep_file_error(sweep_error_kind::locked,
                             "'" + output_path + "' is in use: its lock " + m_path + " is held by " +
                                 (holder.empty() ? std::string("another process (its PID not yet written)")
                                                 : "process " + holder) +
                                 "; wait for that run to finish (or stop it), then retry");
    }
    struct stat held {}, named {};
    if (::fstat(fd, &held) == 0 && ::stat(m_path.c_str(), &named) == 0 && held.st_dev == named.st_dev &&
        held.st_ino == named.st_ino) {
      const std::string pid = std::to_string(static_cast<long long>(::getpid())) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        const std::string reason = std::strerror(errno);
        ::close(fd);
        throw sweep_file_error(sweep_error_kind::io, "cannot write the lock file '" + m_path + "': " + reason);
      }
      m_fd = fd;
      return;
    }
    ::close(fd);  // removed or replaced since we opened it: try the file now there
  }
  throw sweep_file_error(sweep_error_kind::io, "cannot lock '" + m_path + "': it keeps being replaced");
}

output_lock::~output_lock() {
  // Removed while still held (see the constructor), then released.
  ::unlink(m_path.c_str());
  ::close(m_fd);
}

sweep_journal::sweep_journal(std::string path, int fd, std::uint64_t size)
    : m_path(std::move(path)), m_fd(fd), m_last_sync_s(monotonic_s()), m_size(size) {}

sweep_journal::~sweep_journal() {
  if (m_fd >= 0) {
    ::fsync(m_fd);
    ::close(m_fd);
  }
}

std::unique_ptr<sweep_journal> sweep_journal::create(const std::string& path, const journal_header& header) {
  const std::string temp = path + ".tmp-" + std::to_string(static_cast<long long>(::getpid()));
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw sweep_file_error("cannot create journal '" + temp + "': " + std::strerror(errno));
  const std::string start = std::string(journal_magic, sizeof journal_magic) + encode_header(header);
  try {
    write_all(fd, start, temp);
    if (::fsync(fd) != 0) throw sweep_file_error("cannot sync journal '" + temp + "': " + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    ::unlink(temp.c_str());
    throw;
  }
  ::close(fd);
  // The header appears complete or not at all.
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temp.c_str());
    throw sweep_file_error("cannot create journal '" + path + "': " + reason);
  }
  sync_directory_of(path);
  const int append_fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (append_fd < 0) throw sweep_file_error("cannot open journal '" + path + "': " + std::strerror(errno));
  return std::unique_ptr<sweep_journal>(new sweep_journal(path, append_fd, start.size()));
}

namespace {

// A file read front to back through a buffer of one record plus a read-ahead: a
// journal may be far larger than what a sweep should hold in memory.
class sequential_reader {
 public:
  sequential_reader(int fd, std::string path) : m_fd(fd), m_path(std::move(path)) {}

  // Makes the next `n` bytes available at data(); false if the file ends first.
  bool ensure(std::size_t n) {
    if (m_end - m_begin >= n) return true;
    // (Not on the first call: memmove of an empty, still unallocated buffer is UB.)
    if (m_end > m_begin) std::memmove(m_buffer.data(), m_buffer.data() + m_begin, m_end - m_begin);
    m_end -= m_begin;
    m_begin = 0;
    if (m_buffer.size() < std::max(n, read_ahead)) m_buffer.resize(std::max(n, read_ahead));
    while (m_end < n) {
      const ssize_t got = ::read(m_fd, m_buffer.data() + m_end, m_buffer.size() - m_end);
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) throw sweep_file_error("cannot read journal '" + m_path + "': " + std::strerror(errno));
      if (got == 0) return false;
      m_end += static_cast<std::size_t>(got);
    }
    return true;
  }
  const char* data() const { return m_buffer.data() + m_begin; }
  void skip(std::size_t n) {
    m_begin += n;
    m_offset += n;
  }
  std::uint64_t offset() const { return m_offset; }  // of data() in the file

 private:
  static constexpr std::size_t read_ahead = 1u << 20;
  int m_fd;
  std::string m_path;
  std::vector<char> m_buffer;
  std::size_t m_begin = 0, m_end = 0;  // the unread bytes in m_buffer
  std::uint64_t m_offset = 0;
};

struct journal_extent {
  journal_header header;
  std::uint64_t valid_bytes = 0;    // length of the intact prefix
  std::uint64_t dropped_bytes = 0;  // torn or corrupt tail
};

// Reads the journal open at `fd` front to back, checking the magic and the header
// record, calls on_header(header) once the header is read and on_row(row, frame_offset,
// payload_length) for every intact row record; a record whose length runs past the end
// or whose CRC fails (a torn write) ends the journal. Memory: one record at a time.
template <class OnHeader, class OnRow>
journal_extent scan_journal(int fd, const std::string& path, OnHeader on_header, OnRow on_row) {
  struct stat status {};
  if (::fstat(fd, &status) != 0) throw sweep_file_error("cannot read journal '" + path + "': " + std::strerror(errno));
  // Records appended while we read are not ours to judge (the kill test polls a live journal).
  const auto file_size = static_cast<std::uint64_t>(status.st_size);
  sequential_reader in(fd, path);
  if (!in.ensure(sizeof journal_magic) || std::memcmp(in.data(), journal_magic, sizeof journal_magic) != 0)
    throw sweep_file_error(path + ": not a roeopt sweep journal");
  in.skip(sizeof journal_magic);
  journal_extent extent;
  bool have_header = false;
  while (in.offset() + 8 <= file_size && in.ensure(8)) {
    std::uint32_t length = 0, crc = 0;
    std::memcpy(&length, in.data(), 4);
    std::memcpy(&crc, in.data() + 4, 4);
    if (length == 0 || length > max_record_bytes || in.offset() + 8 + length > file_size || !in.ensure(8 + length))
      break;
    const char* payload = in.data() + 8;
    if (crc32(payload, length) != crc) break;
    const bool header_record = !have_header;
    point_row row;
    try {
      byte_reader record(payload, length);
      const char type = record.get<char>();
      if (header_record) {
        if (type != record_header) throw sweep_file_error("first record is not a header");
        extent.header.sweep_hash = record.get_string(256);
        extent.header.total_points = record.get<std::int64_t>();
        extent.header.shard_index = record.get<std::int32_t>();
        extent.header.shard_count = record.get<std::int32_t>();
        extent.header.roeopt_version = record.get_string(256);
        // Journals written before the version check end here.
        if (!record.at_end()) extent.header.git_commit = record.get_string(256);
        if (!record.at_end()) throw sweep_file_error("header record longer than its contents");
        const auto& h = extent.header;
        if (h.total_points < 1 || h.total_points > sweep::max_grid_points)
          throw sweep_file_error("header with a grid of " + std::to_string(h.total_points) + " points (1 to " +
                                 std::to_string(sweep::max_grid_points) + ")");
        if (h.shard_count < 1 || h.shard_index < 1 || h.shard_index > h.shard_count || h.shard_count > h.total_points)
          throw sweep_file_error("header with shard " + std::to_string(h.shard_index) + "/" +
                                 std::to_string(h.shard_count));
        on_header(extent.header);
      } else {
        if (type != record_row) throw sweep_file_error("unknown record type");
        row = decode_row(record);
        if (row.point_id < 0 || row.point_id >= extent.header.total_points)
          throw sweep_file_error("row with a point id outside the grid");
      }
    } catch (const sweep_file_error& e) {
      // A record with a valid CRC but bad contents was not written by us.
      throw sweep_file_error(path + ": corrupt journal (" + e.what() + ")");
    }
    if (!header_record) on_row(std::move(row), in.offset(), length);
    have_header = true;
    in.skip(8 + length);
  }
  if (!have_header) throw sweep_file_error(path + ": corrupt journal header");
  extent.valid_bytes = in.offset();
  extent.dropped_bytes = file_size - extent.valid_bytes;
  return extent;
}

// Closes a file descriptor on every path out of a scope.
class fd_closer {
 public:
  explicit fd_closer(int fd) : m_fd(fd) {}
  ~fd_closer() { ::close(m_fd); }
  fd_closer(const fd_closer&) = delete;
  fd_closer& operator=(const fd_closer&) = delete;

 private:
  int m_fd;
};

int open_for_reading(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw sweep_file_error("cannot open journal '" + path + "': " + std::strerror(errno));
  return fd;
}

}  // namespace

journal_contents sweep_journal::read(const std::string& path) {
  const int fd = open_for_reading(path);
  const fd_closer closer(fd);
  journal_contents contents;
  const auto extent = scan_journal(
      fd, path, [](const journal_header&) {},
      [&](point_row&& row, std::uint64_t, std::uint32_t) { contents.rows.push_back(std::move(row)); });
  contents.header = extent.header;
  contents.valid_bytes = extent.valid_bytes;
  contents.dropped_bytes = extent.dropped_bytes;
  return contents;
}

std::unique_ptr<sweep_journal> sweep_journal::reopen(const std::string& path, std::uint64_t valid_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw sweep_file_error("cannot open journal '" + path + "': " + std::strerror(errno));
  // New records must follow the last intact one, not a torn fragment.
  struct stat status {};
  const bool torn_tail = ::fstat(fd, &status) == 0 && static_cast<std::uint64_t>(status.st_size) > valid_bytes;
  if (torn_tail && ::ftruncate(fd, static_cast<off_t>(valid_bytes)) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    throw sweep_file_error("cannot truncate journal '" + path + "': " + reason);
  }
  return std::unique_ptr<sweep_journal>(new sweep_journal(path, fd, valid_bytes));
}

journal_reader::journal_reader(const std::string& path) : m_path(path), m_fd(open_for_reading(path)) {
  try {
    // One entry per record, then only the latest of each id (a retried point's new row
    // replaces the old one). The index is the one thing here that grows with the grid
    // (32 bytes a point), so it is sized once for the shard's points (growing by
    // doubling would hold up to 3x that at a reallocation; only retried rows can
    // outgrow it) and sorted in place: among equal ids the offsets are the journal order,
    // so (id, offset) order is what a stable sort by id would give, without its buffer.
    const auto extent = scan_journal(
        m_fd, path,
        [&](const journal_header& header) {
          // No more than the file can hold, whatever a foreign header claims: a row record
          // takes at least 211 bytes (encode_row). Too small a guess only costs growth.
          struct stat status {};
          if (::fstat(m_fd, &status) != 0) return;
          // The header is checked (scan_journal): a grid of at most max_grid_points, a valid shard.
          std::int64_t rows = static_cast<std::int64_t>(status.st_size) / 211;
          rows = std::min(rows, sweep::shard_range(header.total_points, header.shard_index, header.shard_count).size());
          if (rows > 0) m_latest.reserve(static_cast<std::size_t>(rows));
        },
        [&](point_row&& row, std::uint64_t offset, std::uint32_t length) {
          m_latest.push_back({row.point_id, offset, length, static_cast<std::uint32_t>(row.switch_times_s.size()),
                              row.status});
        });
    m_header = extent.header;
    m_valid_bytes = extent.valid_bytes;
    m_dropped_bytes = extent.dropped_bytes;
    std::sort(m_latest.begin(), m_latest.end(), [](const journal_entry& a, const journal_entry& b) {
      return a.point_id != b.point_id ? a.point_id < b.point_id : a.offset < b.offset;
    });
    std::size_t kept = 0;
    for (const auto& entry : m_latest) {
      if (kept > 0 && m_latest[kept - 1].point_id == entry.point_id)
        m_latest[kept - 1] = entry;
      else
        m_latest[kept++] = entry;
    }
    m_latest.resize(kept);
    m_latest.shrink_to_fit();
  } catch (...) {
    ::close(m_fd);
    throw;
  }
}

journal_reader::~journal_reader() { ::close(m_fd); }

point_row journal_reader::read_row(const journal_entry& entry) const {
  const std::string where = m_path + ": journal record at byte " + std::to_string(entry.offset);
  std::string frame(8 + std::size_t{entry.length}, '\0');
  std::size_t done = 0;
  while (done < frame.size()) {
    const ssize_t n = ::pread(m_fd, frame.data() + done, frame.size() - done, static_cast<off_t>(entry.offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw sweep_file_error("cannot read " + where + ": " + std::strerror(errno));
    if (n == 0) throw sweep_file_error(where + " is cut short (was the journal changed while in use?)");
    done += static_cast<std::size_t>(n);
  }
  std::uint32_t length = 0, crc = 0;
  std::memcpy(&length, frame.data(), 4);
  std::memcpy(&crc, frame.data() + 4, 4);
  const char* payload = frame.data() + 8;
  if (length != entry.length || crc32(payload, length) != crc)
    throw sweep_file_error(where + " changed since it was read (was the journal changed while in use?)");
  try {
    byte_reader record(payload, length);
    if (record.get<char>() != record_row) throw sweep_file_error("not a row record");
    return decode_row(record);
  } catch (const sweep_file_error& e) {
    throw sweep_file_error(where + ": " + e.what());
  }
}

void sweep_journal::fail(const std::string& what) {
  // A write that failed part-way (a full disk) leaves a torn record; cut it off where the
  // file system lets us (readers would drop it anyway), and write nothing more: after a
  // failed write or fsync the state of the file's tail is unknown, and a record appended
  // behind a torn one would be silently lost to every reader.
  m_failed = true;
  [[maybe_unused]] const int ignored = ::ftruncate(m_fd, static_cast<off_t>(m_size));
  throw sweep_file_error(sweep_error_kind::io, what + "; nothing more is written to it, and the rows it holds stay "
                                                      "resumable");
}

void sweep_journal::append(const point_row& row) {
  if (m_failed)
    throw sweep_file_error(sweep_error_kind::io, "journal '" + m_path + "' is closed after a failed write");
  const std::string record = encode_row(row);
  try {
    write_all(m_fd, record, m_path);
  } catch (const sweep_file_error& e) {
    fail(e.what());
  }
  m_size += record.size();
  ++m_unsynced;
  const double now = monotonic_s();
  if (m_unsynced >= 256 || now - m_last_sync_s >= 2.0) sync();
}

void sweep_journal::sync() {
  if (m_failed)
    throw sweep_file_error(sweep_error_kind::io, "journal '" + m_path + "' is closed after a failed write");
  if (m_unsynced == 0) return;
  if (::fsync(m_fd) != 0) fail("cannot sync journal '" + m_path + "': " + std::strerror(errno));
  m_unsynced = 0;
  m_last_sync_s = monotonic_s();
}

}  // namespace roeopt
