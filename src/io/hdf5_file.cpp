#include "io/hdf5_file.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace roeopt {

namespace {

// HDF5 prints its error stack to stderr by default; we report through hdf5_error
// instead, so the stack is silenced once, before the first call that could fail.
void silence_hdf5_errors() {
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

// Owns one HDF5 identifier and closes it with the matching H5?close.
class handle {
 public:
  using closer = herr_t (*)(hid_t);
  handle() = default;
  handle(hid_t id, closer close) : m_id(id), m_close(close) {}
  ~handle() { reset(); }
  handle(const handle&) = delete;
  handle& operator=(const handle&) = delete;
  handle(handle&& other) noexcept : m_id(other.m_id), m_close(other.m_close) { other.m_id = H5I_INVALID_HID; }
  handle& operator=(handle&& other) noexcept {
    if (this != &other) {
      reset();
      m_id = other.m_id;
      m_close = other.m_close;
      other.m_id = H5I_INVALID_HID;
    }
    return *this;
  }
  hid_t get() const { return m_id; }
  bool valid() const { return m_id >= 0; }
  void reset() {
    if (m_id >= 0 && m_close) m_close(m_id);
    m_id = H5I_INVALID_HID;
  }
  // Close now and report whether closing succeeded (a file close can fail on a full disk).
  bool close_checked() {
    if (m_id < 0) return true;
    const herr_t status = m_close ? m_close(m_id) : 0;
    m_id = H5I_INVALID_HID;
    return status >= 0;
  }

 private:
  hid_t m_id = H5I_INVALID_HID;
  closer m_close = nullptr;
};

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw hdf5_error("HDF5 file '" + file + "': " + what);
}

handle checked(hid_t id, handle::closer close, const std::string& file, const std::string& what) {
  if (id < 0) fail(file, what);
  return handle(id, close);
}

void check(herr_t status, const std::string& file, const std::string& what) {
  if (status < 0) fail(file, what);
}

// A variable-length UTF-8 string type (issue 2: strings readable by h5py as str).
handle vlen_string_type(const std::string& file) {
  handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, file, "cannot create a string type");
  check(H5Tset_size(type.get(), H5T_VARIABLE), file, "cannot create a string type");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), file, "cannot create a string type");
  return type;
}

// "/a/b/c" -> {"a", "b", "c"}
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string current;
  for (char ch : path) {
    if (ch == '/') {
      if (!current.empty()) parts.push_back(current);
      current.clear();
    } else {
      current += ch;
    }
  }
  if (!current.empty()) parts.push_back(current);
  return parts;
}

// Whether every link along `path` exists (H5Lexists fails on a missing intermediate group).
bool path_exists(hid_t file, const std::string& path) {
  std::string prefix;
  for (const auto& part : split_path(path)) {
    prefix += "/" + part;
    const htri_t found = H5Lexists(file, prefix.c_str(), H5P_DEFAULT);
    if (found <= 0) return false;
    const htri_t object = H5Oexists_by_name(file, prefix.c_str(), H5P_DEFAULT);
    if (object <= 0) return false;
  }
  return true;
}

// Opens a group or dataset; the caller has checked that it exists.
handle open_object(hid_t file, const std::string& path, const std::string& file_name) {
  return checked(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose, file_name, "cannot open object '" + path + "'");
}

bool is_numeric_class(H5T_class_t type_class) { return type_class == H5T_INTEGER || type_class == H5T_FLOAT; }

