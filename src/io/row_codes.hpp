#pragma once
// The solve_path codes of the journal's rows and the table's solve_path column
// (solve_path's enumerators in order, "0=none,1=free_drift,..."): one definition for
// both file formats.
#include <string>

#include "solve/solver.hpp"

namespace roeopt::row_codes {

inline constexpr int solve_path_count = static_cast<int>(solve_path::singular_arc) + 1;
inline bool solve_path_code_ok(long long code) { return code >= 0 && code < solve_path_count; }
inline std::string solve_path_codes() {
  std::string codes;
  // Appended piece by piece: GCC 12's -Wrestrict misreads the temporary of one chained +.
  for (int c = 0; c < solve_path_count; ++c) {
    if (c) codes += ',';
    codes += std::to_string(c);
    codes += '=';
    codes += to_string(static_cast<solve_path>(c));
  }
  return codes;
}

}  // namespace roeopt::row_codes
