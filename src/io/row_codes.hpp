#pragma once
// How the sweep's files store a row (sweep/point_row.hpp): the integer codes of its enum
// columns and the missing values of its optional ones, which the row fields
// (io/row_fields.hpp) use for both file formats, the journal and the HDF5 table; the codes
// and missing values are part of both formats (sweep_table.hpp).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "solve/solver.hpp"
#include "sweep/point_row.hpp"

namespace roeopt::row_codes {

// The code of each enumerator is its position in its list. Appending is compatible;
// reordering is a new schema_version.
inline constexpr std::array point_status_by_code{sweep::point_status::converged, sweep::point_status::infeasible,
                                                 sweep::point_status::failed};
inline constexpr std::array warm_start_kind_by_code{sweep::warm_start_kind::cold, sweep::warm_start_kind::extrapolated,
                                                    sweep::warm_start_kind::parent, sweep::warm_start_kind::structure};
inline constexpr std::array solve_path_by_code{
    solve_path::none,           solve_path::free_drift,  solve_path::warm,           solve_path::warm_fallback,
    solve_path::warm_structure, solve_path::cold,        solve_path::monotone,       solve_path::levenberg_marquardt,
    solve_path::smoothing,      solve_path::thrust_ramp, solve_path::impulsive_seed, solve_path::singular_arc};
inline constexpr std::array refine_termination_by_code{
    refine_termination::not_refined, refine_termination::landed,       refine_termination::diverged,
    refine_termination::max_rounds,  refine_termination::solve_failed, refine_termination::flight_failed};

// The code of `value` (stored as int8: every list is far shorter than 128).
template <class Enum, std::size_t Count>
int code_of(const std::array<Enum, Count>& by_code, Enum value) {
  static_assert(Count < 128);
  for (std::size_t c = 0; c < Count; ++c)
    if (by_code[c] == value) return static_cast<int>(c);
  throw std::logic_error(std::string("no file code for ") + to_string(value));
}

// The enumerator of a stored code; empty for a code the list does not have (a file can
// hold any integer).
template <class Enum, std::size_t Count>
std::optional<Enum> enum_of(const std::array<Enum, Count>& by_code, long long code) {
  if (code < 0 || code >= static_cast<long long>(Count)) return std::nullopt;
  return by_code[static_cast<std::size_t>(code)];
}

// The `codes` attribute of an enum column, "0=converged,1=infeasible,2=failed"; with
// other separators, the same list as prose ("0 cold, 1 extrapolated, ...").
template <class Enum, std::size_t Count>
std::string codes_of(const std::array<Enum, Count>& by_code, const char* equals = "=", const char* comma = ",") {
  std::string codes;
  // Appended piece by piece: GCC 12's -Wrestrict misreads the temporary of one chained +.
  for (std::size_t c = 0; c < Count; ++c) {
    if (c) codes += comma;
    codes += std::to_string(c);
    codes += equals;
    codes += to_string(by_code[c]);
  }
  return codes;
}

// Missing values: NaN in the float columns, -1 in the integer ones (their
// `missing_value` attribute), and, in warm_start_from, -1 for a cold start.
inline constexpr std::int64_t missing_integer = -1;

inline double stored(const std::optional<double>& value) { return value ? *value : NAN; }
template <class Int>
Int stored(const std::optional<Int>& value) {
  return value ? *value : static_cast<Int>(missing_integer);
}
// thrust_on_at_start: 1 on, 0 off, -1 missing.
inline int stored(const std::optional<bool>& value) { return value ? (*value ? 1 : 0) : -1; }
// lambda0: six NaN when missing.
inline std::array<double, 6> stored(const std::optional<std::array<double, 6>>& value) {
  return value ? *value : std::array<double, 6>{NAN, NAN, NAN, NAN, NAN, NAN};
}

inline std::optional<double> double_or_missing(double stored_value) {
  if (std::isnan(stored_value)) return std::nullopt;
  return stored_value;
}
inline std::optional<std::array<double, 6>> costates_or_missing(const std::array<double, 6>& stored_value) {
  for (double v : stored_value)
    if (!std::isnan(v)) return stored_value;
  return std::nullopt;
}
// A stored count or id: -1 is missing; any other negative value is not one the writers
// produce, and the readers refuse it (is_stored_count).
inline bool is_stored_count(long long stored_value) { return stored_value >= missing_integer; }
template <class Int>
std::optional<Int> count_or_missing(long long stored_value) {
  if (stored_value == missing_integer) return std::nullopt;
  return static_cast<Int>(stored_value);
}
inline bool is_stored_flag(long long stored_value) { return stored_value >= missing_integer && stored_value <= 1; }
inline std::optional<bool> flag_or_missing(long long stored_value) {
  if (stored_value == missing_integer) return std::nullopt;
  return stored_value == 1;
}

}  // namespace roeopt::row_codes