// Reads the strings of a dataset or attribute whose type is `file_type` and whose
// dataspace has `count` elements. `read` performs H5Dread / H5Aread into a buffer.
template <class Read>
std::vector<std::string> read_string_elements(hid_t file_type, hid_t space, std::size_t count, const Read& read,
                                              const std::string& file_name, const std::string& what) {
  if (H5Tget_class(file_type) != H5T_STRING) fail(file_name, what + " is not a string");
  std::vector<std::string> out;
  out.reserve(count);
  const htri_t variable = H5Tis_variable_str(file_type);
  if (variable < 0) fail(file_name, "cannot inspect the type of " + what);
  if (variable > 0) {
    handle mem = vlen_string_type(file_name);
    std::vector<char*> buffer(std::max<std::size_t>(count, 1), nullptr);
    if (count > 0) check(read(mem.get(), buffer.data()), file_name, "cannot read " + what);
    for (std::size_t i = 0; i < count; ++i) out.emplace_back(buffer[i] ? buffer[i] : "");
    if (count > 0) H5Dvlen_reclaim(mem.get(), space, H5P_DEFAULT, buffer.data());
  } else {
    const std::size_t size = H5Tget_size(file_type);
    if (size == 0) fail(file_name, "cannot inspect the type of " + what);
    handle mem = checked(H5Tcopy(H5T_C_S1), H5Tclose, file_name, "cannot create a string type");
    check(H5Tset_size(mem.get(), size), file_name, "cannot create a string type");
    std::vector<char> buffer(std::max<std::size_t>(count * size, 1), '\0');
    if (count > 0) check(read(mem.get(), buffer.data()), file_name, "cannot read " + what);
    for (std::size_t i = 0; i < count; ++i) {
      const char* start = buffer.data() + i * size;
      out.emplace_back(start, strnlen(start, size));
    }
  }
  return out;
}

std::size_t element_count(hid_t space, const std::string& file_name, const std::string& what) {
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) fail(file_name, "cannot read the shape of " + what);
  return static_cast<std::size_t>(n);
}

}  // namespace

// ---------------------------------------------------------------- writer

struct hdf5_writer::impl {
  std::string final_path, temp_path;
  handle file;
  bool committed = false;

  // Creates a dataset at `path` (parents created) with the given type and shape,
  // chunked and deflated when larger than ~256 elements (small ones stay contiguous:
  // chunk overhead would dominate).
  handle create_dataset(const std::string& path, hid_t type, const std::vector<hsize_t>& dims) {
    if (path_exists(file.get(), path)) fail(temp_path, "dataset '" + path + "' already exists");
    handle space = checked(dims.empty() ? H5Screate(H5S_SCALAR)
                                        : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                           H5Sclose, temp_path, "cannot create the dataspace of '" + path + "'");
    handle lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, temp_path, "cannot create a property list");
    check(H5Pset_create_intermediate_group(lcpl.get(), 1), temp_path, "cannot create a property list");
    handle dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, temp_path, "cannot create a property list");
    hsize_t total = 1;
    for (hsize_t d : dims) total *= d;
    if (!dims.empty() && total > 256) {
      std::vector<hsize_t> chunk = dims;
      // Chunks of ~4096 elements along the first axis, whole rows.
      const hsize_t row = dims.size() > 1 ? std::max<hsize_t>(dims[1], 1) : 1;
      chunk[0] = std::clamp<hsize_t>(4096 / row, 1, dims[0]);
      check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), temp_path,
            "cannot set chunking for '" + path + "'");
      check(H5Pset_deflate(dcpl.get(), 4), temp_path, "cannot set compression for '" + path + "'");
    }
    return checked(H5Dcreate2(file.get(), path.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
                   H5Dclose, temp_path, "cannot create dataset '" + path + "'");
  }

  void write_numeric(const std::string& path, hid_t file_type, hid_t mem_type, const void* data,
                     const std::vector<hsize_t>& dims, const std::string& units) {
    handle dataset = create_dataset(path, file_type, dims);
    hsize_t total = 1;
    for (hsize_t d : dims) total *= d;
    if (total > 0)
      check(H5Dwrite(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), temp_path,
            "cannot write dataset '" + path + "'");
    write_string_attribute(dataset.get(), "units", units.empty() ? "1" : units, path);
  }

  void write_string_attribute(hid_t object, const std::string& name, const std::string& value,
                              const std::string& object_path) {
    const std::string what = "attribute '" + name + "' of '" + object_path + "'";
    remove_attribute(object, name, what);
    handle type = vlen_string_type(temp_path);
    handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, temp_path, "cannot create a dataspace");
    handle attr = checked(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                          H5Aclose, temp_path, "cannot create " + what);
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

  // Opens the object at `path`, creating it as a group (with parents) if it is absent.
  handle open_or_create(const std::string& path) {
    if (!path_exists(file.get(), path)) {
      handle lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, temp_path, "cannot create a property list");
      check(H5Pset_create_intermediate_group(lcpl.get(), 1), temp_path, "cannot create a property list");
      handle group = checked(H5Gcreate2(file.get(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                             temp_path, "cannot create group '" + path + "'");
    }
    return open_object(file.get(), path, temp_path);
  }

  void require_open(const char* operation) const {
    if (committed || !file.valid())
      throw hdf5_error("HDF5 file '" + final_path + "': " + operation + " after commit()");
  }
};

