// hdf5_writer (io/hdf5_file.hpp): the atomic, durable writer.
#include "io/hdf5_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>

#include "io/hdf5_handle.hpp"

namespace roeopt {

using namespace hdf5_detail;

namespace {

// fsync(2) of a file or directory by path; false with errno set on failure.
bool sync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return false;
  const bool synced = ::fsync(fd) == 0;
  const int error = errno;
  ::close(fd);
  errno = error;
  return synced;
}

using element_type = hdf5_writer::element_type;

// The type of the stored elements: little-endian, fixed size, whatever the host.
handle file_type_of(element_type type, const std::string& file) {
  switch (type) {
    case element_type::float64: return checked(H5Tcopy(H5T_IEEE_F64LE), H5Tclose, file, "cannot create a type");
    case element_type::int8: return checked(H5Tcopy(H5T_STD_I8LE), H5Tclose, file, "cannot create a type");
    case element_type::int32: return checked(H5Tcopy(H5T_STD_I32LE), H5Tclose, file, "cannot create a type");
    case element_type::int64: return checked(H5Tcopy(H5T_STD_I64LE), H5Tclose, file, "cannot create a type");
    case element_type::utf8_string: return vlen_string_type(file);
  }
  fail(file, "unknown element type");
}

// The type of the elements in memory (strings: an array of const char*).
handle memory_type_of(element_type type, const std::string& file) {
  switch (type) {
    case element_type::float64: return checked(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose, file, "cannot create a type");
    case element_type::int8: return checked(H5Tcopy(H5T_NATIVE_INT8), H5Tclose, file, "cannot create a type");
    case element_type::int32: return checked(H5Tcopy(H5T_NATIVE_INT32), H5Tclose, file, "cannot create a type");
    case element_type::int64: return checked(H5Tcopy(H5T_NATIVE_INT64), H5Tclose, file, "cannot create a type");
    case element_type::utf8_string: return vlen_string_type(file);
  }
  fail(file, "unknown element type");
}

hsize_t element_total(const std::vector<hsize_t>& dims) {
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  return total;
}

}  // namespace

struct hdf5_writer::impl {
  // A dataset between create_rows() and commit(): kept open for its chunk cache.
  struct rows_dataset {
    handle dataset;
    element_type type;
    std::vector<hsize_t> dims;
  };

  std::string final_path, temp_path;
  handle file;
  std::map<std::string, rows_dataset> rows_datasets;
  bool committed = false;

