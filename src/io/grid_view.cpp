#include "io/grid_view.hpp"

#include <hdf5.h>
#include <hdf5_hl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "io/hdf5_file.hpp"
#include "io/hdf5_handle.hpp"
#include "io/row_codes.hpp"
#include "io/row_fields.hpp"

namespace roeopt {

namespace {

using hdf5_detail::handle;

class grid_writer {
 public:
  grid_writer(hid_t file, const table_header& header, std::string file_name)
      : m_file(file), m_header(header), m_name(std::move(file_name)) {}

  void write();

 private:
  // hdf5_detail's checks, each message prefixed with the group written.
  [[noreturn]] void fail(const std::string& what) const { hdf5_detail::fail(m_name, "/grid: " + what); }
  handle checked(hid_t id, handle::closer close, const std::string& what) const {
    return hdf5_detail::checked(id, close, m_name, "/grid: " + what);
  }
  void check(herr_t status, const std::string& what) const { hdf5_detail::check(status, m_name, "/grid: " + what); }

  void text_attribute(hid_t object, const std::string& name, const std::string& value) const;
  template <class T>
  void number_attribute(hid_t object, const std::string& name, hid_t type, const std::vector<T>& values) const;
  void copy_attributes(hid_t from, hid_t to) const;
  handle create_dataset(const std::string& name, hid_t type, const std::vector<hsize_t>& dims) const;
  void make_scale(const std::string& name, const std::vector<double>& values, const std::string& units,
                  const std::string& long_name);
  void make_index_scale(const std::string& name, std::size_t size, const std::string& long_name);
  void write_variable(const std::string& column);
  std::string extra_dimension(const std::string& column, hsize_t width);
  void copy_slabs(const std::string& column, const handle& source, const handle& source_space, const handle& target,
                  const handle& memory_type, const std::vector<hsize_t>& dims, hsize_t width) const;
  void describe_variable(const std::string& column, const handle& source, const handle& target, const handle& file_type,
                         const handle& memory_type) const;

  hid_t m_file;
  const table_header& m_header;
  std::string m_name;
  std::vector<std::string> m_grid_dims;        // scale name per grid dimension
  std::vector<std::string> m_zip_coordinates;  // zipped parameters (coordinate variables)
  std::set<std::string> m_axis_names;
  std::map<std::string, std::size_t> m_extra_dims;  // extra dimension name -> length, made on demand
  int m_next_dimid = 0;
};

void grid_writer::text_attribute(hid_t object, const std::string& name, const std::string& value) const {
  // A fixed-length string: netCDF reads it as a text (NC_CHAR) attribute.
  const handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, "cannot make a string type");
  check(H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1)), "cannot size a string type");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "cannot set a string type's encoding");
  const handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, "cannot make a dataspace");
  const handle attribute = checked(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                                   H5Aclose, "cannot create attribute '" + name + "'");
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(attribute.get(), type.get(), padded.data()), "cannot write attribute '" + name + "'");
}

