#include "io/hdf5_handle.hpp"

#include <vector>

namespace roeopt::hdf5_detail {

namespace {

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

}  // namespace

void prepare_hdf5() {
  static const bool prepared = [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)prepared;
}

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

handle vlen_string_type(const std::string& file) {
  handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, file, "cannot create a string type");
  check(H5Tset_size(type.get(), H5T_VARIABLE), file, "cannot create a string type");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), file, "cannot create a string type");
  return type;
}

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

handle open_object(hid_t file, const std::string& path, const std::string& file_name) {
  return checked(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose, file_name, "cannot open object '" + path + "'");
}

}  // namespace roeopt::hdf5_detail