hdf5_writer::hdf5_writer(const std::string& final_path) : m_impl(std::make_unique<impl>()) {
  silence_hdf5_errors();
  m_impl->final_path = final_path;
  m_impl->temp_path = final_path + ".tmp-" + std::to_string(static_cast<long long>(getpid()));
  m_impl->file = checked(H5Fcreate(m_impl->temp_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                         final_path, "cannot create (is the directory writable?)");
}

hdf5_writer::~hdf5_writer() {
  if (!m_impl || m_impl->committed) return;
  m_impl->file.reset();
  std::error_code ignored;
  std::filesystem::remove(m_impl->temp_path, ignored);
}

void hdf5_writer::write_doubles(const std::string& path, const std::vector<double>& values,
                                const std::string& units) {
  m_impl->require_open("write_doubles");
  m_impl->write_numeric(path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), {values.size()}, units);
}

void hdf5_writer::write_doubles_2d(const std::string& path, const std::vector<double>& values, std::size_t rows,
                                   std::size_t cols, const std::string& units) {
  m_impl->require_open("write_doubles_2d");
  if (values.size() != rows * cols)
    fail(m_impl->final_path, "dataset '" + path + "': " + std::to_string(values.size()) + " values for a " +
                                 std::to_string(rows) + " x " + std::to_string(cols) + " array");
  m_impl->write_numeric(path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), {rows, cols}, units);
}

void hdf5_writer::write_int8(const std::string& path, const std::vector<std::int8_t>& values,
                             const std::string& units) {
  m_impl->require_open("write_int8");
  m_impl->write_numeric(path, H5T_STD_I8LE, H5T_NATIVE_INT8, values.data(), {values.size()}, units);
}

void hdf5_writer::write_int32(const std::string& path, const std::vector<std::int32_t>& values,
                              const std::string& units) {
  m_impl->require_open("write_int32");
  m_impl->write_numeric(path, H5T_STD_I32LE, H5T_NATIVE_INT32, values.data(), {values.size()}, units);
}

void hdf5_writer::write_int64(const std::string& path, const std::vector<std::int64_t>& values,
                              const std::string& units) {
  m_impl->require_open("write_int64");
  m_impl->write_numeric(path, H5T_STD_I64LE, H5T_NATIVE_INT64, values.data(), {values.size()}, units);
}

void hdf5_writer::write_strings(const std::string& path, const std::vector<std::string>& values) {
  m_impl->require_open("write_strings");
  handle type = vlen_string_type(m_impl->temp_path);
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const auto& value : values) pointers.push_back(value.c_str());
  m_impl->write_numeric(path, type.get(), type.get(), pointers.data(), {values.size()}, "1");
}

