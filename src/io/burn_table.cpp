#include "io/burn_table.hpp"

#include <sstream>
#include <stdexcept>

#include "core/constants.hpp"
#include "io/text_util.hpp"

namespace roeopt {

const std::vector<std::string>& burn_table_columns() {
  static const std::vector<std::string> columns = {
      "burn",     "start_utc", "end_utc",  "start_s",        "end_s",         "duration_s",     "dv_mps",
      "dv_r_mps", "dv_t_mps",  "dv_n_mps", "mean_alpha_deg", "mean_beta_deg", "mass_before_kg", "mass_after_kg",
  };
  return columns;
}

std::string burn_table_csv(const std::vector<burn_record>& burns, const std::vector<std::string>& start_utc,
                           const std::vector<std::string>& end_utc) {
  if (start_utc.size() != burns.size() || end_utc.size() != burns.size())
    throw std::invalid_argument("burn_table_csv: one start and one end UTC per burn");
  std::ostringstream out;
  const auto& columns = burn_table_columns();
  for (std::size_t k = 0; k < columns.size(); ++k) out << (k ? "," : "") << columns[k];
  out << "\n";
  const double deg = 180.0 / constants::pi;
  for (std::size_t k = 0; k < burns.size(); ++k) {
    const burn_record& b = burns[k];
    out << k + 1 << "," << start_utc[k] << "," << end_utc[k] << "," << format_round_trip(b.start_s) << ","
        << format_round_trip(b.end_s) << "," << format_round_trip(b.duration_s) << "," << format_round_trip(b.dv_mps)
        << "," << format_round_trip(b.dv_rtn_mps.x()) << "," << format_round_trip(b.dv_rtn_mps.y()) << ","
        << format_round_trip(b.dv_rtn_mps.z()) << "," << format_round_trip(b.mean_alpha_rad * deg) << ","
        << format_round_trip(b.mean_beta_rad * deg) << "," << format_round_trip(b.mass_before_kg) << ","
        << format_round_trip(b.mass_after_kg) << "\n";
  }
  return out.str();
}

}  // namespace roeopt
