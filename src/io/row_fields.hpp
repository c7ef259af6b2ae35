#pragma once
// The fields of a sweep row (sweep/point_row.hpp) as the sweep's files store them: the one
// list of them, in file order, that the journal codec (io/sweep_journal.cpp), the HDF5
// table's /points columns, written and read (io/sweep_table.cpp), and the grid view's
// long names (io/grid_view.cpp) all iterate. Each field says how it is stored (kind,
// units, attributes) and converts between the row and its stored form, codes and missing
// values included (io/row_codes.hpp). point_id and the axis columns are not fields: the
// id frames every record, and the axes are the grid's.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "sweep/point_row.hpp"

namespace roeopt {

enum class stored_kind {
  int8,
  int32,
  int64,
  float64,
  float64x6,     // six values a row (N x 6 in the table)
  float64_list,  // a list of at most max_switches_per_row values (N x K padded with NaN, and a count column)
  text
};

// One field of one row as stored: the member of its kind.
struct stored_value {
  std::int64_t integer = 0;     // int8, int32, int64
  double number = 0;            // float64
  std::array<double, 6> six{};  // float64x6
  std::vector<double> list;     // float64_list
  std::string text;             // text
};

// A stored value the format does not allow (an unknown code, a negative count other than
// the missing -1); what() is the rule, e.g. "unknown status code". The readers add where.
class stored_value_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct row_field {
  using attribute = std::pair<std::string, std::variant<std::string, std::int64_t>>;
  const char* name;  // the /points column
  stored_kind kind;
  std::string units;
  std::string long_name;              // the grid view's long_name
  std::vector<attribute> attributes;  // besides units: codes, missing_value, cold_start
  void (*store)(const sweep::point_row& row, stored_value& value);
  // Sets the field of `row`; stored_value_error for a value the format does not allow.
  void (*load)(sweep::point_row& row, const stored_value& value);
  // float64_list: the table's column of each row's count, and its long_name.
  const char* count_column = nullptr;
  const char* count_long_name = nullptr;
  // The table schema_version that added the column (io/sweep_table.cpp): a table of an
  // older schema is read without it, the field missing in every row.
  int since_schema = 3;
};

// Every field, in file order: the journal record's, and the table's creation order of
// its /points columns (after point_id and the axes).
const std::vector<row_field>& row_fields();

}  // namespace roeopt
