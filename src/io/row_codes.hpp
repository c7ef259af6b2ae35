#pragma once
// The codes of the table's enum columns ("0=none,1=free_drift,...", the enumerators in
// order, by name), and the range of solve_path codes the journal's rows and the table
// accept: one definition for both file formats.
#include <string>

#include "solve/solver.hpp"
#include "sweep/point_row.hpp"

namespace roeopt::row_codes {

// "0=a,1=b,..." of the first `count` enumerators of Enum, by their to_string.
template <class Enum>
std::string codes_of(int count) {
  std::string codes;
  // Appended piece by piece: GCC 12's -Wrestrict misreads the temporary of one chained +.
  for (int c = 0; c < count; ++c) {
    if (c) codes += ',';
    codes += std::to_string(c);
    codes += '=';
    codes += to_string(static_cast<Enum>(c));
  }
  return codes;
}

inline constexpr int solve_path_count = static_cast<int>(solve_path::singular_arc) + 1;
inline bool solve_path_code_ok(long long code) { return code >= 0 && code < solve_path_count; }
inline std::string solve_path_codes() { return codes_of<solve_path>(solve_path_count); }

// The table's status and warm_start_kind columns (sweep/point_row.hpp's enums).
inline std::string point_status_codes() {
  return codes_of<sweep::point_status>(static_cast<int>(sweep::point_status::failed) + 1);
}
inline std::string warm_start_kind_codes() {
  return codes_of<sweep::warm_start_kind>(static_cast<int>(sweep::warm_start_kind::structure) + 1);
}

}  // namespace roeopt::row_codes