  // Creates a dataset at `path` (parents created) with the given type and shape and its
  // "units" attribute, chunked and deflated when larger than ~256 elements (small ones
  // stay contiguous: chunk overhead would dominate).
  handle create_dataset(const std::string& path, element_type type, const std::vector<hsize_t>& dims,
                        const std::string& units, hid_t access = H5P_DEFAULT) {
    if (path_exists(file.get(), path)) fail(temp_path, "dataset '" + path + "' already exists");
    handle space = checked(
        dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
        H5Sclose, temp_path, "cannot create the dataspace of '" + path + "'");
    const handle lcpl = parents_created();
    handle dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, temp_path, "cannot create a property list");
    if (!dims.empty() && element_total(dims) > 256) {
      std::vector<hsize_t> chunk = dims;
      // Chunks of ~4096 elements along the first axis, whole rows.
      const hsize_t row = dims.size() > 1 ? std::max<hsize_t>(dims[1], 1) : 1;
      chunk[0] = std::clamp<hsize_t>(4096 / row, 1, dims[0]);
      check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), temp_path,
            "cannot set chunking for '" + path + "'");
      check(H5Pset_deflate(dcpl.get(), 4), temp_path, "cannot set compression for '" + path + "'");
    }
    handle stored = file_type_of(type, temp_path);
    handle dataset =
        checked(H5Dcreate2(file.get(), path.c_str(), stored.get(), space.get(), lcpl.get(), dcpl.get(), access),
                H5Dclose, temp_path, "cannot create dataset '" + path + "'");
    write_string_attribute(dataset.get(), "units", units.empty() ? "1" : units, path);
    return dataset;
  }

  // Writes rows [first_row, first_row + rows) of a dataset of shape `dims` (a scalar:
  // the value) from `data`, laid out row-major.
  void write_block(hid_t dataset, const std::string& path, element_type type, const std::vector<hsize_t>& dims,
                   hsize_t first_row, hsize_t rows, const void* data) {
    handle memory = memory_type_of(type, temp_path);
    const std::string what = "cannot write dataset '" + path + "'";
    if (dims.empty()) {
      check(H5Dwrite(dataset, memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), temp_path, what);
      return;
    }
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = first_row;
    count[0] = rows;
    if (element_total(count) == 0) return;
    handle file_space = checked(H5Dget_space(dataset), H5Sclose, temp_path, what);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
          temp_path, what + " (bad row selection)");
    handle memory_space =
        checked(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose, temp_path, what);
    check(H5Dwrite(dataset, memory.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, data), temp_path, what);
  }

  void write_whole(const std::string& path, element_type type, const std::vector<hsize_t>& dims, const void* data,
                   const std::string& units) {
    handle dataset = create_dataset(path, type, dims, units);
    write_block(dataset.get(), path, type, dims, 0, dims.empty() ? 1 : dims[0], data);
  }

  // `count` elements for rows of the dataset created by create_rows() at `path`.
  void write_rows(const std::string& path, element_type type, std::size_t first_row, std::size_t count,
                  const void* data) {
    require_open("write_rows");
    const auto found = rows_datasets.find(path);
    if (found == rows_datasets.end()) fail(final_path, "write_rows: no dataset '" + path + "' from create_rows()");
    const rows_dataset& target = found->second;
    if (target.type != type) fail(final_path, "write_rows: dataset '" + path + "' holds another element type");
    const hsize_t width = target.dims.size() > 1 ? target.dims[1] : 1;  // elements per row
    const hsize_t rows = width > 0 ? count / width : 0;
    if (rows * width != count || first_row + rows > target.dims[0])
      fail(final_path, "dataset '" + path + "': " + std::to_string(count) + " values from row " +
                           std::to_string(first_row) + " do not fit its " + std::to_string(target.dims[0]) +
                           " rows of " + std::to_string(width));
    write_block(target.dataset.get(), path, type, target.dims, first_row, rows, data);
  }

  void write_string_attribute(hid_t object, const std::string& name, const std::string& value,
                              const std::string& object_path) {
    const std::string what = "attribute '" + name + "' of '" + object_path + "'";
    remove_attribute(object, name, what);
    handle type = vlen_string_type(temp_path);
    handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, temp_path, "cannot create a dataspace");
    handle attr = checked(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                          temp_path, "cannot create " + what);
    const char* text = value.c_str();
    check(H5Awrite(attr.get(), type.get(), &text), temp_path, "cannot write " + what);
  }

  void write_number_attribute(hid_t object, const std::string& name, hid_t type, const void* value,
                              const std::string& object_path) {
    const std::string what = "attribute '" + name + "' of '" + object_path + "'";
    remove_attribute(object, name, what);
    handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, temp_path, "cannot create a dataspace");
    handle attr = checked(H5Acreate2(object, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                          temp_path, "cannot create " + what);
    check(H5Awrite(attr.get(), type, value), temp_path, "cannot write " + what);
  }

  // Setting an attribute twice overwrites it.
  void remove_attribute(hid_t object, const std::string& name, const std::string& what) {
    const htri_t exists = H5Aexists(object, name.c_str());
    if (exists < 0) fail(temp_path, "cannot inspect " + what);
    if (exists > 0) check(H5Adelete(object, name.c_str()), temp_path, "cannot replace " + what);
  }

  // A link-creation property list that creates missing parent groups.
  handle parents_created() const {
    handle lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, temp_path, "cannot create a property list");
    check(H5Pset_create_intermediate_group(lcpl.get(), 1), temp_path, "cannot create a property list");
    return lcpl;
  }

  // Opens the object at `path`, creating it as a group (with parents) if it is absent.
  handle open_or_create(const std::string& path) {
    if (!path_exists(file.get(), path)) {
      const handle lcpl = parents_created();
      handle group = checked(H5Gcreate2(file.get(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                             temp_path, "cannot create group '" + path + "'");
    }
    return open_object(file.get(), path, temp_path);
  }

  void require_open(const char* operation) const {
    if (committed || !file.valid()) fail(final_path, std::string(operation) + " after commit()");
  }
};

hdf5_writer::hdf5_writer(const std::string& final_path) : m_impl(std::make_unique<impl>()) {
  prepare_hdf5();
  m_impl->final_path = final_path;
  m_impl->temp_path = final_path + ".tmp-" + std::to_string(static_cast<long long>(getpid()));
  m_impl->file = checked(H5Fcreate(m_impl->temp_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                         final_path, "cannot create (is the directory writable?)");
}

hdf5_writer::~hdf5_writer() {
  if (!m_impl || m_impl->committed) return;
  m_impl->rows_datasets.clear();  // before the file, or closing the file leaves it open for them
  m_impl->file.reset();
  std::error_code ignored;
  std::filesystem::remove(m_impl->temp_path, ignored);
}

void hdf5_writer::write_doubles(const std::string& path, const std::vector<double>& values, const std::string& units) {
  m_impl->require_open("write_doubles");
  m_impl->write_whole(path, element_type::float64, {values.size()}, values.data(), units);
}

void hdf5_writer::write_doubles_2d(const std::string& path, const std::vector<double>& values, std::size_t rows,
                                   std::size_t cols, const std::string& units) {
  m_impl->require_open("write_doubles_2d");
  if (values.size() != rows * cols)
    fail(m_impl->final_path, "dataset '" + path + "': " + std::to_string(values.size()) + " values for a " +
                                 std::to_string(rows) + " x " + std::to_string(cols) + " array");
  m_impl->write_whole(path, element_type::float64, {rows, cols}, values.data(), units);
}

void hdf5_writer::write_int8(const std::string& path, const std::vector<std::int8_t>& values,
                             const std::string& units) {
  m_impl->require_open("write_int8");
  m_impl->write_whole(path, element_type::int8, {values.size()}, values.data(), units);
}

void hdf5_writer::write_int32(const std::string& path, const std::vector<std::int32_t>& values,
                              const std::string& units) {
  m_impl->require_open("write_int32");
  m_impl->write_whole(path, element_type::int32, {values.size()}, values.data(), units);
}

void hdf5_writer::write_int64(const std::string& path, const std::vector<std::int64_t>& values,
                              const std::string& units) {
  m_impl->require_open("write_int64");
  m_impl->write_whole(path, element_type::int64, {values.size()}, values.data(), units);
}

namespace {

std::vector<const char*> c_strings(const std::vector<std::string>& values) {
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const auto& value : values) pointers.push_back(value.c_str());
  return pointers;
}

}  // namespace

void hdf5_writer::write_strings(const std::string& path, const std::vector<std::string>& values) {
  m_impl->require_open("write_strings");
  m_impl->write_whole(path, element_type::utf8_string, {values.size()}, c_strings(values).data(), "1");
}

void hdf5_writer::write_string(const std::string& path, const std::string& value) {
  m_impl->require_open("write_string");
  const char* text = value.c_str();
  m_impl->write_whole(path, element_type::utf8_string, {}, &text, "1");
}

void hdf5_writer::create_rows(const std::string& path, element_type type, const std::vector<std::size_t>& shape,
                              const std::string& units) {
  m_impl->require_open("create_rows");
  if (shape.empty() || shape.size() > 2)
    fail(m_impl->final_path, "dataset '" + path + "': create_rows needs a shape of 1 or 2 dimensions");
  const std::vector<hsize_t> dims(shape.begin(), shape.end());
  // A chunk cache of a few chunks (a chunk holds ~4096 elements: 32 KB of doubles, 64 KB
  // of string references) that evicts wholly written chunks first (w0 = 1): enough to
  // join a chunk split between two blocks, where the default (1 MB for each open
  // dataset) would keep whole columns of a large table in memory until commit(). It
  // changes nothing in the file.
  handle access = checked(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose, m_impl->temp_path, "cannot create a property list");
  check(H5Pset_chunk_cache(access.get(), 521, std::size_t{128} * 1024, 1.0), m_impl->temp_path,
        "cannot set the chunk cache of '" + path + "'");
  handle dataset = m_impl->create_dataset(path, type, dims, units, access.get());
  m_impl->rows_datasets[path] = {std::move(dataset), type, dims};
}

void hdf5_writer::write_rows(const std::string& path, std::size_t first_row, const std::vector<double>& values) {
  m_impl->write_rows(path, element_type::float64, first_row, values.size(), values.data());
}

void hdf5_writer::write_rows(const std::string& path, std::size_t first_row, const std::vector<std::int8_t>& values) {
  m_impl->write_rows(path, element_type::int8, first_row, values.size(), values.data());
}

void hdf5_writer::write_rows(const std::string& path, std::size_t first_row, const std::vector<std::int32_t>& values) {
  m_impl->write_rows(path, element_type::int32, first_row, values.size(), values.data());
}

void hdf5_writer::write_rows(const std::string& path, std::size_t first_row, const std::vector<std::int64_t>& values) {
  m_impl->write_rows(path, element_type::int64, first_row, values.size(), values.data());
}

void hdf5_writer::write_rows(const std::string& path, std::size_t first_row, const std::vector<std::string>& values) {
  m_impl->write_rows(path, element_type::utf8_string, first_row, values.size(), c_strings(values).data());
}

void hdf5_writer::set_attribute(const std::string& object_path, const std::string& name, const std::string& value) {
  m_impl->require_open("set_attribute");
  handle object = m_impl->open_or_create(object_path);
  m_impl->write_string_attribute(object.get(), name, value, object_path);
}

void hdf5_writer::set_attribute(const std::string& object_path, const std::string& name, double value) {
  m_impl->require_open("set_attribute");
  handle object = m_impl->open_or_create(object_path);
  m_impl->write_number_attribute(object.get(), name, H5T_NATIVE_DOUBLE, &value, object_path);
}

void hdf5_writer::set_attribute(const std::string& object_path, const std::string& name, std::int64_t value) {
  m_impl->require_open("set_attribute");
  handle object = m_impl->open_or_create(object_path);
  m_impl->write_number_attribute(object.get(), name, H5T_NATIVE_INT64, &value, object_path);
}

std::int64_t hdf5_writer::native_file() const {
  m_impl->require_open("native_file");
  return m_impl->file.get();
}

void hdf5_writer::commit() {
  m_impl->require_open("commit");
  // Closing a row-block dataset writes the chunks still in its cache: it can fail on a full disk.
  for (auto& [path, open] : m_impl->rows_datasets)
    if (!open.dataset.close_checked()) fail(m_impl->final_path, "cannot write dataset '" + path + "' (disk full?)");
  m_impl->rows_datasets.clear();
  check(H5Fflush(m_impl->file.get(), H5F_SCOPE_GLOBAL), m_impl->final_path, "cannot flush (disk full?)");
  if (!m_impl->file.close_checked()) {
    std::error_code ignored;
    std::filesystem::remove(m_impl->temp_path, ignored);
    m_impl->committed = true;  // nothing left to clean up
    fail(m_impl->final_path, "cannot close (disk full?)");
  }
  // Durable before it is visible: the data on disk, then the rename, then the directory
  // entry on disk. Only then may a caller delete what the file replaces (a sweep's
  // journal): a power cut at any point leaves the old state or the new, never an empty
  // or missing table with its journal gone.
  m_impl->committed = true;  // from here on, failures clean up themselves
  const auto remove_temp = [&] {
    std::error_code ignored;
    std::filesystem::remove(m_impl->temp_path, ignored);
  };
  if (!sync_path(m_impl->temp_path, false)) {
    const std::string reason = std::strerror(errno);
    remove_temp();
    fail(m_impl->final_path, "cannot sync the written file to disk: " + reason);
  }
  std::error_code error;
  std::filesystem::rename(m_impl->temp_path, m_impl->final_path, error);
  if (error) {
    remove_temp();
    fail(m_impl->final_path, "cannot rename the temporary file onto it: " + error.message());
  }
  auto directory = std::filesystem::path(m_impl->final_path).parent_path();
  if (directory.empty()) directory = ".";
  if (!sync_path(directory.string(), true))
    fail(m_impl->final_path, "cannot sync its directory to disk: " + std::string(std::strerror(errno)));
}

}  // namespace roeopt