void hdf5_writer::write_string(const std::string& path, const std::string& value) {
  m_impl->require_open("write_string");
  handle type = vlen_string_type(m_impl->temp_path);
  const char* text = value.c_str();
  m_impl->write_numeric(path, type.get(), type.get(), &text, {}, "1");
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

void hdf5_writer::commit() {
  m_impl->require_open("commit");
  check(H5Fflush(m_impl->file.get(), H5F_SCOPE_GLOBAL), m_impl->final_path, "cannot flush (disk full?)");
  if (!m_impl->file.close_checked()) {
    std::error_code ignored;
    std::filesystem::remove(m_impl->temp_path, ignored);
    m_impl->committed = true;  // nothing left to clean up
    fail(m_impl->final_path, "cannot close (disk full?)");
  }
  std::error_code error;
  std::filesystem::rename(m_impl->temp_path, m_impl->final_path, error);
  m_impl->committed = true;
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(m_impl->temp_path, ignored);
    fail(m_impl->final_path, "cannot rename the temporary file onto it: " + error.message());
  }
}

// ---------------------------------------------------------------- reader

struct hdf5_reader::impl {
  std::string path;
  handle file;

  handle open_dataset(const std::string& name) const {
    if (!path_exists(file.get(), name)) fail(path, "no dataset '" + name + "'");
    handle dataset = checked(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), H5Dclose, path,
                             "'" + name + "' is not a dataset");
    return dataset;
  }

  template <class T>
  std::vector<T> read_numeric(const std::string& name, hid_t mem_type, bool integers_only) const {
    handle dataset = open_dataset(name);
    handle type = checked(H5Dget_type(dataset.get()), H5Tclose, path, "cannot read the type of '" + name + "'");
    const H5T_class_t type_class = H5Tget_class(type.get());
    if (!is_numeric_class(type_class) || (integers_only && type_class != H5T_INTEGER))
      fail(path, "dataset '" + name + "' is not " + (integers_only ? "an integer" : "a numeric") + " dataset");
    handle space = checked(H5Dget_space(dataset.get()), H5Sclose, path, "cannot read the shape of '" + name + "'");
    const std::size_t count = element_count(space.get(), path, "'" + name + "'");
    std::vector<T> values(count);
    if (count > 0)
      check(H5Dread(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), path,
            "cannot read dataset '" + name + "' (truncated file?)");
    return values;
  }

  // Opens attribute `name` of `object_path`, or returns an invalid handle if absent.
  handle open_attribute(const std::string& object_path, const std::string& name) const {
    if (!path_exists(file.get(), object_path)) return {};
    const htri_t exists = H5Aexists_by_name(file.get(), object_path.c_str(), name.c_str(), H5P_DEFAULT);
    if (exists < 0) fail(path, "cannot inspect attributes of '" + object_path + "'");
    if (exists == 0) return {};
    return checked(H5Aopen_by_name(file.get(), object_path.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                   path, "cannot open attribute '" + name + "' of '" + object_path + "'");
  }
};

hdf5_reader::hdf5_reader(const std::string& path) : m_impl(std::make_unique<impl>()) {
  silence_hdf5_errors();
  m_impl->path = path;
  std::error_code error;
  if (!std::filesystem::exists(path, error)) fail(path, "no such file");
  if (!std::filesystem::is_regular_file(path, error)) fail(path, "not a regular file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 < 0) fail(path, "cannot be read");
  if (is_hdf5 == 0) fail(path, "not an HDF5 file");
  m_impl->file = checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, path,
                         "cannot open (truncated or corrupt file?)");
}

hdf5_reader::~hdf5_reader() = default;

bool hdf5_reader::exists(const std::string& path) const { return path_exists(m_impl->file.get(), path); }

std::vector<std::string> hdf5_reader::list(const std::string& group_path) const {
  const std::string& file_name = m_impl->path;
  if (!path_exists(m_impl->file.get(), group_path)) fail(file_name, "no group '" + group_path + "'");
  handle group = checked(H5Gopen2(m_impl->file.get(), group_path.c_str(), H5P_DEFAULT), H5Gclose, file_name,
                         "'" + group_path + "' is not a group");
  H5G_info_t info;
  check(H5Gget_info(group.get(), &info), file_name, "cannot list group '" + group_path + "'");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t length = H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (length < 0) fail(file_name, "cannot list group '" + group_path + "'");
    std::string name(static_cast<std::size_t>(length) + 1, '\0');
    if (H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT) < 0)
      fail(file_name, "cannot list group '" + group_path + "'");
    name.resize(static_cast<std::size_t>(length));
    names.push_back(name);
  }
  return names;
}