template <class T>
void grid_writer::number_attribute(hid_t object, const std::string& name, hid_t type,
                                   const std::vector<T>& values) const {
  const hsize_t n = values.size();
  const handle space =
      checked(n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose, "cannot make a dataspace");
  const handle attribute = checked(H5Acreate2(object, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                                   H5Aclose, "cannot create attribute '" + name + "'");
  check(H5Awrite(attribute.get(), type, values.data()), "cannot write attribute '" + name + "'");
}

// Every attribute of `from` onto `to`, whatever its type (variable-length strings included).
void grid_writer::copy_attributes(hid_t from, hid_t to) const {
  H5O_info_t info;
  check(H5Oget_info(from, &info), "cannot inspect the root group");
  for (hsize_t k = 0; k < info.num_attrs; ++k) {
    const handle attribute = checked(H5Aopen_by_idx(from, ".", H5_INDEX_NAME, H5_ITER_INC, k, H5P_DEFAULT, H5P_DEFAULT),
                                     H5Aclose, "cannot open a root attribute");
    const ssize_t name_size = H5Aget_name(attribute.get(), 0, nullptr);
    if (name_size < 0) fail("cannot read a root attribute's name");
    std::string name(static_cast<std::size_t>(name_size) + 1, '\0');
    H5Aget_name(attribute.get(), name.size(), name.data());
    name.resize(static_cast<std::size_t>(name_size));
    const handle type = checked(H5Aget_type(attribute.get()), H5Tclose, "cannot read the type of " + name);
    const handle space = checked(H5Aget_space(attribute.get()), H5Sclose, "cannot read the shape of " + name);
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    if (count < 0) fail("cannot read the shape of " + name);
    std::vector<char> buffer(std::max<std::size_t>(static_cast<std::size_t>(count), 1) * H5Tget_size(type.get()));
    check(H5Aread(attribute.get(), type.get(), buffer.data()), "cannot read root attribute " + name);
    const handle copy = checked(H5Acreate2(to, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                                H5Aclose, "cannot create attribute " + name);
    const herr_t written = H5Awrite(copy.get(), type.get(), buffer.data());
    if (H5Tis_variable_str(type.get()) > 0) H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, buffer.data());
    check(written, "cannot write attribute " + name);
  }
}

// Chunked (about 4096 elements, the leading dimensions cut first) and deflated when
// larger than 256 elements, like the /points columns.
handle grid_writer::create_dataset(const std::string& name, hid_t type, const std::vector<hsize_t>& dims) const {
  const handle space = checked(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
                               "cannot make the dataspace of " + name);
  const handle dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "cannot make a property list");
  hsize_t total = 1;
  for (const auto d : dims) total *= d;
  if (total > 256) {
    std::vector<hsize_t> chunk = dims;
    for (std::size_t d = 0; d < chunk.size(); ++d) {
      hsize_t product = 1;
      for (const auto c : chunk) product *= c;
      if (product <= 4096) break;
      chunk[d] = std::max<hsize_t>(1, chunk[d] * 4096 / product);
    }
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), "cannot chunk " + name);
    check(H5Pset_shuffle(dcpl.get()), "cannot set the shuffle filter of " + name);
    check(H5Pset_deflate(dcpl.get(), 4), "cannot compress " + name);
  }
  const std::string path = "/grid/" + name;
  return checked(H5Dcreate2(m_file, path.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose,
                 "cannot create " + name);
}

// A dimension that is also its coordinate variable (netCDF-4: the scale's NAME is the
// dimension's name; _Netcdf4Dimid numbers the dimensions in creation order).
void grid_writer::make_scale(const std::string& name, const std::vector<double>& values, const std::string& units,
                             const std::string& long_name) {
  const handle dataset = create_dataset(name, H5T_IEEE_F64LE, {values.size()});
  check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
        "cannot write " + name);
  check(H5DSset_scale(dataset.get(), name.c_str()), "cannot make " + name + " a dimension scale");
  number_attribute(dataset.get(), "_Netcdf4Dimid", H5T_NATIVE_INT32, std::vector<std::int32_t>{m_next_dimid++});
  text_attribute(dataset.get(), "units", units.empty() ? "1" : units);
  text_attribute(dataset.get(), "long_name", long_name);
}

void grid_writer::make_index_scale(const std::string& name, std::size_t size, const std::string& long_name) {
  std::vector<std::int32_t> index(size);
  for (std::size_t k = 0; k < size; ++k) index[k] = static_cast<std::int32_t>(k);
  const handle dataset = create_dataset(name, H5T_STD_I32LE, {size});
  check(H5Dwrite(dataset.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, index.data()), "cannot write " + name);
  check(H5DSset_scale(dataset.get(), name.c_str()), "cannot make " + name + " a dimension scale");
  number_attribute(dataset.get(), "_Netcdf4Dimid", H5T_NATIVE_INT32, std::vector<std::int32_t>{m_next_dimid++});
  text_attribute(dataset.get(), "units", "1");
  text_attribute(dataset.get(), "long_name", long_name);
}

// What each /points column means (its units come from /points itself): point_id's, and
// the row fields' (io/row_fields.hpp). A column missing here still gets a variable,
// named by its column.
const std::map<std::string, std::string>& long_names() {
  static const std::map<std::string, std::string> names = [] {
    std::map<std::string, std::string> out{{"point_id", "point id (row of /points; row-major, last axis fastest)"}};
    for (const auto& field : row_fields()) {
      if (!field.long_name.empty()) out.emplace(field.name, field.long_name);
      if (field.count_column) out.emplace(field.count_column, field.count_long_name ? field.count_long_name : "");
    }
    return out;
  }();
  return names;
}

