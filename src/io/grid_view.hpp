#pragma once
// The /grid view of a complete sweep table: the /points columns reshaped onto the grid,
// self-describing by the netCDF-4 and CF conventions, so that
//   xr.open_dataset(path, engine="h5netcdf", group="grid")   and   ncdump -h path
// read it. Written by the table writer for a complete, unsharded table only
// (shards keep /points alone; merge writes /grid).
//
// Layout (/points stays the contract; /grid is derived from it):
//   /grid/<axis name>       one dimension per grid dimension of a plain axis: an HDF5
//                           dimension scale holding the axis values (units, long_name)
//   /grid/zip<d>            a zip dimension d: an index 0..n-1 as the dimension scale, and
//   /grid/<zipped name>     one 1-D coordinate variable per zipped parameter on it
//   /grid/roe_component     extra dimensions of the N x 6 columns (lambda0, reach_direction)
//   /grid/switch_index      and of switch_times_s (N x K)
//   /grid/<column>          every numeric, non-axis /points column, shaped like the grid
//                           (plus its extra dimension), dimension scales attached; units and
//                           long_name; _FillValue NaN (float) or the column's missing_value
//                           (burn_arcs, thrust_on_at_start: -1); status (int8) carries CF
//                           flag_values / flag_meanings; variables of a zipped grid list
//                           the zip coordinates in "coordinates"
//   /grid attributes        Conventions, title, and a copy of the root (provenance) ones
// The string column (message) is left out.
#include <cstdint>
#include <string>

#include "io/sweep_table.hpp"

namespace roeopt {

// Writes /grid into the open HDF5 file `file` (an hid_t) from its /points datasets, which
// must hold the whole grid in point-id order; the root attributes are copied if already
// set. Reads and writes in slabs along the first grid dimension (~64 K values each), so
// memory does not grow with the table. Throws hdf5_error naming `file_name`.
void write_grid_view(std::int64_t file, const table_header& header, const std::string& file_name);

}  // namespace roeopt