std::vector<std::size_t> hdf5_reader::shape(const std::string& path) const {
  handle dataset = m_impl->open_dataset(path);
  handle space = checked(H5Dget_space(dataset.get()), H5Sclose, m_impl->path, "cannot read the shape of '" + path + "'");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(m_impl->path, "cannot read the shape of '" + path + "'");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
    fail(m_impl->path, "cannot read the shape of '" + path + "'");
  return {dims.begin(), dims.end()};  // empty for a scalar dataset
}

std::vector<double> hdf5_reader::read_doubles(const std::string& path) const {
  return m_impl->read_numeric<double>(path, H5T_NATIVE_DOUBLE, false);
}

std::vector<std::int64_t> hdf5_reader::read_integers(const std::string& path) const {
  return m_impl->read_numeric<std::int64_t>(path, H5T_NATIVE_INT64, true);
}

std::vector<std::string> hdf5_reader::read_strings(const std::string& path) const {
  handle dataset = m_impl->open_dataset(path);
  const std::string& file_name = m_impl->path;
  handle type = checked(H5Dget_type(dataset.get()), H5Tclose, file_name, "cannot read the type of '" + path + "'");
  handle space = checked(H5Dget_space(dataset.get()), H5Sclose, file_name, "cannot read the shape of '" + path + "'");
  const std::size_t count = element_count(space.get(), file_name, "'" + path + "'");
  return read_string_elements(
      type.get(), space.get(), count,
      [&](hid_t mem, void* buffer) { return H5Dread(dataset.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer); },
      file_name, "dataset '" + path + "'");
}

std::string hdf5_reader::read_string(const std::string& path) const {
  auto values = read_strings(path);
  if (values.size() != 1) fail(m_impl->path, "dataset '" + path + "' does not hold a single string");
  return values.front();
}

std::optional<std::string> hdf5_reader::string_attribute(const std::string& object_path,
                                                         const std::string& name) const {
  handle attr = m_impl->open_attribute(object_path, name);
  if (!attr.valid()) return std::nullopt;
  const std::string& file_name = m_impl->path;
  const std::string what = "attribute '" + name + "' of '" + object_path + "'";
  handle type = checked(H5Aget_type(attr.get()), H5Tclose, file_name, "cannot read the type of " + what);
  handle space = checked(H5Aget_space(attr.get()), H5Sclose, file_name, "cannot read the shape of " + what);
  const std::size_t count = element_count(space.get(), file_name, what);
  auto values = read_string_elements(
      type.get(), space.get(), count, [&](hid_t mem, void* buffer) { return H5Aread(attr.get(), mem, buffer); },
      file_name, what);
  if (values.size() != 1) fail(file_name, what + " does not hold a single string");
  return values.front();
}

std::optional<double> hdf5_reader::number_attribute(const std::string& object_path, const std::string& name) const {
  handle attr = m_impl->open_attribute(object_path, name);
  if (!attr.valid()) return std::nullopt;
  const std::string& file_name = m_impl->path;
  const std::string what = "attribute '" + name + "' of '" + object_path + "'";
  handle type = checked(H5Aget_type(attr.get()), H5Tclose, file_name, "cannot read the type of " + what);
  if (!is_numeric_class(H5Tget_class(type.get()))) fail(file_name, what + " is not a number");
  handle space = checked(H5Aget_space(attr.get()), H5Sclose, file_name, "cannot read the shape of " + what);
  if (element_count(space.get(), file_name, what) != 1) fail(file_name, what + " does not hold a single number");
  double value = 0;
  check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value), file_name, "cannot read " + what);
  return value;
}

}  // namespace roeopt