// The extra dimension of an N x K column.
std::string extra_dimension_of(const std::string& column) {
  if (column == "lambda0" || column == "reach_direction") return "roe_component";
  if (column == "switch_times_s") return "switch_index";
  return column + "_index";
}

std::optional<std::int64_t> integer_attribute(hid_t object, const char* name) {
  if (H5Aexists(object, name) <= 0) return std::nullopt;
  const hid_t attribute = H5Aopen(object, name, H5P_DEFAULT);
  if (attribute < 0) return std::nullopt;
  std::int64_t value = 0;
  const herr_t status = H5Aread(attribute, H5T_NATIVE_INT64, &value);
  H5Aclose(attribute);
  if (status < 0) return std::nullopt;
  return value;
}

std::string read_text_attribute(hid_t object, const char* name) {
  if (H5Aexists(object, name) <= 0) return "1";
  const hid_t attribute = H5Aopen(object, name, H5P_DEFAULT);
  if (attribute < 0) return "1";
  const hid_t type = H5Aget_type(attribute);
  std::string value = "1";
  if (H5Tget_class(type) == H5T_STRING) {
    if (H5Tis_variable_str(type) > 0) {
      char* text = nullptr;
      if (H5Aread(attribute, type, &text) >= 0 && text) {
        value = text;
        H5free_memory(text);
      }
    } else {
      std::string buffer(H5Tget_size(type), '\0');
      if (H5Aread(attribute, type, buffer.data()) >= 0) value = buffer.c_str();
    }
  }
  H5Tclose(type);
  H5Aclose(attribute);
  return value;
}

// /points/<column> onto the grid, slab by slab along the first grid dimension.
void grid_writer::write_variable(const std::string& column) {
  const std::string source_path = "/points/" + column;
  const handle source =
      checked(H5Dopen2(m_file, source_path.c_str(), H5P_DEFAULT), H5Dclose, "cannot open " + source_path);
  const handle file_type = checked(H5Dget_type(source.get()), H5Tclose, "cannot read the type of " + source_path);
  const H5T_class_t type_class = H5Tget_class(file_type.get());
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) return;  // strings stay in /points
  const handle source_space = checked(H5Dget_space(source.get()), H5Sclose, "cannot read the shape of " + source_path);
  const int rank = H5Sget_simple_extent_ndims(source_space.get());
  if (rank < 1 || rank > 2) return;
  hsize_t source_dims[2] = {0, 1};
  H5Sget_simple_extent_dims(source_space.get(), source_dims, nullptr);
  const auto& shape = m_header.shape;
  hsize_t points = 1;
  for (const auto n : shape) points *= n;
  if (source_dims[0] != points) fail(source_path + " does not hold one row per grid point");
  const hsize_t width = source_dims[1];

  std::vector<hsize_t> dims(shape.begin(), shape.end());
  std::vector<std::string> dim_names = m_grid_dims;
  if (rank == 2) {
    dims.push_back(width);
    dim_names.push_back(extra_dimension(column, width));
  }
  const handle memory_type =
      checked(H5Tget_native_type(file_type.get(), H5T_DIR_ASCEND), H5Tclose, "cannot map the type of " + source_path);
  const handle target = create_dataset(column, file_type.get(), dims);
  copy_slabs(column, source, source_space, target, memory_type, dims, width);
  for (std::size_t d = 0; d < dim_names.size(); ++d) {
    const std::string scale_path = "/grid/" + dim_names[d];
    const handle scale =
        checked(H5Dopen2(m_file, scale_path.c_str(), H5P_DEFAULT), H5Dclose, "cannot open " + scale_path);
    check(H5DSattach_scale(target.get(), scale.get(), static_cast<unsigned>(d)),
          "cannot attach " + dim_names[d] + " to " + column);
  }
  describe_variable(column, source, target, file_type, memory_type);
}

