#include "io/sweep_table.hpp"
#include "io/text_util.hpp"

#include <fcntl.h>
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
#include <map>
#include <sstream>

#include "io/hdf5_file.hpp"
#include "roeopt_version.hpp"
#include "sweep/sweep_grid.hpp"

namespace roeopt {

using sweep::point_row;
using sweep::point_status;

namespace {

constexpr std::int64_t schema_version = 1;
constexpr char journal_magic[8] = {'R', 'S', 'J', 'R', 'N', 'L', '0', '1'};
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
    try {
      shape.push_back(static_cast<std::size_t>(std::stoull(part)));
    } catch (const std::exception&) {
      throw sweep_file_error(path + ": bad grid_shape attribute '" + text + "'");
    }
  }
  if (shape.empty()) throw sweep_file_error(path + ": empty grid_shape attribute");
  return shape;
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
  std::string get_string() {
    const auto n = get<std::uint32_t>();
    need(n);
    std::string s(m_data + m_at, n);
    m_at += n;
    return s;
  }
  bool at_end() const { return m_at == m_size; }

 private:
  void need(std::size_t n) const {
    if (m_at + n > m_size) throw sweep_file_error("journal record shorter than its contents");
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
  out.put(row.solve_time_s);
  for (double v : row.lambda0) out.put(v);
  out.put(row.lambda_m0);
  for (double v : row.reach_direction) out.put(v);
  out.put(static_cast<std::uint32_t>(row.switch_times_s.size()));
  for (double v : row.switch_times_s) out.put(v);
  return out.framed();
}

point_row decode_row(byte_reader& in) {
  point_row row;
  row.point_id = in.get<std::int64_t>();
  const auto status = in.get<std::int8_t>();
  if (status < 0 || status > 2) throw sweep_file_error("journal row with an unknown status code");
  row.status = static_cast<point_status>(status);
  row.message = in.get_string();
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
  row.solve_time_s = in.get<double>();
  for (double& v : row.lambda0) v = in.get<double>();
  row.lambda_m0 = in.get<double>();
  for (double& v : row.reach_direction) v = in.get<double>();
  const auto switches = in.get<std::uint32_t>();
  for (std::uint32_t k = 0; k < switches; ++k) row.switch_times_s.push_back(in.get<double>());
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

template <class T>
std::vector<T> pick(const std::vector<point_row>& rows, T point_row::*field) {
  std::vector<T> out;
  out.reserve(rows.size());
  for (const auto& row : rows) out.push_back(row.*field);
  return out;
}

}  // namespace

void write_table(const std::string& path, const sweep_table& table) {
  const auto& header = table.header;
  const auto& rows = table.rows;
  if (rows.empty()) throw sweep_file_error("refusing to write an empty sweep table to '" + path + "'");
  for (std::size_t r = 1; r < rows.size(); ++r)
    if (rows[r].point_id <= rows[r - 1].point_id)
      throw sweep_file_error("sweep table rows are not sorted and unique (point " +
                             std::to_string(rows[r].point_id) + ")");
  const sweep::sweep_grid grid(header.shape);
  try {
    hdf5_writer out(path);
    const std::size_t n = rows.size();
    out.write_int64("/points/point_id", pick(rows, &point_row::point_id), "1");
    for (const auto& axis : header.axes) {
      std::vector<double> column(n);
      for (std::size_t r = 0; r < n; ++r) column[r] = axis.values.at(grid.index_of(rows[r].point_id, axis.dimension));
      out.write_doubles("/points/" + axis.name, column, axis.units);
    }
    std::vector<std::int8_t> status(n);
    for (std::size_t r = 0; r < n; ++r) status[r] = static_cast<std::int8_t>(rows[r].status);
    out.write_int8("/points/status", status, "1");
    out.set_attribute("/points/status", "codes", std::string("0=converged,1=infeasible,2=failed"));
    out.write_doubles("/points/delta_v_mps", pick(rows, &point_row::delta_v_mps), "m/s");
    out.write_doubles("/points/propellant_kg", pick(rows, &point_row::propellant_kg), "kg");
    out.write_doubles("/points/final_mass_kg", pick(rows, &point_row::final_mass_kg), "kg");
    out.write_doubles("/points/burn_time_s", pick(rows, &point_row::burn_time_s), "s");
    out.write_int32("/points/burn_arcs", pick(rows, &point_row::burn_arcs), "1");
    out.set_attribute("/points/burn_arcs", "missing_value", std::int64_t{-1});
    out.write_int8("/points/thrust_on_at_start", pick(rows, &point_row::thrust_on_at_start), "1");
    out.set_attribute("/points/thrust_on_at_start", "missing_value", std::int64_t{-1});
    out.write_doubles("/points/terminal_error_m", pick(rows, &point_row::terminal_error_m), "m");
    out.write_doubles("/points/min_thrust_N", pick(rows, &point_row::min_thrust_N), "N");
    out.write_doubles("/points/optimality_gap", pick(rows, &point_row::optimality_gap), "1");
    out.write_int32("/points/iterations", pick(rows, &point_row::iterations), "1");
    out.write_int64("/points/warm_start_from", pick(rows, &point_row::warm_start_from), "1");
    out.set_attribute("/points/warm_start_from", "cold_start", std::int64_t{-1});
    out.write_doubles("/points/solve_time_s", pick(rows, &point_row::solve_time_s), "s");
    std::vector<double> lambda(n * 6);
    for (std::size_t r = 0; r < n; ++r)
      std::copy(rows[r].lambda0.begin(), rows[r].lambda0.end(), lambda.begin() + static_cast<std::ptrdiff_t>(6 * r));
    out.write_doubles_2d("/points/lambda0", lambda, n, 6, "kg/m");
    out.write_doubles("/points/lambda_m0", pick(rows, &point_row::lambda_m0), "1");
    std::vector<double> reach(n * 6);
    for (std::size_t r = 0; r < n; ++r)
      std::copy(rows[r].reach_direction.begin(), rows[r].reach_direction.end(),
                reach.begin() + static_cast<std::ptrdiff_t>(6 * r));
    out.write_doubles_2d("/points/reach_direction", reach, n, 6, "1");
    std::size_t width = 1;  // at least one column: HDF5 tools dislike zero-width datasets
    for (const auto& row : rows) width = std::max(width, row.switch_times_s.size());
    std::vector<double> switches(n * width, NAN);
    std::vector<std::int32_t> switch_count(n);
    for (std::size_t r = 0; r < n; ++r) {
      std::copy(rows[r].switch_times_s.begin(), rows[r].switch_times_s.end(),
                switches.begin() + static_cast<std::ptrdiff_t>(width * r));
      switch_count[r] = static_cast<std::int32_t>(rows[r].switch_times_s.size());
    }
    out.write_doubles_2d("/points/switch_times_s", switches, n, width, "s");
    out.write_int32("/points/switch_count", switch_count, "1");
    std::vector<std::string> messages;
    messages.reserve(n);
    for (const auto& row : rows) messages.push_back(row.message);
    out.write_strings("/points/message", messages);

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
    out.set_attribute("/", "rows", static_cast<std::int64_t>(n));
    out.commit();
  } catch (const hdf5_error& e) {
    throw sweep_file_error(e.what());
  }
}

sweep_table read_table(const std::string& path) {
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
    header.total_points = static_cast<std::int64_t>(number_attribute("total_points"));
    header.threads = static_cast<int>(number_attribute("threads"));
    header.shape = parse_shape(string_attribute("grid_shape"), path);
    header.created_utc = string_attribute("created_utc");
    header.roeopt_version = string_attribute("roeopt_version");
    header.git_commit = string_attribute("git_commit");
    const auto shard = string_attribute("shard");
    if (std::sscanf(shard.c_str(), "%d/%d", &header.shard_index, &header.shard_count) != 2)
      throw sweep_file_error(path + ": bad shard attribute '" + shard + "'");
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
      if (!dimension || !position || *dimension < 0 || *dimension >= static_cast<double>(header.shape.size()))
        throw sweep_file_error(path + ": /axes/" + name + " lacks a valid dimension or position attribute");
      axis.dimension = static_cast<std::size_t>(*dimension);
      if (axis.values.size() != header.shape[axis.dimension])
        throw sweep_file_error(path + ": /axes/" + name + " has the wrong length for grid_shape");
      axis.units = in.string_attribute("/axes/" + name, "units").value_or("1");
      axes.emplace_back(static_cast<std::int64_t>(*position), std::move(axis));
    }
    std::sort(axes.begin(), axes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& [position, axis] : axes) header.axes.push_back(std::move(axis));

