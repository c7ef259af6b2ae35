#include "io/sweep_journal.hpp"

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
#include <filesystem>

#include "io/crc32.hpp"
#include "io/row_fields.hpp"
#include "io/text_util.hpp"
#include "sweep/sweep_grid.hpp"

namespace roeopt {

using sweep::point_row;

namespace {

// 02: rows carry the truth columns; a 01 journal is refused as foreign.
constexpr char journal_magic[8] = {'R', 'S', 'J', 'R', 'N', 'L', '0', '3'};  // 03: warm_start_kind
constexpr std::uint32_t max_record_bytes = 64u << 20;  // a sanity bound: a torn length field reads as garbage
constexpr char record_header = 'H';
constexpr char record_row = 'R';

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
    if (n > max_bytes)
      throw sweep_file_error("journal string of " + std::to_string(n) + " bytes (at most " + std::to_string(max_bytes) +
                             ")");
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

// A row record: the point id, then every field of io/row_fields.hpp in its order and
// stored form (the list as a u32 count and its values, the text as a u32 length and its
// bytes).
std::string encode_row(const point_row& row) {
  byte_writer out;
  out.put(record_row);
  out.put(row.point_id);
  stored_value value;
  for (const auto& field : row_fields()) {
    field.store(row, value);
    switch (field.kind) {
      case stored_kind::int8: out.put(static_cast<std::int8_t>(value.integer)); break;
      case stored_kind::int32: out.put(static_cast<std::int32_t>(value.integer)); break;
      case stored_kind::int64: out.put(value.integer); break;
      case stored_kind::float64: out.put(value.number); break;
      case stored_kind::float64x6:
        for (double v : value.six) out.put(v);
        break;
      case stored_kind::float64_list:
        out.put(static_cast<std::uint32_t>(value.list.size()));
        for (double v : value.list) out.put(v);
        break;
      case stored_kind::text: out.put_string(value.text); break;
    }
  }
  return out.framed();
}

// The journal's CRC guards against torn and flipped records, not against a foreign
// writer: every code, count and length is still checked.
point_row decode_row(byte_reader& in) {
  point_row row;
  row.point_id = in.get<std::int64_t>();
  stored_value value;
  for (const auto& field : row_fields()) {
    switch (field.kind) {
      case stored_kind::int8: {
        const std::int8_t code = in.get<std::int8_t>();
        value.integer = code;
        break;
      }
      case stored_kind::int32: value.integer = in.get<std::int32_t>(); break;
      case stored_kind::int64: value.integer = in.get<std::int64_t>(); break;
      case stored_kind::float64: value.number = in.get<double>(); break;
      case stored_kind::float64x6:
        for (double& v : value.six) v = in.get<double>();
        break;
      case stored_kind::float64_list: {
        const auto count = in.get<std::uint32_t>();
        // Checked before anything is reserved: a count the record cannot hold is not ours.
        if (count > max_switches_per_row || count > in.remaining() / sizeof(double))
          throw sweep_file_error("journal row with " + std::to_string(count) + " " + field.name + " (at most " +
                                 std::to_string(max_switches_per_row) + ", and what the record holds)");
        value.list.resize(count);
        for (double& v : value.list) v = in.get<double>();
        break;
      }
      case stored_kind::text: value.text = in.get_string(max_message_bytes); break;
    }
    try {
      field.load(row, value);
    } catch (const stored_value_error& e) {
      throw sweep_file_error(std::string("journal row: ") + e.what());
    }
  }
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

}  // namespace

std::string journal_path_for(const std::string& output_path) { return output_path + ".journal"; }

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
        if (!sweep::is_valid_shard(h.total_points, h.shard_index, h.shard_count))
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
          m_latest.push_back(
              {row.point_id, offset, length, static_cast<std::uint32_t>(row.switch_times_s.size()), row.status});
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
  throw sweep_file_error(sweep_error_kind::io, what +
                                                   "; nothing more is written to it, and the rows it holds stay "
                                                   "resumable");
}

void sweep_journal::append(const point_row& row) {
  if (m_failed) throw sweep_file_error(sweep_error_kind::io, "journal '" + m_path + "' is closed after a failed write");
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
  if (m_failed) throw sweep_file_error(sweep_error_kind::io, "journal '" + m_path + "' is closed after a failed write");
  if (m_unsynced == 0) return;
  if (::fsync(m_fd) != 0) fail("cannot sync journal '" + m_path + "': " + std::strerror(errno));
  m_unsynced = 0;
  m_last_sync_s = monotonic_s();
}

}  // namespace roeopt
