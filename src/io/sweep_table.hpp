#pragma once
// The sweep's result table in HDF5 (src/io/sweep_table.cpp) and the merge of shards
// (src/io/sweep_merge.cpp). The journal it is streamed from is io/sweep_journal.hpp.
//
// HDF5 layout (schema_version 4; schema 3 tables, without the power and passive-safety
// columns, are read with those fields missing):
//   /points/<column>     aligned 1-D datasets, one row per point, sorted by point_id;
//                        a "units" attribute on each ("1" = dimensionless); after the
//                        axes, one column per row field of io/row_fields.hpp
//     point_id           int64, the point's id in the grid (row-major, last axis fastest)
//     <axis name>        float64, one per axis parameter (zip members included)
//     status             int8; attribute "codes" = "0=converged,1=infeasible,2=failed"
//     delta_v_mps propellant_kg final_mass_kg burn_time_s thrust_N isp_s payload_kg terminal_error_m min_thrust_N
//     optimality_gap lambda_m0   float64, NaN where the status has no value
//     solve_time_s       float64, the point's wall time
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
//                        its answers; truth_refine_iterations int32, -1 then
//     min_rn_distance_m ei_angle_deg path_min_rn_distance_m  float64, passive safety
//                        (solve/passive_safety.hpp); passively_safe int8, -1 without a
//                        safety.min_rn_distance_m requirement
//   /axes/<name>         the axis values; attributes "dimension" (which grid dimension)
//                        and "position" (order in the sweep file); /axes has "shape"
//                        ("5x49"): points/<col>.reshape(shape) gives the N-D grid
//                        (a complete, unsharded table only)
//   /config/sweep_yaml   the resolved sweep (string);  /config/base_yaml  the base text
//   root attributes: schema_version, roeopt_version, git_commit, created_utc, threads,
//                    sweep_hash, total_points, grid_shape, shard ("K/N"), rows
//
#include <cstdint>
#include <string>
#include <vector>

#include "io/sweep_file_error.hpp"
#include "sweep/point_row.hpp"

namespace roeopt {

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
  int schema_version = 0;                  // of a table read in process (3 to 5); written tables are this roeopt's
  std::string created_utc;                 // filled by write_table when empty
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
// a separate process (src/io/table_reader_process.cpp), started by posix_spawn (never a
// fork of a possibly threaded host): HDF5 1.10 crashes or hangs on some corrupt files
// inside the library, and then the reader dies, not this process; a reader killed by a
// signal, or still reading after table_read_time_limit_s, is kind corrupt.
sweep_table read_table(const std::string& path);
// The reader: every program that calls read_table starts its main() with
//   if (const int code = run_table_reader_if_asked(argc, argv); code >= 0) return code;
// (-1 unless its arguments are the reader's hidden ones), and read_table runs
// table_reader_executable() with those arguments: "/proc/self/exe", this program,
// unless set_table_reader_executable names another (the Python module: the roeopt
// executable, since its host is the Python interpreter).
int run_table_reader_if_asked(int argc, char** argv);
void set_table_reader_executable(const std::string& path);
std::string table_reader_executable();
// The same read in this process: for the child above, and for the fuzzer (which is
// meant to find what the reader does with hostile files).
sweep_table read_table_in_process(const std::string& path);
// 60 s plus 1 s per 4 MB of file; the environment variable ROEOPT_TABLE_READ_LIMIT_S
// overrides it (a test hook: the hang of tests/fuzz/hdf5-bugs in a second).
double table_read_time_limit_s(std::uintmax_t file_bytes);

// Joins shard tables of one sweep. Throws sweep_file_error unless they are of the same
// sweep (hash and grid) and every point appears exactly once.
sweep_table merge_tables(const std::vector<std::string>& paths);

}  // namespace roeopt