    const auto ids = in.read_integers("/points/point_id");
    const std::size_t n = ids.size();
    const auto column = [&](const std::string& name) {
      const auto values = in.read_doubles("/points/" + name);
      if (values.size() != n) throw sweep_file_error(path + ": /points/" + name + " is not aligned with point_id");
      return values;
    };
    const auto integers = [&](const std::string& name) {
      const auto values = in.read_integers("/points/" + name);
      if (values.size() != n) throw sweep_file_error(path + ": /points/" + name + " is not aligned with point_id");
      return values;
    };
    const auto status = integers("status");
    const auto dv = column("delta_v_mps"), propellant = column("propellant_kg"), final_mass = column("final_mass_kg"),
               burn_time = column("burn_time_s"), terminal = column("terminal_error_m"),
               min_thrust = column("min_thrust_N"), gap = column("optimality_gap"), time = column("solve_time_s"),
               lambda_m = column("lambda_m0");
    const auto arcs = integers("burn_arcs"), on_at_start = integers("thrust_on_at_start"),
               iterations = integers("iterations"), warm = integers("warm_start_from"),
               switch_count = integers("switch_count");
    const auto lambda = in.read_doubles("/points/lambda0");
    if (lambda.size() != 6 * n) throw sweep_file_error(path + ": /points/lambda0 is not N x 6");
    const auto reach = in.read_doubles("/points/reach_direction");
    if (reach.size() != 6 * n) throw sweep_file_error(path + ": /points/reach_direction is not N x 6");
    const auto switch_shape = in.shape("/points/switch_times_s");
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
      row.solve_time_s = time[r];
      for (std::size_t i = 0; i < 6; ++i) row.lambda0[i] = lambda[6 * r + i];
      row.lambda_m0 = lambda_m[r];
      for (std::size_t i = 0; i < 6; ++i) row.reach_direction[i] = reach[6 * r + i];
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
        throw sweep_file_error("refusing to merge: " + path + " is from a different sweep than " + paths.front() +
                               " (sweep_hash " + shard.header.sweep_hash + " vs " + first.sweep_hash + ")");
      merged.header.threads = std::max(merged.header.threads, shard.header.threads);
    }
    for (auto& row : shard.rows) {
      const auto [it, fresh] = owner.emplace(row.point_id, path);
      if (!fresh)
        throw sweep_file_error("refusing to merge: point " + std::to_string(row.point_id) + " appears in both " +
                               it->second + " and " + path);
      merged.rows.push_back(std::move(row));
    }
  }
  const std::int64_t total = merged.header.total_points;
  if (static_cast<std::int64_t>(merged.rows.size()) != total) {
    std::string first_missing;
    int listed = 0;
    for (std::int64_t id = 0; id < total && listed < 5; ++id)
      if (!owner.count(id)) first_missing += (listed++ ? ", " : "") + std::to_string(id);
    throw sweep_file_error("refusing to merge: " + std::to_string(total - static_cast<std::int64_t>(merged.rows.size())) +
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

sweep_journal::sweep_journal(std::string path, int fd) : m_path(std::move(path)), m_fd(fd), m_last_sync_s(monotonic_s()) {}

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
  try {
    write_all(fd, std::string(journal_magic, sizeof journal_magic) + encode_header(header), temp);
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
  return std::unique_ptr<sweep_journal>(new sweep_journal(path, append_fd));
}

journal_contents sweep_journal::read(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw sweep_file_error("cannot open journal '" + path + "': " + std::strerror(errno));
  std::string bytes;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string reason = std::strerror(errno);
      ::close(fd);
      throw sweep_file_error("cannot read journal '" + path + "': " + reason);
    }
    if (n == 0) break;
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);

  if (bytes.size() < sizeof journal_magic || std::memcmp(bytes.data(), journal_magic, sizeof journal_magic) != 0)
    throw sweep_file_error(path + ": not a roeopt sweep journal");
  journal_contents contents;
  std::size_t at = sizeof journal_magic;
  bool have_header = false;
  while (at + 8 <= bytes.size()) {
    std::uint32_t length = 0, crc = 0;
    std::memcpy(&length, bytes.data() + at, 4);
    std::memcpy(&crc, bytes.data() + at + 4, 4);
    if (length == 0 || length > max_record_bytes || at + 8 + length > bytes.size()) break;
    const char* payload = bytes.data() + at + 8;
    if (crc32(payload, length) != crc) break;
    try {
      byte_reader in(payload, length);
      const char type = in.get<char>();
      if (!have_header) {
        if (type != record_header) throw sweep_file_error("first record is not a header");
        contents.header.sweep_hash = in.get_string();
        contents.header.total_points = in.get<std::int64_t>();
        contents.header.shard_index = in.get<std::int32_t>();
        contents.header.shard_count = in.get<std::int32_t>();
        contents.header.roeopt_version = in.get_string();
        have_header = true;
      } else {
        if (type != record_row) throw sweep_file_error("unknown record type");
        contents.rows.push_back(decode_row(in));
        if (contents.rows.back().point_id < 0 || contents.rows.back().point_id >= contents.header.total_points)
          throw sweep_file_error("row with a point id outside the grid");
      }
    } catch (const sweep_file_error& e) {
      // A record with a valid CRC but bad contents was not written by us.
      throw sweep_file_error(path + ": corrupt journal (" + e.what() + ")");
    }
    at += 8 + length;
  }
  if (!have_header) throw sweep_file_error(path + ": corrupt journal header");
  contents.valid_bytes = at;
  contents.dropped_bytes = bytes.size() - at;
  return contents;
}

std::unique_ptr<sweep_journal> sweep_journal::reopen(const std::string& path, const journal_contents& contents) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw sweep_file_error("cannot open journal '" + path + "': " + std::strerror(errno));
  // New records must follow the last intact one, not a torn fragment.
  if (contents.dropped_bytes > 0 && ::ftruncate(fd, static_cast<off_t>(contents.valid_bytes)) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    throw sweep_file_error("cannot truncate journal '" + path + "': " + reason);
  }
  return std::unique_ptr<sweep_journal>(new sweep_journal(path, fd));
}

void sweep_journal::append(const point_row& row) {
  write_all(m_fd, encode_row(row), m_path);
  ++m_unsynced;
  const double now = monotonic_s();
  if (m_unsynced >= 256 || now - m_last_sync_s >= 2.0) sync();
}

void sweep_journal::sync() {
  if (m_unsynced == 0) return;
  if (::fsync(m_fd) != 0) throw sweep_file_error("cannot sync journal '" + m_path + "': " + std::strerror(errno));
  m_unsynced = 0;
  m_last_sync_s = monotonic_s();
}

}  // namespace roeopt
