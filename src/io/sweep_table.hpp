#pragma once
// The sweep's result table in HDF5, its crash-safe journal, and the merge of shards.
//
// HDF5 layout (schema_version 3):
//   /points/<column>     aligned 1-D datasets, one row per point, sorted by point_id;
//                        a "units" attribute on each ("1" = dimensionless)
//     point_id           int64, the point's id in the grid (row-major, last axis fastest)
//     <axis name>        float64, one per axis parameter (zip members included)
//     status             int8; attribute "codes" = "0=converged,1=infeasible,2=failed"
//     delta_v_mps propellant_kg final_mass_kg burn_time_s terminal_error_m min_thrust_N
//     optimality_gap lambda_m0 solve_time_s   float64, NaN where the status has no value
//     lambda0            float64 N x 6 (model.md sec. 4 normalisation)
//     reach_direction    float64 N x 6, the minimiser behind min_thrust_N (warm-start data)
//     switch_times_s     float64 N x K, padded with NaN; switch_count int32 gives the count
//     burn_arcs          int32, -1 where missing;  thrust_on_at_start int8, -1 where missing
//     iterations         int32;  warm_start_from int64 (-1 = cold start)
//     warm_start_kind    int8 (0 cold, 1 the extrapolation through the parent's line,
//                        2 the parent's own solution, 3 the parent's burn structure by
//                        the multiple-arc Newton; for converged points)
//     solve_path         int8 (solve_result::path; codes in the `codes` attribute)
//     message            variable-length strings
//     truth_terminal_error_m truth_delta_v_change_mps  float64, NaN unless the sweep flies
//                        its answers (issue 9); truth_refine_iterations int32, -1 then
//   /axes/<name>         the axis values; attributes "dimension" (which grid dimension)
//                        and "position" (order in the sweep file); /axes has "shape"
//                        ("5x49"): points/<col>.reshape(shape) gives the N-D grid
//                        (a complete, unsharded table only)
//   /config/sweep_yaml   the resolved sweep (string);  /config/base_yaml  the base text
//   root attributes: schema_version, roeopt_version, git_commit, created_utc, threads,
//                    sweep_hash, total_points, grid_shape, shard ("K/N"), rows
//
// Journal ("<output>.journal"): "RSJRNL03", then records [u32 length][u32 CRC-32]
// [payload], host byte order. The first record is the header (sweep hash, grid size,
// shard, roeopt version and git commit), the others one row each. Every record is written with one write() (kill -9
// loses nothing written), fsync'ed in batches; on reading, a record whose length runs
// past the end or whose CRC fails (a torn write) ends the journal and is dropped.
// A sweep keeps its rows only there: the finished table is streamed from it
// (journal_reader, write_table), so memory does not grow with the grid.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sweep/point_row.hpp"

namespace roeopt {

// What went wrong with a result file, journal or lock: the app maps it to an exit code
// (src/app/commands.hpp), so it is data, never read back from the message.
enum class sweep_error_kind {
  io,              // cannot be opened, read, written or synced (a full disk included): exit 74
  corrupt,         // not a roeopt file, damaged, or hostile (a length beyond the file): exit 74
  mismatch,        // of another sweep or shard, or a set of shards that does not tile the grid: exit 65
  version_changed, // a journal or table written by another roeopt version or commit: exit 65
  locked,          // another process holds the output's lock: exit 75
  needs_resume,    // an interrupted run's journal is there and --resume was not given: exit 2
};
const char* to_string(sweep_error_kind kind);
sweep_error_kind to_sweep_error_kind(const std::string& text);  // throws std::invalid_argument

// A result file or journal that cannot be read, is corrupt, foreign, or inconsistent.
class sweep_file_error : public std::runtime_error {
 public:
  explicit sweep_file_error(const std::string& what, sweep_error_kind kind = sweep_error_kind::io)
      : std::runtime_error(what), m_kind(kind) {}
  sweep_file_error(sweep_error_kind kind, const std::string& what) : sweep_file_error(what, kind) {}
  sweep_error_kind kind() const { return m_kind; }

 private:
  sweep_error_kind m_kind;
};

// Upper bounds on what a journal or table may hold, checked on reading before anything
// is allocated (a hostile file states any length it likes).
inline constexpr std::size_t max_switches_per_row = 4096;      // the solver stops at tens
inline constexpr std::size_t max_message_bytes = 1u << 16;     // a row's message

// An exclusive lock on an output file: flock(2) on "<output>.lock", which records the
// holder's PID. Every writer of an output (sweep, sweep --resume, merge) takes it before
// touching the output or its journal, so two runs never interleave their rows. Released
// (and the lock file removed) by the destructor; after kill -9 the kernel releases it and
// the stale file is simply locked again.
class output_lock {
 public:
  // Throws sweep_file_error: kind locked (naming the lock file and the PID holding it) if
  // another process holds it, kind io if it cannot be created.
  explicit output_lock(const std::string& output_path);
  ~output_lock();
  output_lock(const output_lock&) = delete;
  output_lock& operator=(const output_lock&) = delete;
  const std::string& path() const { return m_path; }