// The extra dimension of the N x `width` column, made the first time a column needs it;
// the columns that share it (lambda0, reach_direction) must agree on its length.
std::string grid_writer::extra_dimension(const std::string& column, hsize_t width) {
  std::string extra = extra_dimension_of(column);
  const auto known = m_extra_dims.find(extra);
  if (known == m_extra_dims.end()) {
    make_index_scale(extra, width,
                     extra == "roe_component" ? "ROE component: a da, a dlambda, a dex, a dey, a dix, a diy"
                                              : "index along " + column);
    m_extra_dims.emplace(extra, width);
  } else if (known->second != width) {
    fail("/points/" + column + " is " + std::to_string(width) + " wide, dimension " + extra + " " +
         std::to_string(known->second));
  }
  return extra;
}

// Copies /points/<column> into `target` of `dims` a slab of the first dimension at a
// time: contiguous in both the flat rows and the grid, and a bounded buffer.
void grid_writer::copy_slabs(const std::string& column, const handle& source, const handle& source_space,
                             const handle& target, const handle& memory_type, const std::vector<hsize_t>& dims,
                             hsize_t width) const {
  const std::string source_path = "/points/" + column;
  const auto& shape = m_header.shape;
  const std::size_t element_size = H5Tget_size(memory_type.get());
  hsize_t inner = width;  // values per index of the first dimension
  for (std::size_t d = 1; d < shape.size(); ++d) inner *= shape[d];
  const hsize_t per_slab = std::max<hsize_t>(1, 65536 / inner);
  const handle target_space = checked(H5Dget_space(target.get()), H5Sclose, "cannot read the shape of " + column);
  std::vector<char> buffer;
  for (hsize_t first = 0; first < shape[0]; first += per_slab) {
    const hsize_t count0 = std::min<hsize_t>(per_slab, shape[0] - first);
    const hsize_t values = count0 * inner;
    buffer.resize(values * element_size);
    const hsize_t source_start[2] = {first * (inner / width), 0};
    const hsize_t source_count[2] = {count0 * (inner / width), width};
    check(H5Sselect_hyperslab(source_space.get(), H5S_SELECT_SET, source_start, nullptr, source_count, nullptr),
          "cannot select rows of " + source_path);
    std::vector<hsize_t> target_start(dims.size(), 0), target_count = dims;
    target_start[0] = first;
    target_count[0] = count0;
    check(H5Sselect_hyperslab(target_space.get(), H5S_SELECT_SET, target_start.data(), nullptr, target_count.data(),
                              nullptr),
          "cannot select a slab of " + column);
    const handle memory_space = checked(H5Screate_simple(1, &values, nullptr), H5Sclose, "cannot make a dataspace");
    check(H5Dread(source.get(), memory_type.get(), memory_space.get(), source_space.get(), H5P_DEFAULT, buffer.data()),
          "cannot read " + source_path);
    check(H5Dwrite(target.get(), memory_type.get(), memory_space.get(), target_space.get(), H5P_DEFAULT, buffer.data()),
          "cannot write " + column);
  }
}

// The CF attributes of the variable `target`: units, long_name, _FillValue (and
// missing_value, in the variable's own type, for integer columns that have one), the
// status flags and the zipped coordinates, so that xarray and netCDF tools decode it.
void grid_writer::describe_variable(const std::string& column, const handle& source, const handle& target,
                                    const handle& file_type, const handle& memory_type) const {
  text_attribute(target.get(), "units", read_text_attribute(source.get(), "units"));
  const auto name = long_names().find(column);
  text_attribute(target.get(), "long_name", name != long_names().end() ? name->second : column);
  if (H5Tget_class(file_type.get()) == H5T_FLOAT) {
    number_attribute(target.get(), "_FillValue", H5T_NATIVE_DOUBLE, std::vector<double>{NAN});
  } else if (const auto missing = integer_attribute(source.get(), "missing_value")) {
    // The attribute takes the variable's own type (netCDF requires it for _FillValue).
    const std::size_t element_size = H5Tget_size(memory_type.get());
    const std::int64_t wide = *missing;
    std::vector<char> converted(std::max(element_size, sizeof(std::int64_t)));
    std::memcpy(converted.data(), &wide, sizeof wide);
    check(H5Tconvert(H5T_NATIVE_INT64, memory_type.get(), 1, converted.data(), nullptr, H5P_DEFAULT),
          "cannot convert the missing value of " + column);
    for (const char* attribute_name : {"_FillValue", "missing_value"}) {
      const handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, "cannot make a dataspace");
      const handle attribute =
          checked(H5Acreate2(target.get(), attribute_name, file_type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                  H5Aclose, std::string("cannot create attribute ") + attribute_name + " of " + column);
      check(H5Awrite(attribute.get(), memory_type.get(), converted.data()),
            std::string("cannot write attribute ") + attribute_name + " of " + column);
    }
  }
  if (column == "status") {
    // CF flags, from the status column's codes.
    std::vector<std::int8_t> flags;
    std::string meanings;
    for (const auto status : row_codes::point_status_by_code) {
      flags.push_back(static_cast<std::int8_t>(row_codes::code_of(row_codes::point_status_by_code, status)));
      meanings += (meanings.empty() ? "" : " ") + std::string(sweep::to_string(status));
    }
    number_attribute(target.get(), "flag_values", H5T_NATIVE_INT8, flags);
    text_attribute(target.get(), "flag_meanings", meanings);
  }
  if (!m_zip_coordinates.empty()) {
    std::string coordinates;
    for (const auto& c : m_zip_coordinates) coordinates += (coordinates.empty() ? "" : " ") + c;
    text_attribute(target.get(), "coordinates", coordinates);
  }
}

