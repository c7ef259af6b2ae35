#pragma once
// The low-level layer shared by hdf5_writer and hdf5_reader (io/hdf5_file.hpp): an
// owning HDF5 identifier, error checks that throw hdf5_error, and path helpers. Includes
// <hdf5.h>: for src/io/*.cpp only.
#include <hdf5.h>

#include <string>

#include "io/hdf5_file.hpp"

namespace roeopt::hdf5_detail {

// Once, before the first HDF5 call. HDF5 prints its error stack to stderr by default;
// we report through hdf5_error instead, so the stack is silenced. And HDF5's exit
// handler is not installed: after a file failed to close (a full disk), HDF5 1.10's
// H5_term_library closes it again at exit and crashes, turning exit 74 into SIGSEGV;
// every HDF5 object of ours is closed by its owner before exit anyway.
void prepare_hdf5();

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

// Throws hdf5_error "HDF5 file '<file>': <what>".
[[noreturn]] void fail(const std::string& file, const std::string& what);
// An owner of `id`, or fail(file, what) when HDF5 returned an error (id < 0).
handle checked(hid_t id, handle::closer close, const std::string& file, const std::string& what);
// fail(file, what) when an HDF5 call returned an error (status < 0).
void check(herr_t status, const std::string& file, const std::string& what);

// A variable-length UTF-8 string type (strings readable by h5py as str).
handle vlen_string_type(const std::string& file);

// Whether every link along `path` exists (H5Lexists fails on a missing intermediate group).
bool path_exists(hid_t file, const std::string& path);

// Opens a group or dataset; the caller has checked that it exists.
handle open_object(hid_t file, const std::string& path, const std::string& file_name);

}  // namespace roeopt::hdf5_detail