 private:
  std::string m_path;
  int m_fd = -1;
};
std::string lock_path_for(const std::string& output_path);

struct table_axis {
  std::string name;
  std::size_t dimension = 0;  // grid dimension it belongs to
  std::vector<double> values;
  std::string units;
};

struct table_header {
  std::string sweep_hash;
  std::int64_t total_points = 0;         // of the whole grid
  std::vector<std::size_t> shape;        // grid shape
  std::vector<table_axis> axes;          // in sweep-file order
  int shard_index = 1, shard_count = 1;  // 1/1: the whole grid
  std::string sweep_yaml, base_yaml;
  int threads = 0;
  std::string created_utc;               // filled by write_table when empty
  std::string roeopt_version, git_commit;  // filled by write_table when empty
};

struct sweep_table {
  table_header header;
  std::vector<sweep::point_row> rows;  // sorted by point_id
};

class journal_reader;

// Writes atomically (temp file, then rename): `path` is either the old file or the
// complete new one. Rows must be sorted by id and unique.
void write_table(const std::string& path, const sweep_table& table);
// The same file from the latest row of each point in `journal`, streamed in blocks of
// rows read back from the journal: memory does not grow with the table.
void write_table(const std::string& path, const table_header& header, const journal_reader& journal);
// Throws sweep_file_error for a missing, truncated, non-HDF5 or foreign file. Reads in
// a child process (src/io/table_reader_process.cpp): HDF5 1.10 crashes or hangs on some
// corrupt files inside the library, and then the child dies, not this process; a child
// killed by a signal, or still reading after table_read_time_limit_s, is kind corrupt.
sweep_table read_table(const std::string& path);
// The same read in this process: for the child above, and for the fuzzer (which is
// meant to find what the reader does with hostile files).
sweep_table read_table_in_process(const std::string& path);
// 60 s plus 1 s per 4 MB of file; the environment variable ROEOPT_TABLE_READ_LIMIT_S
// overrides it (a test hook: the hang of tests/fuzz/hdf5-bugs in a second).
double table_read_time_limit_s(std::uintmax_t file_bytes);

// Joins shard tables of one sweep. Throws sweep_file_error unless they are of the same
// sweep (hash and grid) and every point appears exactly once.
sweep_table merge_tables(const std::vector<std::string>& paths);

std::string journal_path_for(const std::string& output_path);

struct journal_header {
  std::string sweep_hash;
  std::int64_t total_points = 0;
  int shard_index = 1, shard_count = 1;
  std::string roeopt_version;
  std::string git_commit;  // empty in journals of roeopt before the version check
};

struct journal_contents {
  journal_header header;
  std::vector<sweep::point_row> rows;  // in journal order; a later row of an id replaces earlier ones
  std::uint64_t valid_bytes = 0;       // length of the intact prefix
  std::uint64_t dropped_bytes = 0;     // torn or corrupt tail
};

class sweep_journal {
 public:
  // A new journal holding only the header, created atomically (temp + rename);
  // replaces any file at `path`.
  static std::unique_ptr<sweep_journal> create(const std::string& path, const journal_header& header);
  // Every row in memory (journal_reader keeps only an index). Throws sweep_file_error
  // if `path` is not a journal or its header is corrupt.
  static journal_contents read(const std::string& path);
  // Reopens for appending after a read, cutting the file to its intact prefix (the
  // reader's valid_bytes) first.
  static std::unique_ptr<sweep_journal> reopen(const std::string& path, std::uint64_t valid_bytes);

  ~sweep_journal();
  sweep_journal(const sweep_journal&) = delete;
  sweep_journal& operator=(const sweep_journal&) = delete;

  // One write() per row; fsync once a batch (256 rows or 2 s) has accumulated. A failed
  // write or fsync throws sweep_file_error (kind io) and closes the journal for good:
  // the torn record is cut off where the file system lets us, every later append or sync
  // throws without writing, and what the file holds stays a resumable journal.
  void append(const sweep::point_row& row);
  void sync();
  bool failed() const { return m_failed; }

 private:
  sweep_journal(std::string path, int fd, std::uint64_t size);
  [[noreturn]] void fail(const std::string& what);
  std::string m_path;
  int m_fd = -1;
  int m_unsynced = 0;
  double m_last_sync_s = 0;
  std::uint64_t m_size = 0;  // bytes of intact records (the file's length while all is well)
  bool m_failed = false;
};

// Where a point's latest row sits in a journal, and what the sweep needs to know of it
// without reading it back (32 bytes a point).
struct journal_entry {
  std::int64_t point_id = -1;
  std::uint64_t offset = 0;        // of the record's [length][CRC] frame in the file
  std::uint32_t length = 0;        // of its payload [bytes]
  std::uint32_t switch_count = 0;  // entries of the row's switch_times_s
  sweep::point_status status = sweep::point_status::failed;
};

// A journal opened for reading without holding its rows: the constructor scans it once,
// one record at a time, into an index of each point's latest row (a later row of an id
// replaces earlier ones, as in a resumed run); read_row() reads one back (pread).
// The journal may be appended to meanwhile; rows written after the scan are not indexed.
class journal_reader {
 public:
  // Throws sweep_file_error if `path` is not a journal, its header is corrupt or a
  // record with a valid CRC has bad contents. A torn tail ends the journal.
  explicit journal_reader(const std::string& path);
  ~journal_reader();
  journal_reader(const journal_reader&) = delete;
  journal_reader& operator=(const journal_reader&) = delete;

  const journal_header& header() const { return m_header; }
  const std::vector<journal_entry>& latest() const { return m_latest; }  // sorted by point id
  std::uint64_t valid_bytes() const { return m_valid_bytes; }      // length of the intact prefix
  std::uint64_t dropped_bytes() const { return m_dropped_bytes; }  // torn or corrupt tail
  // Throws sweep_file_error naming the journal and the record if it is no longer intact.
  sweep::point_row read_row(const journal_entry& entry) const;

 private:
  std::string m_path;
  int m_fd = -1;
  journal_header m_header;
  std::vector<journal_entry> m_latest;
  std::uint64_t m_valid_bytes = 0, m_dropped_bytes = 0;
};

}  // namespace roeopt
