// hdf5_reader (io/hdf5_file.hpp): a reader that refuses corrupt files with an hdf5_error.
#include "io/hdf5_file.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "io/hdf5_handle.hpp"

namespace roeopt {

using namespace hdf5_detail;

namespace {

// A number as roeopt writes one: an integer or a float of at most 8 bytes. A corrupt
// header can claim any size, and HDF5 sizes its conversion buffer by it (the table
// fuzzer met a float of 2.7 GB an element: tests/fuzz/regressions/table).
bool is_number_type(hid_t type) {
  const H5T_class_t type_class = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  return (type_class == H5T_INTEGER || type_class == H5T_FLOAT) && size >= 1 && size <= 8;
}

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
    const herr_t status = count > 0 ? read(mem.get(), buffer.data()) : 0;
    if (status >= 0)
      for (std::size_t i = 0; i < count; ++i) out.emplace_back(buffer[i] ? buffer[i] : "");
    // The strings the read allocated are freed, also after a read that failed part-way
    // (a corrupt heap entry after good ones: the table fuzzer).
    if (count > 0) H5Dvlen_reclaim(mem.get(), space, H5P_DEFAULT, buffer.data());
    check(status, file_name, "cannot read " + what);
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

// Deflate's largest expansion is about 1032:1; what a file (or a dataset's stored bytes)
// can hold is bounded by this ratio, with some margin.
constexpr std::uint64_t max_deflate_ratio = 1100;

// A dataset's extent is only a claim of its header: what reading it allocates is bounded
// by what the file stores, so a corrupt or hostile file cannot ask for terabytes (found
// by the table fuzzer, tests/fuzz).
void check_stored(hsize_t stored_bytes, std::size_t count, std::size_t element_bytes, const std::string& file_name,
                  const std::string& what) {
  const double stored = static_cast<double>(stored_bytes);
  if (static_cast<double>(count) * static_cast<double>(element_bytes) >
      static_cast<double>(max_deflate_ratio) * stored + double(1 << 20))
    fail(file_name, what + " claims " + std::to_string(count) + " elements but stores " +
                        std::to_string(static_cast<unsigned long long>(stored)) + " bytes (corrupt file?)");
}

}  // namespace

struct hdf5_reader::impl {
  std::string path;
  handle file;
  std::uint64_t file_bytes = 0;

  // A dataset or attribute may claim any shape: chunks that were never written read as
  // the fill value and take no space, so a 1 KB file can declare 10^12 elements. What we
  // read must fit what the file can hold: its bytes times deflate's largest ratio, and
  // a MiB for small files. Checked before anything is allocated.
  void check_fits(std::size_t count, std::size_t element_bytes, const std::string& what) const {
    const std::uint64_t limit = std::max<std::uint64_t>(file_bytes, 1024) * max_deflate_ratio;
    if (element_bytes == 0 || count > limit / element_bytes)
      fail(path, what + " claims " + std::to_string(count) + " elements of " + std::to_string(element_bytes) +
                     " bytes, more than a file of " + std::to_string(file_bytes) + " bytes can hold (corrupt?)");
  }
  // Variable-length strings: a pointer each in memory (their text lives in the file's
  // heap, which the file's size bounds); fixed-length ones: their declared size each.
  void check_string_fits(hid_t file_type, std::size_t count, const std::string& what) const {
    const htri_t variable = H5Tis_variable_str(file_type);
    const std::size_t size = variable > 0 ? sizeof(char*) : H5Tget_size(file_type);
    check_fits(count, std::max<std::size_t>(size, 1), what);
  }

  handle open_dataset(const std::string& name) const {
    if (!path_exists(file.get(), name)) fail(path, "no dataset '" + name + "'");
    handle dataset =
        checked(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), H5Dclose, path, "'" + name + "' is not a dataset");
    return dataset;
  }

  template <class T>
  std::vector<T> read_numeric(const std::string& name, hid_t mem_type, bool integers_only) const {
    handle dataset = open_dataset(name);
    handle type = checked(H5Dget_type(dataset.get()), H5Tclose, path, "cannot read the type of '" + name + "'");
    if (!is_number_type(type.get()) || (integers_only && H5Tget_class(type.get()) != H5T_INTEGER))
      fail(path, "dataset '" + name + "' is not " + (integers_only ? "an integer" : "a numeric") + " dataset");
    handle space = checked(H5Dget_space(dataset.get()), H5Sclose, path, "cannot read the shape of '" + name + "'");
    const std::size_t count = element_count(space.get(), path, "'" + name + "'");
    check_fits(count, sizeof(T), "dataset '" + name + "'");
    check_stored(H5Dget_storage_size(dataset.get()), count, sizeof(T), path, "dataset '" + name + "'");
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
  prepare_hdf5();
  m_impl->path = path;
  std::error_code error;
  if (!std::filesystem::exists(path, error)) fail(path, "no such file");
  if (!std::filesystem::is_regular_file(path, error)) fail(path, "not a regular file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 < 0) fail(path, "cannot be read");
  if (is_hdf5 == 0) fail(path, "not an HDF5 file");
  m_impl->file_bytes = static_cast<std::uint64_t>(std::filesystem::file_size(path, error));
  if (error) fail(path, "cannot be read: " + error.message());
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
  handle space =
      checked(H5Dget_space(dataset.get()), H5Sclose, m_impl->path, "cannot read the shape of '" + path + "'");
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
  m_impl->check_string_fits(type.get(), count, "dataset '" + path + "'");
  check_stored(H5Dget_storage_size(dataset.get()), count, std::max(sizeof(char*), H5Tget_size(type.get())), file_name,
               "dataset '" + path + "'");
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
  m_impl->check_string_fits(type.get(), count, what);
  check_stored(H5Aget_storage_size(attr.get()), count, std::max(sizeof(char*), H5Tget_size(type.get())), file_name,
               what);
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
  if (!is_number_type(type.get())) fail(file_name, what + " is not a number");
  handle space = checked(H5Aget_space(attr.get()), H5Sclose, file_name, "cannot read the shape of " + what);
  if (element_count(space.get(), file_name, what) != 1) fail(file_name, what + " does not hold a single number");
  double value = 0;
  check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value), file_name, "cannot read " + what);
  return value;
}

}  // namespace roeopt
