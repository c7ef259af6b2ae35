#pragma once
// The burn table of a plan (`roeopt solve CASE --burns FILE.csv`): one CSV row per burn,
// each column's name ending in its unit. The figures come from src/solve
// (solve/plan_export.hpp: burn_records); the UTC texts from the caller's epoch.
#include <string>
#include <vector>

#include "solve/plan_export.hpp"

namespace roeopt {

// The header line's column names, in order (the README lists them).
const std::vector<std::string>& burn_table_columns();

// The CSV text: the header, then one row per burn with its start and end in UTC
// (start_utc[k], end_utc[k]) and in seconds from t = 0, the duration, dv_mps, the RTN
// vector, the mean thrust angles in degrees, and the masses; numbers in their shortest
// round-trip form. Throws std::invalid_argument when the UTC lists' sizes differ from
// the burns'.
std::string burn_table_csv(const std::vector<burn_record>& burns, const std::vector<std::string>& start_utc,
                           const std::vector<std::string>& end_utc);

}  // namespace roeopt
