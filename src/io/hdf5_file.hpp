#pragma once
// A small RAII layer over the HDF5 C API: outside src/io nothing names HDF5 concepts,
// and this header includes no HDF5 header itself (io/hdf5_handle.hpp does, for src/io).
//
// Writing is atomic and durable: hdf5_writer creates "<path>.tmp-<pid>", and commit()
// closes it, fsyncs it, renames it onto <path> and fsyncs the directory. A writer destroyed without commit() removes its temp file, so
// a crash, an exception or a full disk never leaves a half-written result under <path>.
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace roeopt {

class hdf5_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class hdf5_writer {
 public:
  explicit hdf5_writer(const std::string& final_path);
  ~hdf5_writer();
  hdf5_writer(const hdf5_writer&) = delete;
  hdf5_writer& operator=(const hdf5_writer&) = delete;

  // Datasets; `path` like "/points/delta_v_mps" (groups are created as needed).
  // rows x cols row-major for the 2-D variants. Chunked and deflate-compressed when
  // larger than a few hundred elements. `units` becomes the "units" attribute ("" = "1").
  void write_doubles(const std::string& path, const std::vector<double>& values, const std::string& units);
  void write_doubles_2d(const std::string& path, const std::vector<double>& values, std::size_t rows, std::size_t cols,
                        const std::string& units);
  void write_int8(const std::string& path, const std::vector<std::int8_t>& values, const std::string& units);
  void write_int32(const std::string& path, const std::vector<std::int32_t>& values, const std::string& units);
  void write_int64(const std::string& path, const std::vector<std::int64_t>& values, const std::string& units);
  void write_strings(const std::string& path, const std::vector<std::string>& values);  // variable-length UTF-8
  void write_string(const std::string& path, const std::string& value);                 // scalar string dataset

  // Datasets too large to build in memory, filled in blocks of rows. create_rows makes a
  // dataset of shape {rows} or {rows, cols}, chunked and compressed exactly as the
  // writers above would store the same shape; write_rows then fills rows
  // [first_row, first_row + values.size() / cols), every row once, in any order. The
  // dataset stays open until commit(), so that its chunk cache joins the parts of a
  // chunk split between two blocks before the chunk is compressed and written.
  enum class element_type { float64, int8, int32, int64, utf8_string };
  void create_rows(const std::string& path, element_type type, const std::vector<std::size_t>& shape,
                   const std::string& units);
  void write_rows(const std::string& path, std::size_t first_row, const std::vector<double>& values);
  void write_rows(const std::string& path, std::size_t first_row, const std::vector<std::int8_t>& values);
  void write_rows(const std::string& path, std::size_t first_row, const std::vector<std::int32_t>& values);
  void write_rows(const std::string& path, std::size_t first_row, const std::vector<std::int64_t>& values);
  void write_rows(const std::string& path, std::size_t first_row, const std::vector<std::string>& values);

  // Attributes on a group or dataset (object created first).
  void set_attribute(const std::string& object_path, const std::string& name, const std::string& value);
  void set_attribute(const std::string& object_path, const std::string& name, double value);
  void set_attribute(const std::string& object_path, const std::string& name, std::int64_t value);

  // The open file's HDF5 identifier (an hid_t), for writers of other layouts into the
  // same atomic file (io/grid_view); valid until commit().
  std::int64_t native_file() const;

  // Close the row-block datasets, flush, close and rename onto the final path. Throws
  // hdf5_error on failure.
  void commit();

 private:
  struct impl;
  std::unique_ptr<impl> m_impl;
};

class hdf5_reader {
 public:
  // Throws hdf5_error with a clear message for a missing, truncated or non-HDF5 file.
  explicit hdf5_reader(const std::string& path);
  ~hdf5_reader();
  hdf5_reader(const hdf5_reader&) = delete;
  hdf5_reader& operator=(const hdf5_reader&) = delete;

  bool exists(const std::string& path) const;
  std::vector<std::string> list(const std::string& group_path) const;  // member names
  // Shape of a dataset (1 or 2 entries).
  std::vector<std::size_t> shape(const std::string& path) const;
  std::vector<double> read_doubles(const std::string& path) const;  // any numeric type, flattened row-major
  std::vector<std::int64_t> read_integers(const std::string& path) const;
  std::vector<std::string> read_strings(const std::string& path) const;
  std::string read_string(const std::string& path) const;
  std::optional<std::string> string_attribute(const std::string& object_path, const std::string& name) const;
  std::optional<double> number_attribute(const std::string& object_path, const std::string& name) const;

 private:
  struct impl;
  std::unique_ptr<impl> m_impl;
};

}  // namespace roeopt