void grid_writer::write() {
  const auto& shape = m_header.shape;
  if (shape.empty()) fail("a table without a grid shape");
  const handle group =
      checked(H5Gcreate2(m_file, "/grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "cannot create the group");
  // Dimensions, in grid order.
  m_grid_dims.resize(shape.size());
  for (std::size_t d = 0; d < shape.size(); ++d) {
    std::vector<const table_axis*> members;
    for (const auto& axis : m_header.axes)
      if (axis.dimension == d) members.push_back(&axis);
    if (members.empty()) fail("no axis for grid dimension " + std::to_string(d));
    for (const auto* axis : members) m_axis_names.insert(axis->name);
    if (members.size() == 1) {
      m_grid_dims[d] = members.front()->name;
      make_scale(m_grid_dims[d], members.front()->values, members.front()->units,
                 "sweep axis " + members.front()->name);
      continue;
    }
    std::string zipped;
    for (const auto* axis : members) zipped += (zipped.empty() ? "" : ", ") + axis->name;
    m_grid_dims[d] = "zip" + std::to_string(d);
    make_index_scale(m_grid_dims[d], shape[d], "index along the zipped axes " + zipped);
    const std::string scale_path = "/grid/" + m_grid_dims[d];
    const handle scale =
        checked(H5Dopen2(m_file, scale_path.c_str(), H5P_DEFAULT), H5Dclose, "cannot open " + scale_path);
    for (const auto* axis : members) {
      const handle coordinate = create_dataset(axis->name, H5T_IEEE_F64LE, {axis->values.size()});
      check(H5Dwrite(coordinate.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, axis->values.data()),
            "cannot write " + axis->name);
      check(H5DSattach_scale(coordinate.get(), scale.get(), 0),
            "cannot attach " + m_grid_dims[d] + " to " + axis->name);
      text_attribute(coordinate.get(), "units", axis->units.empty() ? "1" : axis->units);
      text_attribute(coordinate.get(), "long_name", "sweep axis " + axis->name + " (zipped)");
      m_zip_coordinates.push_back(axis->name);
    }
  }
  // Variables: every numeric /points column but the axes, in name order.
  std::vector<std::string> columns;
  const auto collect = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  check(H5Literate_by_name(m_file, "/points", H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &columns, H5P_DEFAULT),
        "cannot list /points");
  for (const auto& column : columns)
    if (!m_axis_names.count(column)) write_variable(column);

  const handle root = checked(H5Gopen2(m_file, "/", H5P_DEFAULT), H5Gclose, "cannot open the root group");
  copy_attributes(root.get(), group.get());
  text_attribute(group.get(), "Conventions", "CF-1.8");
  text_attribute(group.get(), "title", "roeopt sweep table: the /points columns on the sweep grid");
}

}  // namespace

void write_grid_view(std::int64_t file, const table_header& header, const std::string& file_name) {
  grid_writer(static_cast<hid_t>(file), header, file_name).write();
}

}  // namespace roeopt
